#include "size_distribution.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace dibble::dem {

namespace {
std::string mm(double d) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g mm", d * 1e3);
  return b;
}
std::string g(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}
std::string pct(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f %%", 100 * x);
  return b;
}
const char* basis_name(SizeDistribution::Basis b) { return b == SizeDistribution::Basis::Mass ? "mass" : "number"; }
void check_range(double d_min, double d_max, const char* what) {
  if (!(d_min > 0 && d_max > d_min && std::isfinite(d_max)))
    throw std::invalid_argument(std::string(what) + " needs 0 < d_min < d_max (diameters in m), got [" + g(d_min) + ", " +
                                g(d_max) + "]");
}
constexpr int kBins = 10, kCellsPerBin = 256;
}  // namespace

// E[d^3] inside a cell, for its mass share and the mean volume.
double SizeDistribution::mean_d3(const Cell& c) {
  switch (c.shape) {
    case Shape::Point: return c.a * c.a * c.a;
    case Shape::NumberUniform: return (std::pow(c.b, 4) - std::pow(c.a, 4)) / (4 * (c.b - c.a));
    case Shape::MassUniform: return (c.b - c.a) / (0.5 * (1 / (c.a * c.a) - 1 / (c.b * c.b)));  // ∫d^3 d^-3 / ∫d^-3
  }
  return 0;
}

double SizeDistribution::within_number_cdf(const Cell& c, double d) {
  if (d >= c.b) return 1;
  if (d < c.a) return 0;
  switch (c.shape) {
    case Shape::Point: return 1;
    case Shape::NumberUniform: return (d - c.a) / (c.b - c.a);
    case Shape::MassUniform: return (1 / (c.a * c.a) - 1 / (d * d)) / (1 / (c.a * c.a) - 1 / (c.b * c.b));
  }
  return 0;
}

double SizeDistribution::within_mass_cdf(const Cell& c, double d) {
  if (d >= c.b) return 1;
  if (d < c.a) return 0;
  switch (c.shape) {
    case Shape::Point: return 1;
    case Shape::NumberUniform: return (std::pow(d, 4) - std::pow(c.a, 4)) / (std::pow(c.b, 4) - std::pow(c.a, 4));
    case Shape::MassUniform: return (d - c.a) / (c.b - c.a);
  }
  return 0;
}

// On entry each cell's p holds its weight by `basis` (its share of the mass or of the count).
void SizeDistribution::finish(Basis basis) {
  double pt = 0, mt = 0;
  for (Cell& c : cells_) {
    if (basis == Basis::Mass) c.m = c.p, c.p = c.m / mean_d3(c);  // n ∝ f_M / E[d^3]
    else c.m = c.p * mean_d3(c);
    pt += c.p, mt += c.m;
  }
  if (!(pt > 0 && mt > 0 && std::isfinite(pt) && std::isfinite(mt)))
    throw std::invalid_argument("the size distribution has no weight inside its range");
  cum_.clear();
  double acc = 0;
  for (Cell& c : cells_) c.p /= pt, c.m /= mt, acc += c.p, cum_.push_back(acc);
  cum_.back() = 1.0;
  d_min_ = cells_.front().a, d_max_ = cells_.back().b;
}

void SizeDistribution::make_bins(int per_bin) {
  bins_.clear();
  for (size_t k = 0; k < cells_.size(); k += per_bin) {
    Bin b{cells_[k].a, cells_[k].b, 0, 0};
    for (size_t j = k; j < std::min(cells_.size(), k + per_bin); ++j)
      b.hi = cells_[j].b, b.mass_fraction += cells_[j].m, b.number_fraction += cells_[j].p;
    bins_.push_back(b);
  }
}

