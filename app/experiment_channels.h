#pragma once
// What a model run says on an experiment's measured channels (issue #8): the model's value at every
// measured sample, and the phases of the experiment the errors are broken down by.
#include <string>
#include <utility>
#include <vector>

#include "measurements.h"

namespace dibble::app {

struct Phase {
  std::string name;
  double from, to;  // [s], closed-open; a scalar channel has the one phase "all"
};

struct ChannelResult {
  std::string experiment, channel, unit;
  bool series = false;
  std::vector<double> t, measured, sigma, model;  // on the measured samples (a scalar: one, t = 0)
  std::vector<Phase> phases;
};

// The run's output folder `run_dir` of experiment `e` (results.h5; repose.csv or coulomb.csv for
// those tests), read on every measured channel. Throws naming the file and what is missing.
// Phases: penetration: loading (to the measured peak force), withdrawal; blade: start-up (the first
// quarter of the measured span), steady; planting: before entry, entry to lowest point, lowest point
// to maximum opening, maximum opening to exit, after exit (the run's events).
std::vector<ChannelResult> read_channels(const Experiment& e, const std::string& run_dir);

// Throws, naming the experiment and channel, when the model cannot be read on one of its channels
// (the shear test's peak_shear_stress at one normal stress is not compared yet): checked before
// anything runs.
void check_channels(const Experiment& e, const std::string& file);

// Every experiment type that has a settled bed to continue from (its scenario writes a checkpoint).
bool has_bed(const std::string& type);

}  // namespace dibble::app
