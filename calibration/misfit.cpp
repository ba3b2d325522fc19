#include "misfit.h"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <limits>

namespace dibble::calibration {

std::vector<double> resample(const std::vector<double>& mt, const std::vector<double>& mv, const std::vector<double>& t) {
  std::vector<double> out(t.size(), NAN);
  if (mt.empty()) return out;
  for (size_t k = 0; k < t.size(); ++k) {
    const double lo = k ? 0.5 * (t[k - 1] + t[k]) : t[k] - (t.size() > 1 ? 0.5 * (t[1] - t[0]) : 0);
    const double hi = k + 1 < t.size() ? 0.5 * (t[k] + t[k + 1]) : t[k] + (t.size() > 1 ? 0.5 * (t[k] - t[k - 1]) : 0);
    if (t[k] < mt.front() - 1e-12 || t[k] > mt.back() + 1e-12) continue;
    double sum = 0;
    int n = 0;
    for (size_t j = std::lower_bound(mt.begin(), mt.end(), lo) - mt.begin(); j < mt.size() && mt[j] <= hi; ++j) sum += mv[j], ++n;
    if (n) {
      out[k] = sum / n;
    } else {  // no model sample inside: linear interpolation
      const size_t j = std::min<size_t>(std::max<size_t>(std::lower_bound(mt.begin(), mt.end(), t[k]) - mt.begin(), 1), mt.size() - 1);
      const double a = mt[j] > mt[j - 1] ? (t[k] - mt[j - 1]) / (mt[j] - mt[j - 1]) : 0;
      out[k] = mv[j - 1] + a * (mv[j] - mv[j - 1]);
    }
  }
  return out;
}

namespace {
// Mean square difference of measured(t) and model(t + shift) on the common samples (linear interpolation).
double shifted_msd(const std::vector<double>& t, const std::vector<double>& d, const std::vector<double>& m, double shift) {
  double s = 0;
  int n = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    const double tt = t[k] + shift;
    if (tt < t.front() || tt > t.back()) continue;
    const size_t j = std::min<size_t>(std::max<size_t>(std::lower_bound(t.begin(), t.end(), tt) - t.begin(), 1), t.size() - 1);
    const double a = t[j] > t[j - 1] ? (tt - t[j - 1]) / (t[j] - t[j - 1]) : 0;
    const double mv = m[j - 1] + a * (m[j] - m[j - 1]);
    if (std::isfinite(mv) && std::isfinite(d[k])) s += (mv - d[k]) * (mv - d[k]), ++n;
  }
  return n > static_cast<int>(t.size() / 2) ? s / n : std::numeric_limits<double>::infinity();
}
}  // namespace

Misfit misfit(const std::vector<double>& t, const std::vector<double>& d, const std::vector<double>& m,
              const std::vector<double>& sigma) {
  Misfit r;
  double dmin = INFINITY, dmax = -INFINITY, mmax = -INFINITY, sq = 0;
  for (size_t k = 0; k < d.size(); ++k) {
    if (!std::isfinite(m[k])) continue;
    const double e = m[k] - d[k];
    ++r.n, sq += e * e, r.bias += e, r.chi2 += e * e / (sigma[k] * sigma[k]);
    dmin = std::min(dmin, d[k]), dmax = std::max(dmax, d[k]), mmax = std::max(mmax, m[k]);
  }
  if (!r.n) return r;
  r.rmse = std::sqrt(sq / r.n);
  r.bias /= r.n;
  const double span = d.size() > 1 ? dmax - dmin : std::fabs(dmax);
  r.nrmse = span > 0 ? r.rmse / span : NAN;
  r.peak_error = mmax - dmax;
  if (t.size() > 2) {
    // The shift minimising the squared difference: the model at t + lag matches the measurement at
    // t, so a positive lag is a model late by that much.
    const double range = 0.2 * (t.back() - t.front());
    r.lag = minimise_1d([&](double s) { return shifted_msd(t, d, m, s); }, -range, range, 81);
  }
  return r;
}

double chi2_p_value(double chi2, double dof) {
  if (dof <= 0) return NAN;
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(dof), std::max(chi2, 0.0)));
}

double minimise_1d(const std::function<double(double)>& f, double lo, double hi, int n) {
  double best = lo, fb = f(lo);
  const double h = (hi - lo) / (n - 1);
  for (int k = 1; k < n; ++k)
    if (const double x = lo + k * h, fx = f(x); fx < fb) best = x, fb = fx;
  // Golden section on the bracket around the best grid point (Press et al., Numerical Recipes 10.2).
  double a = std::max(lo, best - h), b = std::min(hi, best + h);
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - g * (b - a), e = a + g * (b - a), fc = f(c), fe = f(e);
  for (int k = 0; k < 60; ++k) {
    if (fc < fe) b = e, e = c, fe = fc, c = b - g * (b - a), fc = f(c);
    else a = c, c = e, fc = fe, e = a + g * (b - a), fe = f(e);
  }
  const double x = 0.5 * (a + b);
  return f(x) <= fb ? x : best;
}

}  // namespace dibble::calibration