SizeDistribution SizeDistribution::discrete(const std::vector<std::pair<double, double>>& sizes, Basis basis) {
  if (sizes.empty()) throw std::invalid_argument("discrete sizes need at least one row [diameter, fraction]");
  auto s = sizes;
  std::sort(s.begin(), s.end());
  SizeDistribution d;
  for (size_t k = 0; k < s.size(); ++k) {
    if (!(s[k].first > 0 && std::isfinite(s[k].first)))
      throw std::invalid_argument("row " + std::to_string(k + 1) + ": diameter must be > 0 m");
    if (!(s[k].second >= 0 && std::isfinite(s[k].second)))
      throw std::invalid_argument("row " + std::to_string(k + 1) + ": fraction must be >= 0");
    if (k && s[k].first == s[k - 1].first)
      throw std::invalid_argument("the diameter " + mm(s[k].first) + " is listed twice");
    if (s[k].second > 0) d.cells_.push_back({s[k].first, s[k].first, Shape::Point, s[k].second});
  }
  if (d.cells_.empty()) throw std::invalid_argument("every fraction is 0");
  d.finish(basis);
  d.make_bins(1);
  std::ostringstream os;
  os << "discrete by " << basis_name(basis) << ":";
  for (const Cell& c : d.cells_) os << " " << mm(c.a) << " " << pct(basis == Basis::Mass ? c.m : c.p) << ";";
  d.text_ = os.str();
  return d;
}

SizeDistribution SizeDistribution::uniform(double d_min, double d_max, Basis basis) {
  check_range(d_min, d_max, "uniform");
  SizeDistribution d;
  const double h = (d_max - d_min) / kBins;
  for (int k = 0; k < kBins; ++k)
    d.cells_.push_back({d_min + k * h, k + 1 == kBins ? d_max : d_min + (k + 1) * h,
                        basis == Basis::Mass ? Shape::MassUniform : Shape::NumberUniform, h});
  d.finish(basis);
  d.make_bins(1);
  d.text_ = "uniform by " + std::string(basis_name(basis)) + " in [" + mm(d_min) + ", " + mm(d_max) + "]";
  return d;
}

// Normal and log-normal: kBins reporting bins of kCellsPerBin cells, each cell weighted by the
// density at its midpoint times its width (midpoint rule; with 2,560 cells the CDF error is < 1e-6).
namespace {
struct Span {
  double a, b, w;
};
template <class Pdf>
std::vector<Span> tabulate(double lo, double hi, bool log_spaced, Pdf pdf) {
  const int n = kBins * kCellsPerBin;
  auto at = [&](int k) { return k == n ? hi : log_spaced ? lo * std::pow(hi / lo, double(k) / n) : lo + (hi - lo) * k / n; };
  std::vector<Span> v;
  for (int k = 0; k < n; ++k) {
    const double a = at(k), b = at(k + 1);
    v.push_back({a, b, pdf(0.5 * (a + b)) * (b - a)});
  }
  return v;
}
}  // namespace

SizeDistribution SizeDistribution::normal(double mean, double sd, double d_min, double d_max, Basis basis) {
  check_range(d_min, d_max, "normal");
  if (!(sd > 0 && std::isfinite(sd) && mean > 0 && std::isfinite(mean)))
    throw std::invalid_argument("normal needs mean > 0 and sd > 0 (m)");
  const auto cw = tabulate(d_min, d_max, false, [&](double x) { return std::exp(-0.5 * std::pow((x - mean) / sd, 2)); });
  SizeDistribution d;
  const Shape sh = basis == Basis::Mass ? Shape::MassUniform : Shape::NumberUniform;
  for (const Span& c : cw) d.cells_.push_back({c.a, c.b, sh, c.w});
  d.finish(basis);
  d.make_bins(kCellsPerBin);
  d.text_ = "normal by " + std::string(basis_name(basis)) + ", mean " + mm(mean) + ", sd " + mm(sd) + ", truncated to [" +
            mm(d_min) + ", " + mm(d_max) + "]";
  return d;
}

