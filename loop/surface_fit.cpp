#include "surface_fit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <boost/math/distributions/chi_squared.hpp>

#include "misfit.h"
#include "optimise.h"

namespace dibble::loop {

SurfaceFit::SurfaceFit(const calibration::Design& design, const std::vector<Vec>& runs, Vec d, NoiseModel noise, bool relative)
    : k_(design.factors.size()), terms_(calibration::quadratic_terms(design.factors.size())), d_(std::move(d)), given_(noise), noise_(noise),
      relative_(relative) {
  if (runs.size() != design.runs()) throw std::invalid_argument("surface fit: one response per design run");
  Eigen::MatrixXd x(static_cast<Eigen::Index>(design.runs()), static_cast<Eigen::Index>(terms_.size()));
  for (size_t p = 0; p < design.runs(); ++p)
    for (size_t k = 0; k < terms_.size(); ++k) x(p, k) = calibration::term_value(terms_[k], design.coded[p]);
  xtx_inv_ = (x.transpose() * x).completeOrthogonalDecomposition().pseudoInverse();
  for (size_t i = 0; i < d_.size(); ++i) {
    Vec y;
    for (const auto& r : runs) y.push_back(r[i]);
    bool finite = true;
    for (double v : y) finite &= std::isfinite(v);
    coef_.push_back(finite ? calibration::least_squares(design.coded, y, terms_) : Vec(terms_.size(), NAN));
  }
}

Vec SurfaceFit::predict(const std::vector<double>& u) const {
  Vec tv;  // the terms at u: the same for every sample
  for (const auto& t : terms_) tv.push_back(calibration::term_value(t, u));
  Vec y(d_.size(), NAN);
  for (size_t i = 0; i < d_.size(); ++i) {
    if (!std::isfinite(coef_[i][0])) continue;  // no value in some run
    y[i] = 0;
    for (size_t k = 0; k < terms_.size(); ++k) y[i] += coef_[i][k] * tv[k];
  }
  return y;
}

double SurfaceFit::chi2(const std::vector<double>& u) const {
  const Vec y = predict(u);
  Vec r(d_.size());
  for (size_t i = 0; i < d_.size(); ++i) r[i] = d_[i] - y[i];  // NaN: left out (whitened as 0)
  return noise_.chi2(r) - leverage(u) * noise_chi2_;
}

double SurfaceFit::leverage(const std::vector<double>& u) const {
  Eigen::VectorXd x(static_cast<Eigen::Index>(terms_.size()));
  for (size_t k = 0; k < terms_.size(); ++k) x[k] = calibration::term_value(terms_[k], u);
  return x.dot(xtx_inv_ * x);
}

std::vector<double> SurfaceFit::fit() {
  auto once = [&] {
    if (k_ == 1) return std::vector<double>{calibration::minimise_1d([&](double u) { return chi2({u}); }, -1, 1)};
    return calibration::minimise_box(k_, [&](const std::vector<double>& u) { return chi2(u); });
  };
  noise_ = given_;
  if (relative_) return noise_chi2_ = 0, once();
  noise_chi2_ = noise_.model_noise_chi2();
  std::vector<double> u = once();
  const double h = std::max(leverage(u), 1e-12);
  noise_ = given_.with_model_scaled(std::sqrt(h));
  noise_chi2_ = noise_.model_noise_chi2() / h;  // one run's noise under the scaled model: the bias per unit leverage
  return once();
}

SurfaceFit::Interval SurfaceFit::profile_interval(size_t f, const std::vector<double>& best, double level) const {
  const double limit = chi2(best) + boost::math::quantile(boost::math::chi_squared(1.0), level);
  // The profile: chi2 at u_f = x, minimised over the other keys (started from the optimum).
  auto profile = [&](double x) {
    auto with = [&](const std::vector<double>& v) {
      std::vector<double> u;
      for (size_t j = 0, m = 0; j < k_; ++j) u.push_back(j == f ? x : v[m++]);
      return chi2(u);
    };
    return calibration::minimise_box(k_ - 1, with, 4);
  };
  auto prof = [&](double x) {
    if (k_ == 1) return chi2({x});
    std::vector<double> v = profile(x);
    std::vector<double> u;
    for (size_t j = 0, m = 0; j < k_; ++j) u.push_back(j == f ? x : v[m++]);
    return chi2(u);
  };
  // Walk out from the optimum on a grid, then bisect the crossing.
  auto crossing = [&](double dir, bool* open) {
    constexpr int kSteps = 40;
    double inside = best[f];
    for (int s = 1; s <= kSteps; ++s) {
      const double x = std::clamp(best[f] + dir * 2.0 * s / kSteps, -1.0, 1.0);
      if (prof(x) > limit) {
        double a = inside, b = x;
        for (int it = 0; it < 30; ++it) {
          const double m = 0.5 * (a + b);
          (prof(m) > limit ? b : a) = m;
        }
        *open = false;
        return 0.5 * (a + b);
      }
      inside = x;
      if (std::fabs(x) >= 1.0) break;
    }
    *open = true;
    return dir > 0 ? 1.0 : -1.0;
  };
  Interval iv{};
  iv.lo = crossing(-1, &iv.lo_open);
  iv.hi = crossing(+1, &iv.hi_open);
  return iv;
}

calibration::Design recalibration_design(const std::vector<calibration::Factor>& f) {
  return f.size() <= 2 ? calibration::full_factorial(f, 3) : calibration::box_behnken(f, 1);
}

CorrectedOptimum correct_optimum(const calibration::Design& design, const std::vector<Vec>& runs, const Vec& d, const NoiseModel& noise,
                                 const std::vector<double>& u0, int max_corrections,
                                 const std::function<Vec(const std::vector<double>&)>& run) {
  const SurfaceFit sf(design, runs, d, noise, true);
  CorrectedOptimum c;
  c.accept = boost::math::quantile(boost::math::chi_squared(static_cast<double>(d.size())), 0.95);
  std::vector<double> u = u0;
  Vec target = d;  // the measurements less the shift whose surfaces gave u
  double surface = sf.chi2(u), best_run = INFINITY;
  for (int it = 0; it <= max_corrections; ++it) {
    const Vec y = run(u);
    Vec r(d.size());
    for (size_t i = 0; i < d.size(); ++i) r[i] = d[i] - y[i];
    const double chi = noise.chi2(r);
    c.steps.push_back({u, surface, chi});
    if (chi < best_run) best_run = chi, c.best = u, c.target = target;
    if (chi <= c.accept || it == max_corrections) break;
    // The surfaces plus their error e at u: chi2 of (s(u') + e - d) = chi2 of (s(u') - (d - e)).
    const Vec s_u = sf.predict(u);
    for (size_t i = 0; i < d.size(); ++i) target[i] = d[i] - (y[i] - s_u[i]);
    SurfaceFit shifted(design, runs, target, noise, true);
    u = shifted.fit();
    surface = shifted.chi2(u);
  }
  c.accepted = best_run <= c.accept;
  return c;
}

}  // namespace dibble::loop
