#include "diagnose.h"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <sstream>

#include "effect.h"
#include "effects.h"
#include "experiment_type.h"

namespace dibble::loop {
namespace {
// A candidate is supported when it removes more (correlation-weighted) chi-square than the
// likelihood-ratio test at p = 0.001 for one parameter (10.83) plus what another packing removes.
constexpr double kLikelihoodRatio = 10.83;
}  // namespace

std::vector<std::string> mechanism_types(const std::vector<Experiment>& ex) {
  std::vector<std::string> t;
  for (const auto& e : ex)
    if (e.type_of().has_mechanism() && std::find(t.begin(), t.end(), e.type) == t.end()) t.push_back(e.type);
  return t;
}

std::vector<std::string> Candidate::sets(double strength) const {
  const std::string section = mechanism() ? "mechanism" : "pairs." + pair, key = mechanism() ? "effects" : "extras";
  std::string list = "[";
  for (const auto& x : existing) list += "\"" + x + "\", ";
  list += "\"" + effect + "\"]";
  std::ostringstream v;
  v.precision(10);
  v << strength;
  std::vector<std::string> s;
  if (std::find(existing.begin(), existing.end(), effect) == existing.end()) s.push_back(section + "." + key + "=" + list);
  s.push_back(section + "." + param + "=" + v.str());
  return s;
}

std::string Candidate::label() const { return mechanism() ? effect + " (mechanism)" : effect + " on " + pair; }

std::vector<Candidate> find_candidates(const std::vector<PairInfo>& pairs, const MechanismInfo& mech,
                                       const std::map<std::string, double>& ranges) {
  std::vector<Candidate> out;
  if (mech.present)
    for (const auto& me : mechanism::mechanism_effects()) {
      const bool on = std::find(mech.effects.begin(), mech.effects.end(), me.name) != mech.effects.end();
      const auto v = std::find_if(mech.values.begin(), mech.values.end(), [&](auto& x) { return x.first == me.param; });
      if (on && v != mech.values.end() && v->second != 0) continue;
      Candidate c{me.name, "mechanism", me.param, me.unit, me.diagnosis_max, {}};
      for (const auto& x : mech.effects)
        if (x != me.name) c.existing.push_back(x);
      for (const std::string key : {me.name, me.name + "." + me.param})
        if (auto it = ranges.find(key); it != ranges.end()) c.hi = std::min(it->second, me.max);
      out.push_back(c);
    }
  for (const auto* info : models::Registry::instance().all()) {
    if (info->role != models::Role::Extra || info->strength.empty()) continue;
    const auto spec = std::find_if(info->params.begin(), info->params.end(), [&](auto& p) { return p.name == info->strength; });
    for (const auto& p : pairs) {
      if ((info->diagnosis_pairs == "particle-particle" && !p.particle_particle) ||
          (info->diagnosis_pairs == "particle-wall" && p.particle_particle))
        continue;
      const bool has = std::find(p.extras.begin(), p.extras.end(), info->name) != p.extras.end();
      const auto v = std::find_if(p.values.begin(), p.values.end(), [&](auto& x) { return x.first == info->strength; });
      if (has && v != p.values.end() && v->second != 0) continue;  // present and on: recalibrate it instead
      Candidate c{info->name, p.name, info->strength, spec->unit, info->diagnosis_max > 0 ? info->diagnosis_max : spec->max, {}};
      for (const auto& x : p.extras)
        if (x != info->name) c.existing.push_back(x);
      for (const std::string key : {info->name, info->name + "." + info->strength})
        if (auto it = ranges.find(key); it != ranges.end()) c.hi = std::min(it->second, spec->max);
      out.push_back(c);
    }
  }
  // A --range that names no candidate is a typo, not a wish: say which ones there are.
  for (const auto& [key, hi] : ranges) {
    const bool used = std::any_of(out.begin(), out.end(), [&](const Candidate& c) { return key == c.effect || key == c.effect + "." + c.param; });
    if (!used) {
      std::string known;
      for (const auto& c : out) known += (known.empty() ? "" : ", ") + c.effect + "." + c.param;
      throw std::invalid_argument("--range " + key + ": no candidate effect of that name (candidates: " + known + ")");
    }
  }
  return out;
}

namespace {

// The samples of a response flattened: measured, sigma, model; and where each sample lies.
struct Flat {
  std::vector<double> d, s, y;
  std::vector<double> w;             // weight of the sample in a fit (correlated model noise counts tau times)
  std::vector<double> sc;            // the model's scatter of its channel (part of s)
  std::vector<std::string> where;    // experiment/channel/phase
  std::vector<std::string> channel;  // experiment/channel
};
Flat flatten(const Response& r) {
  Flat f;
  for (const auto& c : r)
    for (size_t i = 0; i < c.t.size(); ++i) {
      const std::string phase = phase_of(c, i);
      f.d.push_back(c.measured[i]), f.s.push_back(c.sigma[i]), f.y.push_back(c.model[i]), f.w.push_back(1.0), f.sc.push_back(0.0);
      f.where.push_back(c.experiment + "/" + c.channel + "/" + phase);
      f.channel.push_back(c.experiment + "/" + c.channel);
    }
  return f;
}

// A perturbation run differs from the baseline by the effect's signature plus a new realisation of
// the particle-scale noise (a DEM bed is chaotic: any change gives other force fluctuations). The
// signature of a physical effect is smooth in time; the noise is not. So the difference is smoothed
// with a centred moving average of 2 w + 1 samples within each channel and phase: otherwise a fit
// could lower chi-square by averaging two noise realisations, whatever the effect.
Flat smoothed(const Flat& run, const Flat& base, int w = 3) {
  Flat out = run;
  for (size_t i = 0; i < run.y.size(); ++i) {
    double sum = 0;
    int n = 0;
    for (long j = static_cast<long>(i) - w; j <= static_cast<long>(i) + w; ++j)
      if (j >= 0 && j < static_cast<long>(run.y.size()) && base.where[j] == base.where[i] && std::isfinite(run.y[j]) &&
          std::isfinite(base.y[j]))
        sum += run.y[j] - base.y[j], ++n;
    out.y[i] = n ? base.y[i] + sum / n : NAN;
  }
  return out;
}

// DEM packing noise is correlated in time (a stiffer packing pushes back harder all along), so
// neighbouring samples are not independent and a fitted signature can follow the noise. Per
// channel, the lag-1 autocorrelation rho of the model's own noise (replicate minus baseline) gives
// the AR(1) integrated correlation time tau = (1 + rho) / (1 - rho) in samples (Box & Jenkins;
// the effective sample size n / tau). The measurement's own noise stays white: a sample's variance
// s^2 = sigma_meas^2 + scatter^2 counts as sigma_meas^2 + tau scatter^2, i.e. it weighs
// s^2 / (sigma_meas^2 + tau scatter^2) in the fits.
void correlation_weights(Flat& b, const Response* rep) {
  if (!rep) return;
  const Flat r = flatten(*rep);
  std::map<std::string, std::pair<double, double>> acc;  // channel -> (sum d_i d_i+1, sum d_i^2)
  std::map<std::string, int> count;
  for (size_t i = 0; i < b.y.size(); ++i) {
    const double di = r.y[i] - b.y[i];
    if (!std::isfinite(di)) continue;
    ++count[b.channel[i]];
    acc[b.channel[i]].second += di * di;
    if (i + 1 < b.y.size() && b.channel[i + 1] == b.channel[i] && std::isfinite(r.y[i + 1] - b.y[i + 1]))
      acc[b.channel[i]].first += di * (r.y[i + 1] - b.y[i + 1]);
  }
  for (size_t i = 0; i < b.y.size(); ++i) {
    const auto& [c1, c0] = acc[b.channel[i]];
    const double rho = c0 > 0 ? std::clamp(c1 / c0, 0.0, 0.99) : 0.0;
    const double tau = std::min((1 + rho) / (1 - rho), static_cast<double>(std::max(count[b.channel[i]], 1)));
    const double s2 = b.s[i] * b.s[i], m2 = b.sc[i] * b.sc[i];
    b.w[i] = s2 / (s2 - m2 + tau * m2);
  }
}

}  // namespace

Diagnosis diagnose(const std::vector<Experiment>& ex, const ModelVersion& m, const LoopOptions& o,
                   const std::map<std::string, double>& ranges, std::ostream& log, Response* base_out) {
  Response base = run_variants(ex, m, {{"base", {}}}, o, "compare-" + m.name, log).front();
  const Scatter scatter = model_scatter(ex, m, base, o, log);
  add_scatter(base, scatter);
  if (base_out) *base_out = base;
  const auto cands = find_candidates(soil_pairs(ex, m), mechanism_info(ex, m), ranges);
  std::vector<Variant> vars;
  for (size_t k = 0; k < cands.size(); ++k) {
    // A mechanism effect acts on planting experiments only; the others keep the model's own run.
    const std::vector<std::string> only = cands[k].mechanism() ? mechanism_types(ex) : std::vector<std::string>{};
    // It also leaves the settled soil as it is: its runs continue from the beds' checkpoints.
    const bool bed = cands[k].mechanism();
    vars.push_back({"c" + std::to_string(k) + "-half", cands[k].sets(0.5 * cands[k].hi), only, {}, bed});
    vars.push_back({"c" + std::to_string(k) + "-full", cands[k].sets(cands[k].hi), only, {}, bed});
  }
  log << "diagnosis: " << cands.size() << " candidate effects, " << vars.size() << " perturbation runs per experiment from the beds\n";
  const auto resp = run_variants(ex, m, vars, o, "diagnose-" + m.name, log);
  Flat b = flatten(base);
  for (size_t c = 0, i = 0; c < base.size() && !scatter.empty(); ++c)
    for (size_t k = 0; k < base[c].t.size(); ++k, ++i) b.sc[i] = scatter[c][k];
  const Response rep = replicate_response(ex, m, o, log);
  correlation_weights(b, rep.empty() ? nullptr : &rep);
  Diagnosis d;
  for (size_t i = 0; i < b.d.size(); ++i)
    if (std::isfinite(b.y[i])) d.chi2_base += std::pow((b.y[i] - b.d[i]) / b.s[i], 2), ++d.samples, d.effective_samples += b.w[i];
  d.p_base = calibration::chi2_p_value(d.chi2_base, static_cast<double>(d.samples));
  auto chi2_of = [&](auto&& model) {  // the correlation-weighted chi-square of a model y_i
    double s = 0;
    for (size_t i = 0; i < b.d.size(); ++i)
      if (const double y = model(i); std::isfinite(y) && std::isfinite(b.y[i])) s += b.w[i] * std::pow((y - b.d[i]) / b.s[i], 2);
    return s;
  };
  // The noise reference: what a "candidate" that is only another packing removes (the replicate's
  // smoothed difference, scaled by w in [0, 1]).
  if (!rep.empty()) {
    const Flat r = smoothed(flatten(rep), b);
    auto chi2_w = [&](double w) { return chi2_of([&](size_t i) { return b.y[i] + w * (r.y[i] - b.y[i]); }); };
    d.noise_delta = chi2_w(0) - chi2_w(calibration::minimise_1d(chi2_w, 0, 1));
  }
  d.threshold = kLikelihoodRatio + d.noise_delta;
  for (size_t k = 0; k < cands.size(); ++k) {
    const Flat h = smoothed(flatten(resp[2 * k]), b), f = smoothed(flatten(resp[2 * k + 1]), b);
    const double x1 = 0.5 * cands[k].hi, x2 = cands[k].hi;
    // y(x) = y0 + b x + c x^2 through (0, y0), (x1, y1), (x2, y2) per sample.
    auto model_at = [&](size_t i, double x) {
      const double y0 = b.y[i], y1 = h.y[i], y2 = f.y[i];
      if (!std::isfinite(y1) || !std::isfinite(y2)) return y0;
      const double c = ((y2 - y0) / x2 - (y1 - y0) / x1) / (x2 - x1), bb = (y1 - y0) / x1 - c * x1;
      return y0 + bb * x + c * x * x;
    };
    auto chi2_at = [&](double x) { return chi2_of([&](size_t i) { return model_at(i, x); }); };
    CandidateScore sc;
    sc.c = cands[k];
    sc.strength = calibration::minimise_1d(chi2_at, 0, x2);
    sc.chi2 = chi2_at(sc.strength);
    sc.delta_chi2 = chi2_at(0) - sc.chi2;
    // Standard error of the strength from the curvature of chi-square (Delta chi2 = 1 at one sigma).
    const double hstep = 0.02 * x2, xc = std::clamp(sc.strength, hstep, x2 - hstep);
    const double curv = (chi2_at(xc + hstep) - 2 * chi2_at(xc) + chi2_at(xc - hstep)) / (hstep * hstep);
    sc.strength_error = curv > 0 ? std::sqrt(2.0 / curv) : INFINITY;
    sc.score = sc.delta_chi2 - std::log(std::max(d.effective_samples, 2.0));
    sc.p_value = calibration::chi2_p_value(sc.delta_chi2, 1);
    sc.supported = sc.delta_chi2 > d.threshold && sc.score > 0;
    std::map<std::string, double> by;
    std::vector<std::string> order;
    for (size_t i = 0; i < b.d.size(); ++i) {
      const double y = model_at(i, sc.strength);
      sc.signature.push_back(y - b.y[i]);
      if (!std::isfinite(b.y[i])) continue;
      if (!by.count(b.where[i])) order.push_back(b.where[i]);
      by[b.where[i]] += b.w[i] * (std::pow((b.y[i] - b.d[i]) / b.s[i], 2) - std::pow((y - b.d[i]) / b.s[i], 2));
    }
    for (const auto& w : order) sc.explained.push_back({w, by[w]});
    d.ranked.push_back(sc);
  }
  std::stable_sort(d.ranked.begin(), d.ranked.end(), [](auto& x, auto& y) { return x.score > y.score; });
  for (size_t k = 1; k < d.ranked.size(); ++k) d.ranked[k].supported = false;  // alternatives: the best explains it
  std::ostringstream v;
  const double per = d.chi2_base / std::max<size_t>(d.samples, 1);
  if (!d.ranked.empty() && d.ranked.front().supported) {
    const auto& t = d.ranked.front();
    v << "missing effect: " << t.c.label() << " with " << t.c.param << " = " << t.strength << " " << t.c.unit << " (removes "
      << t.delta_chi2 << " of the weighted chi2, p = " << t.p_value << ")";
  } else if (d.p_base > 1e-3) {
    v << "no missing effect is supported: the residual is noise at the stated uncertainty and the model's scatter (chi2/n = "
      << per << ", p = " << d.p_base << "); the best candidate removes " << (d.ranked.empty() ? 0.0 : d.ranked.front().delta_chi2)
      << ", less than the " << d.threshold << " needed";
  } else {
    v << "no missing effect is supported, but the misfit is real (chi2/n = " << per << ", p = " << d.p_base
      << "): an effect the library lacks, or a parameter to recalibrate";
  }
  d.verdict = v.str();
  return d;
}

std::string diagnosis_text(const Diagnosis& d) {
  std::ostringstream os;
  char b[300];
  std::snprintf(b, sizeof b, "baseline: chi2 = %.4g over %zu samples (chi2/n = %.3g, p = %.3g)\n", d.chi2_base, d.samples,
                d.chi2_base / std::max<size_t>(d.samples, 1), d.p_base);
  os << b;
  std::snprintf(b, sizeof b,
                "fits weigh each sample by its channel's noise correlation: %.1f effective samples of %zu\n"
                "noise reference: another packing removes %.4g; a candidate must remove more than %.4g\n\n",
                d.effective_samples, d.samples, d.noise_delta, d.threshold);
  os << b;
  std::snprintf(b, sizeof b, "%-4s %-26s %-34s %22s %10s %10s %10s %9s  %s\n", "rank", "candidate", "parameter", "strength",
                "range max", "dchi2", "score", "p", "verdict");
  os << b;
  int k = 0;
  for (const auto& c : d.ranked) {
    ++k;
    char st[64];
    std::snprintf(st, sizeof st, "%.4g +- %.2g", c.strength, c.strength_error);
    std::snprintf(b, sizeof b, "%-4d %-26s %-34s %22s %10.4g %10.4g %10.4g %9.2g  %s\n", k, c.c.label().c_str(),
                  (c.c.param + " [" + c.c.unit + "]").c_str(), st, c.c.hi, c.delta_chi2, c.score, c.p_value,
                  c.supported ? "SUPPORTED" : k == 1 ? "not enough" : "alternative");
    os << b;
  }
  for (const auto& c : d.ranked) {
    if (!c.supported) continue;
    os << "\n" << c.c.label() << " explains (chi2 removed, by experiment/channel/phase):\n";
    for (const auto& [w, x] : c.explained) {
      std::snprintf(b, sizeof b, "  %-50s %10.4g\n", w.c_str(), x);
      os << b;
    }
  }
  os << "\n" << d.verdict << "\n";
  return os.str();
}

std::string diagnosis_csv(const Diagnosis& d) {
  std::ostringstream os;
  os.precision(8);
  os << "rank,effect,pair,parameter,unit,strength,range_max,chi2_base,chi2_fit,delta_chi2,score,p_value,supported,strength_error\n";
  int k = 0;
  for (const auto& c : d.ranked)
    os << ++k << "," << c.c.effect << "," << c.c.pair << "," << c.c.param << "," << c.c.unit << "," << c.strength << "," << c.c.hi << ","
       << d.chi2_base << "," << c.chi2 << "," << c.delta_chi2 << "," << c.score << "," << c.p_value << "," << (c.supported ? 1 : 0) << "," << c.strength_error << "\n";
  return os.str();
}

std::string signatures_csv(const Diagnosis& d, const Response& base) {
  std::ostringstream os;
  os.precision(8);
  os << "experiment,channel,t [s],measured,sigma,baseline";
  for (const auto& c : d.ranked) os << "," << c.c.label();
  os << "\n";
  size_t i = 0;
  for (const auto& ch : base)
    for (size_t k = 0; k < ch.t.size(); ++k, ++i) {
      os << ch.experiment << "," << ch.channel << "," << ch.t[k] << "," << ch.measured[k] << "," << ch.sigma[k] << "," << ch.model[k];
      for (const auto& c : d.ranked) os << "," << ch.model[k] + c.signature[i];
      os << "\n";
    }
  return os.str();
}

}  // namespace dibble::loop
