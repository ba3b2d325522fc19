// dibble recalibrate: the model's parameters fitted to the measurements on calibration/'s
// machinery: a 3-level full factorial design of the fitted keys (any number of them), per measured
// sample a quadratic response surface of the model (least squares), the chi-square of the surfaces
// minimised over the design's box, and an ensemble run at the optimum that verifies it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <stdexcept>

#include "csv.h"
#include "design.h"
#include "optimise.h"
#include "response_surface.h"
#include "session.h"

namespace dibble::loop {
namespace fs = std::filesystem;
namespace {

std::vector<calibration::Factor> parse_fits(const std::vector<std::string>& fits) {
  std::vector<calibration::Factor> f;
  for (const auto& s : fits) {
    const auto eq = s.find('='), colon = s.find(':', eq);
    if (eq == std::string::npos || colon == std::string::npos) throw std::invalid_argument("--fit " + s + ": expected KEY=LOW:HIGH");
    f.push_back({s.substr(0, eq), parse_number(s.substr(eq + 1, colon - eq - 1), "--fit " + s + ": LOW"),
                 parse_number(s.substr(colon + 1), "--fit " + s + ": HIGH")});
    if (!(f.back().high > f.back().low)) throw std::invalid_argument("--fit " + s + ": HIGH must exceed LOW");
  }
  return f;
}

// "key=value" of every factor at coded point u (10 significant digits, as the design's).
std::vector<std::string> sets_at(const std::vector<calibration::Factor>& f, const std::vector<double>& u) {
  std::vector<std::string> s;
  for (size_t k = 0; k < f.size(); ++k) {
    char b[64];
    std::snprintf(b, sizeof b, "%.10g", f[k].actual(u[k]));
    s.push_back(f[k].key + "=" + b);
  }
  return s;
}

// Per flattened measured sample: the surface's coefficients (NaN where a run had no value), the
// measured value and its uncertainty.
struct Surfaces {
  std::vector<calibration::Term> terms;
  std::vector<std::vector<double>> coef;
  std::vector<double> d, s;
  double chi2(const std::vector<double>& u) const {
    std::vector<double> tv;  // the terms at u: the same for every sample
    for (const auto& t : terms) tv.push_back(calibration::term_value(t, u));
    double sum = 0;
    for (size_t i = 0; i < d.size(); ++i) {
      if (!std::isfinite(coef[i][0])) continue;
      double y = 0;
      for (size_t k = 0; k < terms.size(); ++k) y += coef[i][k] * tv[k];
      sum += std::pow((y - d[i]) / s[i], 2);
    }
    return sum;
  }
};

Surfaces fit_surfaces(const calibration::Design& design, const std::vector<Response>& resp) {
  Surfaces sf;
  sf.terms = calibration::quadratic_terms(design.factors.size());
  for (size_t ch = 0; ch < resp[0].size(); ++ch)
    for (size_t i = 0; i < resp[0][ch].t.size(); ++i) {
      sf.d.push_back(resp[0][ch].measured[i]), sf.s.push_back(resp[0][ch].sigma[i]);
      std::vector<double> y;
      for (size_t p = 0; p < design.runs(); ++p) y.push_back(resp[p][ch].model[i]);
      sf.coef.push_back(calibration::least_squares(design.coded, y, sf.terms));
    }
  return sf;
}

}  // namespace

int recalibrate(const Request& c, std::ostream& log) {
  if (c.fits.empty()) throw std::invalid_argument("recalibrate: give at least one --fit KEY=LOW:HIGH");
  const auto [ex, m, o] = open_session(c);
  const auto fits = parse_fits(c.fits);
  const size_t k = fits.size();
  {  // the fitted keys must be scenario keys (and the range inside what they allow) before anything runs
    ModelVersion probe = m;
    for (const double end : {-1.0, 1.0}) {
      probe.sets = m.sets;
      for (const auto& s : sets_at(fits, std::vector<double>(k, end))) probe.sets.push_back(s);
      check_scenarios(ex, probe, c.measurements);
    }
  }
  const calibration::Design design = calibration::full_factorial(fits, 3);
  std::vector<Variant> vars;
  for (size_t r = 0; r < design.runs(); ++r) vars.push_back({"r" + std::to_string(r), sets_at(fits, design.coded[r])});
  const std::string tag = c.name.empty() ? m.name + "-recal" : c.name;
  log << "recalibrate: " << design.kind << " design of " << k << " key(s), " << design.runs() << " runs per experiment\n";
  auto resp = run_variants(ex, m, vars, o, "recalibrate-" + tag, log);
  const auto scatter = model_scatter(ex, m, resp.front(), o, log);
  for (auto& r : resp) add_scatter(r, scatter);
  const Surfaces sf = fit_surfaces(design, resp);
  const std::vector<double> best =
      k == 1 ? std::vector<double>{calibration::minimise_1d([&](double u) { return sf.chi2({u}); }, -1, 1)}
             : calibration::minimise_box(k, [&](const std::vector<double>& u) { return sf.chi2(u); });
  const double predicted = sf.chi2(best);
  const Response fitted = ensemble_response(ex, m, sets_at(fits, best), o, "recalibrate-" + tag + "-verify", log);
  ModelVersion next = m;
  next.parent = m.name, next.name = tag, next.fitted_to = c.measurements;
  next.note = "dibble recalibrate:";
  for (const auto& f : fits) next.note += " " + f.key + " in [" + std::to_string(f.low) + ", " + std::to_string(f.high) + "]";
  for (const auto& f : fits)  // the fitted keys replace the model's values
    next.sets.erase(std::remove_if(next.sets.begin(), next.sets.end(), [&](auto& x) { return x.rfind(f.key + "=", 0) == 0; }),
                    next.sets.end());
  for (const auto& x : sets_at(fits, best)) next.sets.push_back(x);
  const std::string dir = c.out + "/recalibrate-" + tag;
  fs::create_directories(dir);
  save_model(next, dir + "/model.toml");
  log << "recalibrated:";
  for (size_t i = 0; i < k; ++i) {
    log << " " << fits[i].key << " = " << fits[i].actual(best[i]);
    if (std::fabs(best[i]) > 0.999) log << " (at the range's " << (best[i] > 0 ? "upper" : "lower") << " end: widen it)";
  }
  log << " (surface chi2 " << predicted << ")\n";
  report(fitted, next, c, ex, dir, log);
  log << "the recalibrated model: " << dir << "/model.toml\n";
  return 0;
}

}  // namespace dibble::loop
