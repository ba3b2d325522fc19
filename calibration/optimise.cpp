#include "optimise.h"

#include <nlopt.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

namespace dibble::calibration {
namespace {

struct Objective {
  std::function<double(const std::vector<double>&)> f;
};

double call(const std::vector<double>& x, std::vector<double>&, void* data) {
  return static_cast<Objective*>(data)->f(x);
}

Optimum make(const Fit& fit, const std::vector<double>& x) {
  Optimum o;
  o.coded = x;
  for (size_t i = 0; i < x.size(); ++i) o.actual.push_back(fit.factors[i].actual(x[i]));
  o.value = fit.predict_coded(x);
  return o;
}

std::string where(const Fit& fit, const Optimum& o) {
  std::string s;
  char b[96];
  for (size_t i = 0; i < o.actual.size(); ++i) {
    std::snprintf(b, sizeof b, "%s%s = %.4g (coded %.3f)", i ? ", " : "", fit.factors[i].key.c_str(), o.actual[i], o.coded[i]);
    s += b;
  }
  return s;
}

}  // namespace

// Minimises f over [-1, 1]^k from the centre and `starts` Latin-hypercube points; best point.
std::vector<double> minimise_box(size_t k, const std::function<double(const std::vector<double>&)>& f, int starts,
                                 uint64_t seed) {
  std::vector<Factor> unit(k, Factor{"", -1, 1});
  const Design lhs = latin_hypercube(unit, std::max(2, starts), seed);
  std::vector<std::vector<double>> x0{std::vector<double>(k, 0.0)};
  for (const auto& c : lhs.coded) x0.push_back(c);
  Objective obj{f};
  std::vector<double> best;
  double best_f = std::numeric_limits<double>::infinity();
  for (auto x : x0) {
    nlopt::opt o(k > 1 ? nlopt::LN_BOBYQA : nlopt::LN_COBYLA, unsigned(k));
    o.set_lower_bounds(std::vector<double>(k, -1.0));
    o.set_upper_bounds(std::vector<double>(k, 1.0));
    o.set_min_objective(call, &obj);
    o.set_xtol_abs(1e-10);
    o.set_ftol_abs(1e-14);
    o.set_maxeval(4000);
    double fx = 0;
    try {
      o.optimize(x, fx);
    } catch (const std::exception&) {
      fx = f(x);  // roundoff-limited stop: keep where it got
    }
    if (fx < best_f) best_f = fx, best = x;
  }
  return best;
}


Optimum optimise_extreme(const Fit& fit, bool maximise, int starts, uint64_t seed) {
  const size_t k = fit.factors.size();
  const double s = maximise ? -1 : 1;
  Optimum o = make(fit, minimise_box(k, [&](const std::vector<double>& x) { return s * fit.predict_coded(x); }, starts, seed));
  o.range_lo = o.range_hi = o.value;
  char b[64];
  std::snprintf(b, sizeof b, "%s response %.6g at ", maximise ? "largest" : "smallest", o.value);
  o.message = b + where(fit, o);
  return o;
}

Optimum optimise_target(const Fit& fit, double target, int starts, uint64_t seed) {
  const size_t k = fit.factors.size();
  const Optimum lo = optimise_extreme(fit, false, starts, seed), hi = optimise_extreme(fit, true, starts, seed);
  Optimum o;
  char b[160];
  if (target < lo.value || target > hi.value) {
    o = target < lo.value ? lo : hi;
    o.reachable = false;
    std::snprintf(b, sizeof b, "target %.6g is outside what the surface reaches inside the bounds [%.6g, %.6g]; closest %.6g at ",
                  target, lo.value, hi.value, o.value);
  } else {
    // Reach the target, preferring points near the centre (a small penalty on |x|^2 picks one of the
    // many points on the target's level set; it is scaled far below the response's resolution).
    const double w = 1e-8 * std::max(1.0, std::fabs(hi.value - lo.value));
    auto f = [&](const std::vector<double>& x) {
      double r = 0;
      for (double v : x) r += v * v;
      const double d = fit.predict_coded(x) - target;
      return d * d + w * w * r;
    };
    o = make(fit, minimise_box(k, f, starts, seed));
    std::snprintf(b, sizeof b, "target %.6g reached (%.6g) at ", target, o.value);
  }
  o.range_lo = lo.value, o.range_hi = hi.value;
  o.message = b + where(fit, o);
  return o;
}

}  // namespace dibble::calibration
