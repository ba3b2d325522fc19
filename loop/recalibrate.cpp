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

// The response of each design point: the mean over its packings' runs (NaN where one is NaN).
std::vector<Response> mean_per_point(const std::vector<Response>& runs, const std::vector<size_t>& point_of, size_t points) {
  std::vector<Response> mean(points);
  std::vector<int> n(points, 0);
  for (size_t v = 0; v < runs.size(); ++v) {
    Response& m = mean[point_of[v]];
    if (n[point_of[v]]++ == 0) {
      m = runs[v];
      continue;
    }
    for (size_t c = 0; c < m.size(); ++c)
      for (size_t i = 0; i < m[c].model.size(); ++i) m[c].model[i] += runs[v][c].model[i];
  }
  for (size_t p = 0; p < points; ++p)
    for (auto& ch : mean[p])
      for (auto& y : ch.model) y /= n[p];
  return mean;
}

// What the surfaces were fitted to, one row per design point, packing and sample (packing "mean":
// the fitted value): point,packing,KEY...,experiment,channel,sample,value.
void design_rows(std::ostream& t, const std::vector<calibration::Factor>& box, const calibration::Design& design,
                 const std::vector<Response>& runs, const std::vector<size_t>& point_of, const std::vector<Response>& mean) {
  auto rows = [&](size_t point, const std::string& packing, const Response& r) {
    for (const auto& ch : r)
      for (size_t i = 0; i < ch.model.size(); ++i) {
        t << point << "," << packing;
        for (size_t k = 0; k < box.size(); ++k) t << "," << box[k].actual(design.coded[point][k]);
        t << "," << ch.experiment << "," << ch.channel << "," << i << "," << ch.model[i] << "\n";
      }
  };
  for (size_t p = 0; p < mean.size(); ++p) {
    int packing = 0;
    for (size_t v = 0; v < runs.size(); ++v)
      if (point_of[v] == p) rows(p, std::to_string(packing++), runs[v]);
    rows(p, "mean", mean[p]);
  }
}

}  // namespace

