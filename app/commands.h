#pragma once
// The dibble subcommands, one function each (main.cpp wires them to CLI11).
#include <cstdint>
#include <string>
#include <vector>

#include "verbs.h"

namespace dibble::app {

struct RunOptions {
  std::string scenario = "builtin:planting";
  std::string out = "out";
  int threads = 1;
  std::vector<std::string> overrides;
  std::string from;  // a checkpoint to continue from
};

int cmd_run(const RunOptions& o);
int cmd_check(const std::string& file, const std::vector<std::string>& overrides);
int cmd_models();
int cmd_docs(const std::string& path);

struct BenchOptions {
  std::string scenario = "builtin:bench_bed";
  int threads = 1;
  long warmup = 4000, steps = 10000;
  std::vector<std::string> overrides;
};
int cmd_bench(const BenchOptions& o);

struct MeshExportOptions {
  std::string scenario;  // a scenario file, or
  std::string shape;     // a procedural shape: plate, box, cylinder, funnel, jaw, jaws
  std::string out = "meshes";
  std::string format = "stl";
  bool binary = false;
  std::vector<std::string> overrides;
};
int cmd_mesh_export(const MeshExportOptions& o);
int cmd_mesh_info(const std::string& file, double scale);

struct MechanismOptions {
  std::string scenario = "builtin:planter";
  std::string out = "out";
  std::vector<std::string> overrides;
};
int cmd_mechanism(const MechanismOptions& o);

struct SweepOptions {
  std::string scenario = "builtin:planting";
  std::string out = "sweep";
  std::string from;                    // checkpoint to start every case from (default: made once in OUT/base)
  std::vector<std::string> vary;       // KEY=a,b,c or KEY=from:to:count
  std::vector<std::string> overrides;  // for every case
  int jobs = 1, threads = 1;
  calibration::ExecutorSpec executor;
};
int cmd_sweep(const SweepOptions& o);

struct CalibrateOptions {
  std::vector<std::string> factors;  // KEY=LOW:HIGH
  std::string design = "box-behnken";
  int centre = 5, levels = 3, runs = 20;
  uint64_t seed = 1;
  std::string data, response, model = "quadratic", out = "calibration";
  bool snap = false, maximise = false, minimise = false, has_target = false;
  double target = 0;
  std::vector<std::string> params, overrides;  // repose: test parameters, scenario overrides
  int replicates = 1, threads = 1, jobs = 1;
  std::string test = "repose";  // calibrate run: repose or shear
  calibration::ExecutorSpec executor;  // calibrate run
};
int cmd_calibrate_repose(const CalibrateOptions& o);
int cmd_calibrate_run(const CalibrateOptions& o);
int cmd_calibrate_verify(const CalibrateOptions& o);
int cmd_calibrate_shear(const CalibrateOptions& o);
int cmd_calibrate_optimise(const CalibrateOptions& o);
int cmd_calibrate_design(const CalibrateOptions& o);
int cmd_calibrate_fit(const CalibrateOptions& o);

// The loop's verbs are loop/verbs.h's (compare, diagnose, recalibrate, synthesize, history).
using LoopCliOptions = loop::Request;

}  // namespace dibble::app
