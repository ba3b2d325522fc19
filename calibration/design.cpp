#include "design.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "rng.h"

namespace dibble::calibration {
namespace {

void need_factors(const std::vector<Factor>& f, size_t min, const char* what) {
  if (f.size() < min) throw std::invalid_argument(std::string(what) + " needs at least " + std::to_string(min) + " factors");
  for (const auto& x : f)
    if (!(x.high > x.low)) throw std::invalid_argument("factor " + x.key + ": high must exceed low");
}

void centres(Design& d, int n) {
  for (int c = 0; c < n; ++c) d.coded.push_back(std::vector<double>(d.factors.size(), 0.0)), d.point.push_back("centre");
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

std::vector<double> Design::actual(size_t run) const {
  std::vector<double> a(factors.size());
  for (size_t i = 0; i < a.size(); ++i) a[i] = factors[i].actual(coded[run][i]);
  return a;
}

std::vector<std::string> Design::overrides(size_t run) const {
  std::vector<std::string> o;
  const auto a = actual(run);
  for (size_t i = 0; i < a.size(); ++i) o.push_back(factors[i].key + "=" + num(a[i]));
  return o;
}

Design box_behnken(const std::vector<Factor>& f, int centre_points) {
  need_factors(f, 3, "a Box-Behnken design");
  Design d{"box-behnken", f, {}, {}};
  const size_t k = f.size();
  for (size_t i = 0; i < k; ++i)
    for (size_t j = i + 1; j < k; ++j)
      for (int a : {-1, 1})
        for (int b : {-1, 1}) {
          std::vector<double> x(k, 0.0);
          x[i] = a, x[j] = b;
          d.coded.push_back(x), d.point.push_back("edge");
        }
  centres(d, centre_points);
  return d;
}

Design central_composite(const std::vector<Factor>& f, int centre_points, bool face_centred) {
  need_factors(f, 2, "a central composite design");
  Design d{face_centred ? "central-composite (face-centred)" : "central-composite (rotatable)", f, {}, {}};
  const size_t k = f.size();
  for (size_t m = 0; m < (size_t(1) << k); ++m) {
    std::vector<double> x(k);
    for (size_t i = 0; i < k; ++i) x[i] = (m >> (k - 1 - i)) & 1 ? 1.0 : -1.0;
    d.coded.push_back(x), d.point.push_back("corner");
  }
  const double alpha = face_centred ? 1.0 : std::pow(double(size_t(1) << k), 0.25);
  for (size_t i = 0; i < k; ++i)
    for (double s : {-alpha, alpha}) {
      std::vector<double> x(k, 0.0);
      x[i] = s;
      d.coded.push_back(x), d.point.push_back("axial");
    }
  centres(d, centre_points);
  return d;
}

Design full_factorial(const std::vector<Factor>& f, int levels) {
  need_factors(f, 1, "a factorial design");
  if (levels < 2) throw std::invalid_argument("a factorial design needs at least 2 levels");
  Design d{"full-factorial", f, {}, {}};
  const size_t k = f.size();
  size_t total = 1;
  for (size_t i = 0; i < k; ++i) total *= levels;
  for (size_t m = 0; m < total; ++m) {
    std::vector<double> x(k);
    size_t r = m;
    for (size_t i = k; i-- > 0;) x[i] = -1.0 + 2.0 * double(r % levels) / (levels - 1), r /= levels;
    d.coded.push_back(x), d.point.push_back("grid");
  }
  return d;
}

Design latin_hypercube(const std::vector<Factor>& f, int runs, uint64_t seed) {
  need_factors(f, 1, "a Latin hypercube");
  if (runs < 2) throw std::invalid_argument("a Latin hypercube needs at least 2 runs");
  Design d{"latin-hypercube", f, std::vector<std::vector<double>>(runs, std::vector<double>(f.size())),
           std::vector<std::string>(runs, "lhs")};
  dem::Rng rng(seed);
  for (size_t i = 0; i < f.size(); ++i) {
    std::vector<int> perm(runs);
    for (int r = 0; r < runs; ++r) perm[r] = r;
    for (int r = runs - 1; r > 0; --r) std::swap(perm[r], perm[rng.next() % uint64_t(r + 1)]);  // Fisher-Yates
    for (int r = 0; r < runs; ++r) d.coded[r][i] = -1.0 + 2.0 * (perm[r] + rng.uniform()) / runs;
  }
  return d;
}

std::vector<std::vector<std::string>> ValueGrid::combinations() const {
  double count = 1;
  for (const auto& vals : values) count *= static_cast<double>(vals.size());
  if (count > kMaxCombinations)
    throw std::invalid_argument("the varied keys make " + num(count) + " combinations; at most " + std::to_string(kMaxCombinations) +
                                " (each is a run of its own): vary fewer values");
  std::vector<std::vector<std::string>> rows{{}};
  for (const auto& vals : values) {
    std::vector<std::vector<std::string>> next;
    for (const auto& r : rows)
      for (const auto& v : vals) {
        auto x = r;
        x.push_back(v);
        next.push_back(x);
      }
    rows = std::move(next);
  }
  return rows;
}

std::vector<std::string> parse_values(const std::string& text) {
  std::vector<std::string> out;
  if (text.find(':') != std::string::npos && text.find(',') == std::string::npos) {
    double a, b;
    int n;
    char c1, c2, extra;
    std::istringstream is(text);
    if (!(is >> a >> c1 >> b >> c2 >> n) || c1 != ':' || c2 != ':' || (is >> extra) || n < 2)
      throw std::invalid_argument("'" + text + "' is not a range FROM:TO:COUNT with COUNT >= 2 (e.g. 1.0:1.1:5)");
    if (n > kMaxValues)
      throw std::invalid_argument("'" + text + "' asks for " + std::to_string(n) + " values; at most " + std::to_string(kMaxValues) +
                                  " per key (each is a run of its own)");
    for (int i = 0; i < n; ++i) out.push_back(num(a + (b - a) * i / (n - 1)));
    return out;
  }
  std::istringstream is(text);
  for (std::string v; std::getline(is, v, ',');) {
    while (!v.empty() && v.front() == ' ') v.erase(v.begin());
    while (!v.empty() && v.back() == ' ') v.pop_back();
    if (v.empty()) throw std::invalid_argument("'" + text + "' has an empty value (values are separated by commas)");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument("no values in '" + text + "'");
  return out;
}

}  // namespace dibble::calibration
