// dibble recalibrate: the model's parameters fitted to the measurements on calibration/'s
// machinery: a design of the fitted keys (any number: surface_fit.h's recalibration_design), per
// measured sample a quadratic response surface of the model (least squares), the chi-square of the
// surfaces under the correlated-noise model minimised over the design's box, a profile-likelihood
// interval per key, and an ensemble run at the optimum that verifies it.
#include <algorithm>
#include "atomic_file.h"
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "csv.h"
#include "design.h"
#include "optimise.h"
#include "response_surface.h"
#include "inference.h"
#include "response_noise.h"
#include "session.h"
#include "surface_fit.h"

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
  const calibration::Design design = recalibration_design(fits);
  std::vector<Variant> vars;
  for (size_t r = 0; r < design.runs(); ++r) vars.push_back({"r" + std::to_string(r), sets_at(fits, design.coded[r])});
  const std::string tag = c.name.empty() ? m.name + "-recal" : c.name;
  log << "recalibrate: " << design.kind << " design of " << k << " key(s), " << design.runs() << " runs per experiment\n";
  const auto resp = run_variants(ex, m, vars, o, "recalibrate-" + tag, log);
  // The model's packing noise, estimated on the model itself (the same runs compare and diagnose use).
  const Response own = run_variants(ex, m, {{"base", {}}}, o, "compare-" + m.name, log).front();
  const Scatter scatter = model_scatter(ex, m, own, o, log);
  const Response rep = o.scatter ? replicate_response(ex, m, o, log) : Response{};
  Vec d;
  std::vector<std::string> where;
  for (const auto& ch : resp.front()) {
    d.insert(d.end(), ch.measured.begin(), ch.measured.end());
    for (size_t i = 0; i < ch.t.size(); ++i) where.push_back(ch.experiment + "/" + ch.channel + "/" + phase_of(ch, i));
  }
  // The correlation time of the packing noise from the model's own run and its replicate (not a design run:
  // its difference from the replicate would hold the fitted effect).
  const NoiseModel noise = response_noise(own, scatter, rep);
  // As the diagnosis does with its probes: every design run is the centre run plus its smoothed
  // difference from it, so that the runs' own packing noise (as large as the effects sought in
  // these small tests) does not make the per-sample surfaces wiggle.
  size_t centre = 0;
  for (size_t r = 0; r < design.runs(); ++r)
    if (std::all_of(design.coded[r].begin(), design.coded[r].end(), [](double u) { return u == 0; })) centre = r;
  auto flat = [](const Response& r) {
    Vec y;
    for (const auto& ch : r) y.insert(y.end(), ch.model.begin(), ch.model.end());
    return y;
  };
  const Vec ref = flat(resp[centre]);
  const auto plan = inference::smoothing(where, noise);
  std::vector<Vec> runs;
  for (const auto& r : resp) {
    Vec y = flat(r), diff(y.size());
    for (size_t i = 0; i < y.size(); ++i) diff[i] = y[i] - ref[i];
    const Vec s = inference::smoothed(diff, plan.seg, plan.width);
    for (size_t i = 0; i < y.size(); ++i) y[i] = std::isfinite(y[i]) ? ref[i] + s[i] : y[i];
    runs.push_back(y);
  }
  SurfaceFit sf(design, runs, d, noise, true);
  const std::vector<double> best = sf.fit();
  const double predicted = sf.chi2(best);
  const Response fitted = ensemble_response(ex, m, sets_at(fits, best), o, "recalibrate-" + tag + "-verify", log);
  ModelVersion next = m;
  next.parent = m.name, next.name = tag, next.fitted_to = data_label(c);
  next.note = "dibble recalibrate:";
  for (const auto& f : fits) next.note += " " + f.key + " in [" + std::to_string(f.low) + ", " + std::to_string(f.high) + "]";
  for (const auto& f : fits)  // the fitted keys replace the model's values
    next.sets.erase(std::remove_if(next.sets.begin(), next.sets.end(), [&](auto& x) { return x.rfind(f.key + "=", 0) == 0; }),
                    next.sets.end());
  for (const auto& x : sets_at(fits, best)) next.sets.push_back(x);
  const std::string dir = c.out + "/recalibrate-" + tag;
  fs::create_directories(dir);
  save_model(next, dir + "/model.toml");
  // Profile-likelihood intervals (95 %), in the keys' units; an end at the range's edge is open.
  std::ostringstream iv;
  iv << "key,value,lower,upper,lower_open,upper_open\n";
  log << "recalibrated (95 % profile-likelihood intervals):\n";
  for (size_t i = 0; i < k; ++i) {
    const auto in = sf.profile_interval(i, best);
    char b[300];
    std::snprintf(b, sizeof b, "  %s = %.5g [%s%.4g, %.4g%s]", fits[i].key.c_str(), fits[i].actual(best[i]), in.lo_open ? "<= " : "",
                  fits[i].actual(in.lo), fits[i].actual(in.hi), in.hi_open ? " or more" : "");
    log << b;
    if (std::fabs(best[i]) > 0.999) log << " (at the range's " << (best[i] > 0 ? "upper" : "lower") << " end: widen it)";
    else if (in.lo_open || in.hi_open) log << " (the interval reaches the range's end: the data do not bound it there)";
    log << "\n";
    iv << fits[i].key << "," << fits[i].actual(best[i]) << "," << fits[i].actual(in.lo) << "," << fits[i].actual(in.hi) << "," << in.lo_open
       << "," << in.hi_open << "\n";
  }
  log << "surface chi2 at the optimum " << predicted << " over " << d.size() << " samples\n";
  write_file_atomically(dir + "/intervals.csv", iv.str());
  report(fitted, next, c, ex, dir, log);
  log << "the recalibrated model: " << dir << "/model.toml\n";
  return 0;
}

}  // namespace dibble::loop