int recalibrate(const Request& c, std::ostream& log) {
  if (c.fits.empty()) throw std::invalid_argument("recalibrate: give at least one --fit KEY=LOW:HIGH");
  if (c.replicates < 1) throw std::invalid_argument("recalibrate: --replicates " + std::to_string(c.replicates) + ": at least 1");
  if (c.correct < 0) throw std::invalid_argument("recalibrate: --correct " + std::to_string(c.correct) + ": 0 or more");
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
  // Each design point on `replicates` packings (the seed ran each of its 29 points 3 times): its
  // response the packings' mean, so that one packing's noise, in a small lab test larger than what
  // the fitted keys change over the design's steps, does not steer the surface.
  const size_t packings = static_cast<size_t>(c.replicates);
  if (packings > 1 && replicate_variants(ex, m, {}, 1).empty())
    throw std::invalid_argument("recalibrate: --replicates " + std::to_string(c.replicates) +
                                ": no experiment of the file can be packed again (no factory seed, no test.seed)");
  const std::string tag = c.name.empty() ? m.name + "-recal" : c.name;
  // The model's packing noise, estimated on the model itself (the same runs compare and diagnose use).
  const Response own = run_variants(ex, m, {{"base", {}}}, o, "compare-" + m.name, log).front();
  const Scatter scatter = model_scatter(ex, m, own, o, log);
  const Response rep = o.scatter ? replicate_response(ex, m, o, log) : Response{};
  Vec d;
  std::vector<std::string> where;
  for (const auto& ch : own) {
    d.insert(d.end(), ch.measured.begin(), ch.measured.end());
    for (size_t i = 0; i < ch.t.size(); ++i) where.push_back(ch.experiment + "/" + ch.channel + "/" + phase_of(ch, i));
  }
  auto flat = [](const Response& r) {
    Vec y;
    for (const auto& ch : r) y.insert(y.end(), ch.model.begin(), ch.model.end());
    return y;
  };
  const calibration::Design design = recalibration_design(fits);
  // The runs of a point: `packings` packings of the model with the keys at coded u (ids PREFIX,
  // PREFIX-rep1, ...), the same packing seeds at every point (common random numbers).
  auto point_variants = [&](const std::string& prefix, const std::vector<double>& u) {
    const auto at = sets_at(fits, u);
    std::vector<Variant> v{{prefix, at}};
    for (auto x : replicate_variants(ex, m, at, c.replicates - 1)) {
      x.id = prefix + "-" + x.id;
      v.push_back(x);
    }
    return v;
  };
  std::vector<Variant> vars;
  std::vector<size_t> point_of;  // the design point of each variant
  for (size_t r = 0; r < design.runs(); ++r)
    for (auto& x : point_variants("r" + std::to_string(r), design.coded[r])) vars.push_back(x), point_of.push_back(r);
  log << "recalibrate: " << design.kind << " design of " << k << " key(s), " << design.runs() << " points per experiment";
  if (packings > 1) log << ", each the mean of " << packings << " packings (" << vars.size() << " runs)";
  log << "\n";
  const auto all = run_variants(ex, m, vars, o, "recalibrate-" + tag, log);
  const auto resp = mean_per_point(all, point_of, design.runs());
  // The noise the fit allows for. Each point a mean of several packings: the model's part is the
  // standard deviation of such a mean, from the design's own packings (their pooled spread around
  // each point's mean, no further runs), not one packing's scatter (model_scatter) nor none
  // (--no-scatter: then the optimum's check would hold the mean to the stated uncertainty alone,
  // and miss by the packings' noise). The correlation time of the packing noise from the model's
  // own run and its replicate (not a design run: its difference from the replicate would hold the
  // fitted effect).
  Scatter point_dof;
  const Scatter of_means = packings > 1 ? point_mean_scatter(all, point_of, design.runs(), &point_dof) : Scatter{};
  NoiseModel noise = response_noise(own, of_means.empty() ? scatter : of_means, rep);
  if (!of_means.empty()) {
    Vec nu;
    for (const auto& ch : point_dof) nu.insert(nu.end(), ch.begin(), ch.end());
    noise.set_dof(noise.dof_meas(), nu);
    log << "recalibrate: the packing noise of a point's mean, from the design's " << design.runs() << " points x " << packings
        << " packings (" << nu.front() << " degrees of freedom):";
    for (size_t c = 0; c < own.size(); ++c)
      if (!own[c].series) log << " " << own[c].experiment << "/" << own[c].channel << " " << of_means[c][0] << " " << own[c].unit << ";";
    log << "\n";
  }
  const auto plan = inference::smoothing(where, noise);
  // As the diagnosis does with its probes: every design run is the centre run plus its smoothed
  // difference from it, so that the runs' own packing noise (as large as the effects sought in
  // these small tests) does not make the per-sample surfaces wiggle.
  size_t centre = 0;
  for (size_t r = 0; r < design.runs(); ++r)
    if (std::all_of(design.coded[r].begin(), design.coded[r].end(), [](double u) { return u == 0; })) centre = r;
  const Vec ref = flat(resp[centre]);
  std::vector<Vec> runs;
  for (const auto& r : resp) {
    Vec y = flat(r), diff(y.size());
    for (size_t i = 0; i < y.size(); ++i) diff[i] = y[i] - ref[i];
    const Vec sm = inference::smoothed(diff, plan.seg, plan.width);
    for (size_t i = 0; i < y.size(); ++i) y[i] = std::isfinite(y[i]) ? ref[i] + sm[i] : y[i];
    runs.push_back(y);
  }
  SurfaceFit sf(design, runs, d, noise, true);
  std::vector<double> best = sf.fit();
  const double predicted = sf.chi2(best);
  // --correct N: the optimum run (the same packings as the design points), the surfaces shifted by
  // their error there, the optimum searched again, up to N times; the best run point is the answer.
  // A quadratic that cannot follow the response over the box (a bond strength past which the sample
  // no longer fails through its bonds: a knee) is made right where the answer lies (output space
  // mapping with a zero-order correction: Bandler et al., IEEE Trans. MTT 52 (2004) 337;
  // Koziel et al., ibid. 54 (2006) 2166). The intervals are those of the surfaces that gave the
  // answer (shifted by the correction that led to it).
  Vec answer_target = d;  // the measured values the answer's surfaces were fitted to
  std::ostringstream corr;
  corr << "iteration";
  for (const auto& f : fits) corr << "," << f.key;
  corr << ",surface_chi2,run_chi2\n";
  corr.precision(10);
  if (c.correct > 0) {
    int it = 0;
    const auto run_at = [&](const std::vector<double>& u) {
      const auto v = point_variants("c" + std::to_string(it++), u);
      return flat(mean_per_point(run_variants(ex, m, v, o, "recalibrate-" + tag, log), std::vector<size_t>(v.size(), 0), 1).front());
    };
    const CorrectedOptimum co = correct_optimum(design, runs, d, noise, best, c.correct, run_at);
    for (size_t s = 0; s < co.steps.size(); ++s) {
      const auto& st = co.steps[s];
      log << "  correction " << s << ": at";
      corr << s;
      for (size_t i = 0; i < k; ++i) log << " " << fits[i].key << " = " << fits[i].actual(st.u[i]), corr << "," << fits[i].actual(st.u[i]);
      log << " the model (mean of " << packings << " packings) has chi2 " << st.run_chi2 << " (the surfaces said " << st.surface_chi2
          << ")\n";
      corr << "," << st.surface_chi2 << "," << st.run_chi2 << "\n";
    }
    best = co.best, answer_target = co.target;
    log << "corrected optimum: chi2 " << co.steps[0].run_chi2 << " -> ";
    double least = INFINITY;
    for (const auto& st : co.steps) least = std::min(least, st.run_chi2);
    log << least << " (accepted at <= " << co.accept << ", the chi2 95 % point of " << d.size() << " samples)"
        << (co.accepted ? "" : ": NOT reached; the surfaces do not lead to the measured point") << "\n";
  }
  // The model at the answer, as the fit saw its points: with design points the mean of K packings,
  // the mean of the same K packings there (the correction runs, when one was made there: the pool
  // holds them), judged with the noise the fit and its check allowed for (stated (+) the design's
  // point-mean noise), so that the table below and the ledger say what the check said. (Before,
  // under --no-scatter one packing was held to the stated uncertainty alone: on the seed's peaks
  // chi2 14.7 beside a check that had accepted 1.8.) Else the model's ensemble (compare's).
  Response fitted;
  if (packings > 1) {
    const auto v = point_variants("opt", best);
    fitted = mean_per_point(run_variants(ex, m, v, o, "recalibrate-" + tag + "-verify", log), std::vector<size_t>(v.size(), 0), 1)
                 .front();
    add_scatter(fitted, of_means);
    log << "the recalibrated model: the mean of its " << packings << " packings, with the design's point-mean noise\n";
  } else {
    fitted = ensemble_response(ex, m, sets_at(fits, best), o, "recalibrate-" + tag + "-verify", log);
  }
  ModelVersion next = m;
  next.parent = m.name, next.name = tag, next.fitted_to = data_label(c);
  next.note = "dibble recalibrate:";
  if (packings > 1) next.note += " design points the mean of " + std::to_string(packings) + " packings;";
  if (c.correct > 0) next.note += " up to " + std::to_string(c.correct) + " corrections of the surfaces at the optimum;";
  for (const auto& f : fits) next.note += " " + f.key + " in [" + std::to_string(f.low) + ", " + std::to_string(f.high) + "]";
  for (const auto& f : fits)  // the fitted keys replace the model's values
    next.sets.erase(std::remove_if(next.sets.begin(), next.sets.end(), [&](auto& x) { return x.rfind(f.key + "=", 0) == 0; }),
                    next.sets.end());
  for (const auto& x : sets_at(fits, best)) next.sets.push_back(x);
  const std::string dir = c.out + "/recalibrate-" + tag;
  fs::create_directories(dir);
  save_model(next, dir + "/model.toml");
  // Profile-likelihood intervals (95 %), in the keys' units, on the surfaces that gave the answer
  // (shifted by a correction when one did); an end at the range's edge is open.
  const SurfaceFit isf(design, runs, answer_target, noise, true);
  std::ostringstream iv;
  iv << "key,value,lower,upper,lower_open,upper_open\n";
  log << "recalibrated (95 % profile-likelihood intervals):\n";
  for (size_t i = 0; i < k; ++i) {
    const auto in = isf.profile_interval(i, best);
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
  std::ostringstream dt;
  dt.precision(10);
  dt << "point,packing";
  for (const auto& f : fits) dt << "," << f.key;
  dt << ",experiment,channel,sample,value\n";
  design_rows(dt, fits, design, all, point_of, resp);
  write_file_atomically(dir + "/design.csv", dt.str());
  if (c.correct > 0) write_file_atomically(dir + "/corrections.csv", corr.str());
  report(fitted, next, c, ex, dir, log);
  log << "the recalibrated model: " << dir << "/model.toml\n";
  return 0;
}

}  // namespace dibble::loop
