#pragma once
// Optimisation on a fitted response surface, within the factors' ranges (coded [-1, 1]),
// multi-start (NLopt's BOBYQA from the centre and Latin-hypercube points): reach a target value
// (e.g. a measured repose angle), or find the largest or smallest response.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "response_surface.h"

namespace dibble::calibration {

struct Optimum {
  std::vector<double> coded, actual;
  double value = 0;            // the response there
  bool reachable = true;       // target: some point inside the bounds gives it
  double range_lo = 0, range_hi = 0;  // smallest and largest response inside the bounds
  std::string message;         // one line for the user
};

// The minimum of f over the coded box [-1, 1]^k, multi-start (the centre and `starts` Latin-
// hypercube points, each refined by BOBYQA; COBYLA for k = 1): what the optimisations below and
// the loop's recalibration use.
std::vector<double> minimise_box(size_t k, const std::function<double(const std::vector<double>&)>& f, int starts = 20,
                                 uint64_t seed = 1);

Optimum optimise_extreme(const Fit& fit, bool maximise, int starts = 20, uint64_t seed = 1);
// The point nearest the centre (in coded units) among those that reach the target; when the target
// lies outside [range_lo, range_hi], the closest reachable value and where it is.
Optimum optimise_target(const Fit& fit, double target, int starts = 20, uint64_t seed = 1);

}  // namespace dibble::calibration