SizeDistribution SizeDistribution::lognormal(double median, double sigma, double d_min, double d_max, Basis basis) {
  check_range(d_min, d_max, "lognormal");
  if (!(sigma > 0 && std::isfinite(sigma) && median > 0 && std::isfinite(median)))
    throw std::invalid_argument("lognormal needs a median > 0 (m) and sigma > 0 (of ln d)");
  // f(d) = exp(-(ln d - ln d50)^2 / (2 sigma^2)) / d
  const auto cw = tabulate(d_min, d_max, true, [&](double x) { return std::exp(-0.5 * std::pow(std::log(x / median) / sigma, 2)) / x; });
  SizeDistribution d;
  const Shape sh = basis == Basis::Mass ? Shape::MassUniform : Shape::NumberUniform;
  for (const Span& c : cw) d.cells_.push_back({c.a, c.b, sh, c.w});
  d.finish(basis);
  d.make_bins(kCellsPerBin);
  d.text_ = "log-normal by " + std::string(basis_name(basis)) + ", median " + mm(median) + ", sigma(ln d) " + g(sigma) + ", truncated to [" + mm(d_min) + ", " + mm(d_max) + "]";
  return d;
}

SizeDistribution SizeDistribution::sieve(const std::vector<std::pair<double, double>>& curve) {
  if (curve.size() < 2) throw std::invalid_argument("a sieve curve needs at least two rows [sieve size, passing]");
  for (size_t k = 0; k < curve.size(); ++k) {
    const auto [s, p] = curve[k];
    const std::string row = "row " + std::to_string(k + 1) + ": ";
    if (!(s > 0 && std::isfinite(s))) throw std::invalid_argument(row + "sieve size must be > 0 m");
    if (!(p >= 0 && p <= 1)) throw std::invalid_argument(row + "passing must be a fraction in [0, 1], got " + g(p));
    if (k && !(s > curve[k - 1].first)) throw std::invalid_argument(row + "sieve sizes must increase");
    if (k && p < curve[k - 1].second)
      throw std::invalid_argument(row + "passing must not decrease with sieve size (" + g(p) + " after " +
                                  g(curve[k - 1].second) + ")");
  }
  SizeDistribution d;
  for (size_t k = 1; k < curve.size(); ++k)
    if (curve[k].second > curve[k - 1].second)
      d.cells_.push_back({curve[k - 1].first, curve[k].first, Shape::MassUniform, curve[k].second - curve[k - 1].second});
  if (d.cells_.empty()) throw std::invalid_argument("the curve passes the same fraction at every sieve: no mass between them");
  const double below = curve.front().second, above = 1 - curve.back().second;
  if (below > 0)
    d.notes_.push_back(pct(below) + " of the mass passes the smallest sieve (" + mm(curve.front().first) +
                       "): finer particles are not drawn, the curve is renormalised to its sieves");
  if (above > 1e-12)
    d.notes_.push_back(pct(above) + " of the mass is retained on the largest sieve (" + mm(curve.back().first) +
                       "): coarser particles are not drawn, the curve is renormalised to its sieves");
  d.finish(Basis::Mass);
  d.make_bins(1);
  d.text_ = "sieve curve by mass, " + std::to_string(curve.size()) + " sieves, " + mm(d.d_min_) + " to " + mm(d.d_max_);
  return d;
}

double SizeDistribution::sample_diameter(Rng& rng) const {
  const double u = rng.uniform(), w = rng.uniform();
  const size_t k = std::min<size_t>(std::upper_bound(cum_.begin(), cum_.end(), u) - cum_.begin(), cells_.size() - 1);
  const Cell& c = cells_[k];
  switch (c.shape) {
    case Shape::Point: return c.a;
    case Shape::NumberUniform: return c.a + w * (c.b - c.a);
    case Shape::MassUniform: {  // invert (a^-2 - x^-2) / (a^-2 - b^-2) = w
      const double ia = 1 / (c.a * c.a), ib = 1 / (c.b * c.b);
      return std::clamp(1 / std::sqrt(ia - w * (ia - ib)), c.a, c.b);
    }
  }
  return c.a;
}

