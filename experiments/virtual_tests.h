#pragma once
// The virtual lab tests of the seed as commands (dibble calibrate repose / shear; the repose and
// shear experiment types run them): each writes its results into OUT and a PNG.
//   repose: OUT/repose.csv (one row per replicate: "angle [deg]", ...), OUT/replicateK/...
//   shear:  OUT/shear.csv, OUT/curves.csv, OUT/coulomb.csv ("cohesion [Pa]", "phi [deg]", "r2")
#include <iosfwd>
#include <string>
#include <vector>

namespace dibble::experiments {

struct VirtualTestOptions {
  std::vector<std::string> params;     // test parameters NAME=VALUE (repose_test.h, shear_test.h)
  std::vector<std::string> overrides;  // scenario overrides section.key=value
  std::string out = "calibration";
  int threads = 1, replicates = 1;
};

// Exit codes: 0 done, 1 no replicate gave an angle, 130 interrupted.
int run_repose_test(const VirtualTestOptions& o, std::ostream& log);
int run_shear_test(const VirtualTestOptions& o, std::ostream& log);

// The overrides of a test scenario TEXT with its soil K times as stiff (ShearSpec::stiffness_scale):
// OVERRIDES (the model's and the experiment's --set lines), then stiffened_sets of the effective
// values they give (the soil's G, the soil-soil bond stiffnesses, a fixed dt). K = 1: OVERRIDES.
std::vector<std::string> stiffened_overrides(const std::string& text, const std::string& source,
                                             std::vector<std::string> overrides, double k);

// The angle of every replicate in DIR/repose.csv.
std::vector<double> repose_angles(const std::string& dir);

}  // namespace dibble::experiments
