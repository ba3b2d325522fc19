#include "diagnose.h"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <sstream>

#include "effect.h"

namespace dibble::app {

std::vector<std::string> Candidate::sets(double strength) const {
  std::string list = "[";
  for (const auto& x : existing) list += "\"" + x + "\", ";
  list += "\"" + effect + "\"]";
  std::ostringstream v;
  v.precision(10);
  v << strength;
  std::vector<std::string> s;
  if (std::find(existing.begin(), existing.end(), effect) == existing.end()) s.push_back("pairs." + pair + ".extras=" + list);
  s.push_back("pairs." + pair + "." + param + "=" + v.str());
  return s;
}

std::string Candidate::label() const { return effect + " on " + pair; }

std::vector<Candidate> find_candidates(const std::vector<PairInfo>& pairs, const std::map<std::string, double>& ranges) {
  std::vector<Candidate> out;
  for (const auto* info : models::Registry::instance().all()) {
    if (info->role != models::Role::Extra || info->strength.empty()) continue;
    const auto spec = std::find_if(info->params.begin(), info->params.end(), [&](auto& p) { return p.name == info->strength; });
    for (const auto& p : pairs) {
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
  return out;
}

namespace {

// The samples of a response flattened: measured, sigma, model; and where each sample lies.
struct Flat {
  std::vector<double> d, s, y;
  std::vector<std::string> where;
};
Flat flatten(const Response& r) {
  Flat f;
  for (const auto& c : r)
    for (size_t i = 0; i < c.t.size(); ++i) {
      std::string phase = "all";
      for (const auto& p : c.phases)
        if (c.t[i] >= p.from && c.t[i] < p.to) phase = p.name;
      f.d.push_back(c.measured[i]), f.s.push_back(c.sigma[i]), f.y.push_back(c.model[i]);
      f.where.push_back(c.experiment + "/" + c.channel + "/" + phase);
    }
  return f;
}

}  // namespace

Diagnosis diagnose(const std::vector<Experiment>& ex, const ModelVersion& m, const LoopOptions& o,
                   const std::map<std::string, double>& ranges, std::ostream& log, Response* base_out) {
  Response base = run_variants(ex, m, {{"base", {}}}, o, "compare-" + m.name, log).front();
  add_scatter(base, model_scatter(ex, m, base, o, log));
  if (base_out) *base_out = base;
  const auto cands = find_candidates(soil_pairs(ex, m), ranges);
  std::vector<Variant> vars;
  for (size_t k = 0; k < cands.size(); ++k) {
    vars.push_back({"c" + std::to_string(k) + "-half", cands[k].sets(0.5 * cands[k].hi)});
    vars.push_back({"c" + std::to_string(k) + "-full", cands[k].sets(cands[k].hi)});
  }
  log << "diagnosis: " << cands.size() << " candidate effects, " << vars.size() << " perturbation runs per experiment from the beds\n";
  const auto resp = run_variants(ex, m, vars, o, "diagnose-" + m.name, log);
  const Flat b = flatten(base);
  Diagnosis d;
  for (size_t i = 0; i < b.d.size(); ++i)
    if (std::isfinite(b.y[i])) d.chi2_base += std::pow((b.y[i] - b.d[i]) / b.s[i], 2), ++d.samples;
  d.p_base = calibration::chi2_p_value(d.chi2_base, static_cast<double>(d.samples));
  for (size_t k = 0; k < cands.size(); ++k) {
    const Flat h = flatten(resp[2 * k]), f = flatten(resp[2 * k + 1]);
    const double x1 = 0.5 * cands[k].hi, x2 = cands[k].hi;
    // y(x) = y0 + b x + c x^2 through (0, y0), (x1, y1), (x2, y2) per sample.
    auto model_at = [&](size_t i, double x) {
      const double y0 = b.y[i], y1 = h.y[i], y2 = f.y[i];
      const double c = ((y2 - y0) / x2 - (y1 - y0) / x1) / (x2 - x1), bb = (y1 - y0) / x1 - c * x1;
      return y0 + bb * x + c * x * x;
    };
    auto chi2_at = [&](double x) {
      double s = 0;
      for (size_t i = 0; i < b.d.size(); ++i)
        if (std::isfinite(b.y[i]) && std::isfinite(h.y[i]) && std::isfinite(f.y[i])) s += std::pow((model_at(i, x) - b.d[i]) / b.s[i], 2);
      return s;
    };
    CandidateScore sc;
    sc.c = cands[k];
    sc.strength = calibration::minimise_1d(chi2_at, 0, x2);
    sc.chi2 = chi2_at(sc.strength);
    sc.delta_chi2 = chi2_at(0) - sc.chi2;
    sc.score = sc.delta_chi2 - std::log(static_cast<double>(std::max<size_t>(d.samples, 2)));
    sc.p_value = calibration::chi2_p_value(sc.delta_chi2, 1);
    sc.supported = sc.p_value < 1e-3 && sc.score > 0;
    std::map<std::string, double> by;
    std::vector<std::string> order;
    for (size_t i = 0; i < b.d.size(); ++i) {
      const double y = std::isfinite(h.y[i]) && std::isfinite(f.y[i]) ? model_at(i, sc.strength) : b.y[i];
      sc.signature.push_back(y - b.y[i]);
      if (!std::isfinite(b.y[i])) continue;
      if (!by.count(b.where[i])) order.push_back(b.where[i]);
      by[b.where[i]] += std::pow((b.y[i] - b.d[i]) / b.s[i], 2) - std::pow((y - b.d[i]) / b.s[i], 2);
    }
    for (const auto& w : order) sc.explained.push_back({w, by[w]});
    d.ranked.push_back(sc);
  }
  std::stable_sort(d.ranked.begin(), d.ranked.end(), [](auto& x, auto& y) { return x.score > y.score; });
  std::ostringstream v;
  const double per = d.chi2_base / std::max<size_t>(d.samples, 1);
  if (!d.ranked.empty() && d.ranked.front().supported) {
    const auto& t = d.ranked.front();
    v << "missing effect: " << t.c.label() << " with " << t.c.param << " = " << t.strength << " " << t.c.unit << " (removes "
      << t.delta_chi2 << " of chi2 = " << d.chi2_base << ", p = " << t.p_value << ")";
  } else if (d.p_base > 0.01) {
    v << "no missing effect is supported: the residual is noise at the stated uncertainty (chi2/n = " << per
      << ", p = " << d.p_base << ")";
  } else {
    v << "no candidate explains the misfit (chi2/n = " << per << ", p = " << d.p_base
      << "): an effect the library lacks, or a parameter to recalibrate";
  }
  d.verdict = v.str();
  return d;
}

std::string diagnosis_text(const Diagnosis& d) {
  std::ostringstream os;
  char b[300];
  std::snprintf(b, sizeof b, "baseline: chi2 = %.4g over %zu samples (chi2/n = %.3g, p = %.3g)\n\n", d.chi2_base, d.samples,
                d.chi2_base / std::max<size_t>(d.samples, 1), d.p_base);
  os << b;
  std::snprintf(b, sizeof b, "%-4s %-26s %-26s %12s %10s %10s %10s %9s  %s\n", "rank", "candidate", "parameter", "strength",
                "range max", "dchi2", "score", "p", "supported");
  os << b;
  int k = 0;
  for (const auto& c : d.ranked) {
    std::snprintf(b, sizeof b, "%-4d %-26s %-26s %12.4g %10.4g %10.4g %10.4g %9.2g  %s\n", ++k, c.c.label().c_str(),
                  (c.c.param + " [" + c.c.unit + "]").c_str(), c.strength, c.c.hi, c.delta_chi2, c.score, c.p_value,
                  c.supported ? "yes" : "no");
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
  os << "rank,effect,pair,parameter,unit,strength,range_max,chi2_base,chi2_fit,delta_chi2,score,p_value,supported\n";
  int k = 0;
  for (const auto& c : d.ranked)
    os << ++k << "," << c.c.effect << "," << c.c.pair << "," << c.c.param << "," << c.c.unit << "," << c.strength << "," << c.c.hi << ","
       << d.chi2_base << "," << c.chi2 << "," << c.delta_chi2 << "," << c.score << "," << c.p_value << "," << (c.supported ? 1 : 0) << "\n";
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

}  // namespace dibble::app