double SizeDistribution::mean_volume() const {
  double e = 0;
  for (const Cell& c : cells_) e += c.p * mean_d3(c);
  return M_PI / 6 * e;
}

double SizeDistribution::number_cdf(double d) const {
  double s = 0;
  for (const Cell& c : cells_) s += c.p * within_number_cdf(c, d);
  return std::min(1.0, s);
}

double SizeDistribution::mass_cdf(double d) const {
  double s = 0;
  for (const Cell& c : cells_) s += c.m * within_mass_cdf(c, d);
  return std::min(1.0, s);
}

int SizeDistribution::bin_of(double d) const {
  int best = 0;
  double dist = 1e300;
  for (size_t k = 0; k < bins_.size(); ++k) {
    const Bin& b = bins_[k];
    if (b.lo == b.hi) {
      if (std::abs(d - b.lo) < dist) dist = std::abs(d - b.lo), best = int(k);
    } else if (d >= b.lo && (d < b.hi || k + 1 == bins_.size())) {
      return int(k);
    } else {
      const double x = d < b.lo ? b.lo - d : d - b.hi;
      if (x < dist) dist = x, best = int(k);
    }
  }
  return best;
}

void SizeReport::add(const SizeDistribution& d, double diameter, double m) {
  if (target.empty()) {
    target = d.bins();
    count.assign(target.size(), 0);
    mass.assign(target.size(), 0.0);
  }
  const int k = d.bin_of(diameter);
  ++count[k];
  mass[k] += m;
}

std::vector<std::string> SizeReport::columns() {
  return {"size_lo [m]", "size_hi [m]", "target_mass_fraction [-]", "inserted_mass_fraction [-]",
          "target_number_fraction [-]", "inserted_number_fraction [-]", "inserted_count [-]"};
}

std::vector<double> SizeReport::rows(double t) const {
  long n = 0;
  double mt = 0;
  for (size_t k = 0; k < count.size(); ++k) n += count[k], mt += mass[k];
  std::vector<double> r;
  for (size_t k = 0; k < target.size(); ++k)
    r.insert(r.end(), {t, target[k].lo, target[k].hi, target[k].mass_fraction, mt > 0 ? mass[k] / mt : 0,
                       target[k].number_fraction, n > 0 ? double(count[k]) / n : 0, double(count[k])});
  return r;
}

std::string SizeReport::text(const std::string& factory) const {
  long n = 0;
  double mt = 0;
  for (size_t k = 0; k < count.size(); ++k) n += count[k], mt += mass[k];
  std::ostringstream os;
  os << "factory " << factory << " size distribution, inserted against target (" << n << " particles):\n"
     << "  size [mm]            mass: target  inserted   number: target  inserted\n";
  double worst = 0;
  char line[160];
  for (size_t k = 0; k < target.size(); ++k) {
    const double im = mt > 0 ? mass[k] / mt : 0, in = n > 0 ? double(count[k]) / n : 0;
    worst = std::max(worst, std::abs(im - target[k].mass_fraction));
    const std::string size = target[k].lo == target[k].hi
                                 ? mm(target[k].lo)
                                 : [&] {
                                     char b[48];
                                     std::snprintf(b, sizeof b, "%.4g-%.4g", target[k].lo * 1e3, target[k].hi * 1e3);
                                     return std::string(b);
                                   }();
    std::snprintf(line, sizeof line, "  %-18s %12.4f %9.4f %16.4f %9.4f\n", size.c_str(), target[k].mass_fraction, im,
                  target[k].number_fraction, in);
    os << line;
  }
  std::snprintf(line, sizeof line, "  largest mass-fraction difference: %.4f\n", worst);
  os << line;
  return os.str();
}

}  // namespace dibble::dem
