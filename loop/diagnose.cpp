#include "diagnose.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "effect.h"
#include "effects.h"
#include "misfit.h"
#include "experiment_type.h"
#include "response_noise.h"
#include "session.h"

namespace dibble::loop {

std::vector<std::string> mechanism_types(const std::vector<Experiment>& ex) {
  std::vector<std::string> t;
  for (const auto& e : ex)
    if (e.type_of().has_mechanism() && std::find(t.begin(), t.end(), e.type) == t.end()) t.push_back(e.type);
  return t;
}

namespace {
std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
std::string fmt(double v, int digits = 4) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}
}  // namespace

std::vector<std::string> Candidate::sets(double value) const {
  if (parameter()) return {key + "=" + num(value)};
  const std::string section = mechanism() ? "mechanism" : "pairs." + pair, list_key = mechanism() ? "effects" : "extras";
  std::string list = "[";
  for (const auto& x : existing) list += "\"" + x + "\", ";
  list += "\"" + effect + "\"]";
  std::vector<std::string> s;
  if (std::find(existing.begin(), existing.end(), effect) == existing.end()) s.push_back(section + "." + list_key + "=" + list);
  s.push_back(section + "." + param + "=" + num(value));
  return s;
}

std::string Candidate::label() const {
  if (mechanism()) return effect + " (mechanism)";
  if (parameter()) return param + " of " + pair;
  return effect + " on " + pair;
}

namespace {

// The parameter's declared range, from whichever effect declares it (pair parameters are shared by
// name across effects, with one range: models::Registry checks it).
const models::ParamSpec* param_spec(const std::string& name) {
  for (const auto* info : models::Registry::instance().all())
    for (const auto& p : info->params)
      if (p.name == name) return &p;
  return nullptr;
}

// The pair parameters a diagnosis may find off (the soil's contact parameters of the seed's
// calibration; the bonds' two strengths where the pair has bonds: a bonded soil's cohesion and
// peak strength are theirs, EDEM's bonded-particle model), and how far either side of the
// model's value the first probes go. A pair without the parameter has no such candidate.
const char* const kPairParams[] = {"friction", "rolling_friction", "restitution", "bond_normal_strength", "bond_shear_strength"};
constexpr double kParamStep = 0.3;    // probes at value x (1 -+ 0.3)
constexpr double kModulusLo = 0.6, kModulusHi = 1.6;  // the shear modulus: G x 0.6 and x 1.6

bool wanted(const Candidate& c, const std::vector<std::string>& only) {
  if (only.empty()) return true;
  for (const auto& w : only)
    if ((w == "effects" && c.kind == Candidate::Kind::Effect) || (w == "mechanism" && c.mechanism()) ||
        (w == "parameters" && c.parameter()) || w == c.effect || w == c.param || w == c.label() || w == c.pair + "." + c.param)
      return true;
  return false;
}

}  // namespace

std::vector<Candidate> find_candidates(const std::vector<PairInfo>& pairs, const std::vector<std::pair<std::string, double>>& moduli,
                                       const MechanismInfo& mech, const DiagnoseOptions& o) {
  std::vector<Candidate> out;
  std::set<std::string> used;
  auto ranged = [&](Candidate& c, std::initializer_list<std::string> names) {
    for (const auto& n : names)
      if (auto it = o.ranges.find(n); it != o.ranges.end()) {
        c.lo = std::max(c.limit_lo, std::min(it->second.first, c.base));
        c.hi = std::min(c.limit_hi, std::max(it->second.second, c.base));
        used.insert(n);
      }
    if (!(c.hi > c.lo)) throw std::invalid_argument("--range " + c.label() + ": the range must hold the model's value " + num(c.base) +
                                                    " and be wider than a point (allowed: " + num(c.limit_lo) + " to " + num(c.limit_hi) + ")");
  };
  if (mech.present)
    for (const auto& me : mechanism::mechanism_effects()) {
      const bool on = std::find(mech.effects.begin(), mech.effects.end(), me.name) != mech.effects.end();
      const auto v = std::find_if(mech.values.begin(), mech.values.end(), [&](auto& x) { return x.first == me.param; });
      if (on && v != mech.values.end() && v->second != 0) continue;
      Candidate c;
      c.kind = Candidate::Kind::Mechanism, c.effect = me.name, c.pair = "mechanism", c.param = me.param, c.unit = me.unit;
      c.hi = me.diagnosis_max, c.limit_hi = me.max;
      for (const auto& x : mech.effects)
        if (x != me.name) c.existing.push_back(x);
      ranged(c, {me.name, me.name + "." + me.param});
      out.push_back(c);
    }
  for (const auto* info : models::Registry::instance().all()) {
    if (info->role != models::Role::Extra || info->strength.empty()) continue;
    const auto spec = std::find_if(info->params.begin(), info->params.end(), [&](auto& p) { return p.name == info->strength; });
    const auto& kinds = info->diagnosis_pairs;
    for (const auto& p : pairs) {
      if (std::find(kinds.begin(), kinds.end(), p.particle_particle ? "particle-particle" : "particle-wall") == kinds.end()) continue;
      const bool has = std::find(p.extras.begin(), p.extras.end(), info->name) != p.extras.end();
      const auto v = std::find_if(p.values.begin(), p.values.end(), [&](auto& x) { return x.first == info->strength; });
      if (has && v != p.values.end() && v->second != 0) continue;  // present and on: recalibrate it instead
      Candidate c;
      c.effect = info->name, c.pair = p.name, c.param = info->strength, c.unit = spec->unit;
      c.hi = info->diagnosis_max > 0 ? info->diagnosis_max : spec->max, c.limit_hi = spec->max;
      for (const auto& x : p.extras)
        if (x != info->name) c.existing.push_back(x);
      ranged(c, {info->name, info->name + "." + info->strength});
      out.push_back(c);
    }
  }
  for (const auto& p : pairs)
    for (const char* name : kPairParams) {
      const auto v = std::find_if(p.values.begin(), p.values.end(), [&](auto& x) { return x.first == name; });
      const models::ParamSpec* spec = param_spec(name);
      if (v == p.values.end() || !spec) continue;  // the pair's contact law has no such parameter
      if (std::string(name).rfind("bond_", 0) == 0 && !p.bonds_form) continue;  // bonds that never form change nothing
      Candidate c;
      c.kind = Candidate::Kind::Parameter, c.pair = p.name, c.param = name, c.unit = spec->unit == "-" ? "" : spec->unit;
      c.key = "pairs." + p.name + "." + name;
      c.base = v->second, c.limit_lo = spec->min, c.limit_hi = spec->max;
      c.lo = std::max(spec->min, c.base * (1 - kParamStep));
      c.hi = std::min(spec->max, c.base > 0 ? c.base * (1 + kParamStep) : 0.1 * (spec->max - spec->min));
      ranged(c, {p.name + "." + name});
      out.push_back(c);
    }
  for (const auto& [mat, g] : moduli) {
    Candidate c;
    c.kind = Candidate::Kind::Parameter, c.pair = mat, c.param = "shear_modulus", c.unit = "Pa";
    c.key = "materials." + mat + ".shear_modulus";
    c.base = g, c.lo = kModulusLo * g, c.hi = kModulusHi * g, c.limit_lo = 0.05 * g, c.limit_hi = 20 * g;
    ranged(c, {mat + ".shear_modulus"});
    out.push_back(c);
  }
  // A --range that names no candidate is a typo, not a wish: say which ones there are.
  for (const auto& [key, r] : o.ranges)
    if (!used.count(key)) {
      std::string known;
      for (const auto& c : out)
        known += (known.empty() ? "" : ", ") + (c.parameter() ? c.pair + "." + c.param : c.effect + "." + c.param);
      throw std::invalid_argument("--range " + key + ": no candidate of that name (candidates: " + known + ")");
    }
  std::vector<Candidate> kept;
  for (const auto& c : out)
    if (wanted(c, o.only)) kept.push_back(c);
  if (kept.empty() && !out.empty()) {
    std::string known;
    for (const auto& c : out) known += (known.empty() ? "" : ", ") + c.label();
    throw std::invalid_argument("--candidates: none of the candidates is named (use effects, mechanism, parameters, or one of: " + known + ")");
  }
  return kept;
}

std::vector<size_t> Diagnosis::order() const {
  std::vector<size_t> o = r.selected;
  for (size_t k : r.ranking)
    if (std::find(o.begin(), o.end(), k) == o.end()) o.push_back(k);
  return o;
}

Diagnosis diagnose(const std::vector<Experiment>& ex, const ModelVersion& m, const LoopOptions& o, const DiagnoseOptions& dopt,
                   std::ostream& log, Response* base_out) {
  // The candidates first: a --range or --candidates that names none is refused before any run.
  Diagnosis d;
  d.alpha = dopt.alpha;
  const auto mech_types = mechanism_types(ex);
  for (const auto& c : find_candidates(soil_pairs(ex, m), soil_moduli(ex, m), mechanism_info(ex, m), dopt)) {
    ModelVersion probe = m;  // a candidate whose settings a scenario refuses is left out, said why
    for (const auto& s : c.sets(c.hi))
      if (c.mechanism())
        for (const auto& type : mech_types) probe.by_type[type].push_back(s);
      else
        probe.sets.push_back(s);
    try {
      check_scenarios(ex, probe, "diagnose");
      d.candidates.push_back(c);
    } catch (const std::exception& e) {
      log << "diagnosis: candidate " << c.label() << " left out: " << e.what() << "\n";
    }
  }
  Response base = run_variants(ex, m, {{"base", {}}}, o, "compare-" + m.name, log).front();
  const Response stated = base;  // sigma: the measurements' own uncertainty
  const Scatter scatter = model_scatter(ex, m, base, o, log);
  add_scatter(base, scatter);
  if (base_out) *base_out = base;
  const Response rep = replicate_response(ex, m, o, log);
  for (const auto& e : ex)
    if (!e.type_of().has_bed() && e.type_of().packing_sets(e, m.overrides_for(e), 1).empty())
      log << "diagnosis: experiment '" << e.name << "' (" << e.type << ") makes its own packing: its model scatter is not estimated, "
          << "its stated uncertainty alone counts\n";

  // The samples and their noise: the stated uncertainty with its correlation time; the model's
  // packing scatter with the correlation time of a replicate's difference from the baseline.
  inference::Samples s;
  for (const auto& ch : stated)
    for (size_t i = 0; i < ch.t.size(); ++i) {
      s.d.push_back(ch.measured[i]), s.y0.push_back(ch.model[i]);
      s.where.push_back(ch.experiment + "/" + ch.channel + "/" + phase_of(ch, i));
      s.experiment.push_back(ch.experiment);
    }
  const NoiseModel noise = response_noise(stated, scatter, rep);
  d.samples = s, d.noise = noise, d.null_draws = dopt.null_draws;

  std::vector<inference::CandidateSpec> specs;
  for (const auto& c : d.candidates)
    specs.push_back({c.label(), c.param, c.unit, c.base, c.lo, c.hi, c.limit_lo, c.limit_hi, !c.parameter()});
  auto oracle = [&](const std::vector<inference::Probe>& p) {
    std::vector<Variant> vars;
    for (const auto& x : p) {
      const Candidate& c = d.candidates[x.candidate];
      // A mechanism effect acts on planting experiments only (the others keep the model's own
      // run) and leaves the settled soil as it is: its runs continue from the beds' checkpoints.
      // Named by what it is (the pool's id adds a hash of its content), so that another diagnosis
      // with other candidates reuses it.
      vars.push_back({(c.parameter() ? c.pair + "." + c.param : c.effect + "." + c.pair) + "-" + num(x.value), c.sets(x.value),
                      c.mechanism() ? mech_types : std::vector<std::string>{}, {}, c.mechanism()});
    }
    log << "diagnosis: " << p.size() << " probe runs per experiment\n";
    const auto resp = run_variants(ex, m, vars, o, "diagnose-" + m.name, log);
    std::vector<Vec> out;
    for (const auto& r : resp) {
      Vec y;
      for (const auto& ch : r) y.insert(y.end(), ch.model.begin(), ch.model.end());
      out.push_back(y);
    }
    return out;
  };
  inference::Options io;
  io.alpha = dopt.alpha, io.max_selected = dopt.max_selected, io.null_draws = dopt.null_draws, io.seed = dopt.seed;
  log << "diagnosis: " << d.candidates.size() << " candidates; " << s.d.size() << " samples\n";
  d.r = inference::infer(s, noise, specs, oracle, io, log);
  for (size_t k = 0; k < d.candidates.size(); ++k) d.candidates[k].lo = d.r.candidates[k].spec.lo, d.candidates[k].hi = d.r.candidates[k].spec.hi;
  return d;
}

ModelVersion next_model(const Diagnosis& d, const ModelVersion& m, const std::vector<Experiment>& ex) {
  ModelVersion next = m;
  next.parent = m.name;
  next.note = "dibble diagnose:";
  for (size_t k : d.r.selected) {
    const Candidate& c = d.candidates[k];
    const double v = d.r.candidates[k].value;
    next.note += " " + c.label() + " " + c.param + " = " + num(v) + ";";
    if (c.mechanism()) {
      for (const auto& type : mechanism_types(ex))
        for (const auto& s : c.sets(v)) next.by_type[type].push_back(s);
      continue;
    }
    if (c.parameter())  // the new value replaces the model's
      next.sets.erase(std::remove_if(next.sets.begin(), next.sets.end(), [&](auto& x) { return x.rfind(c.key + "=", 0) == 0; }),
                      next.sets.end());
    for (const auto& s : c.sets(v)) next.sets.push_back(s);
  }
  return next;
}

// The proposed model's runs are fitted to the same samples they are judged on (k values): their
// chi2 has n - k degrees of freedom (Press et al., Numerical Recipes, 3rd ed., sect. 15.1).
RunCheck run_check(double chi2, size_t n, size_t k, double alpha) {
  RunCheck c;
  c.chi2 = chi2, c.n = n, c.k = k;
  c.dof = static_cast<double>(n > k ? n - k : 1);
  c.p = calibration::chi2_p_value(chi2, c.dof);
  c.rejected = c.p < alpha;
  char b[300];
  std::snprintf(b, sizeof b, "chi2 = %.5g over %zu samples (chi2/n = %.4g), p = %.3g on %.0f degrees of freedom (%zu value(s) fitted to them)",
                chi2, n, chi2 / static_cast<double>(std::max<size_t>(n, 1)), c.p, c.dof, k);
  c.numbers = b;
  return c;
}

std::string checked_verdict(const std::string& verdict, const RunCheck& c, double alpha) {
  const std::string a = fmt(alpha, 3);
  if (verdict.rfind("EXPLAINED", 0) == 0 && c.rejected)
    return "NOT CONFIRMED: the diagnosis predicted the misfit explained, but the runs of its proposed model give " + c.numbers +
           ", below alpha = " + a +
           ": the selected candidates are at most part of the answer (their responses may bend beyond the probes, or act "
           "together otherwise than the probes' fits add up); treat it as PARTIAL: refine it with dibble recalibrate, or look "
           "for what else is missing. The prediction was: " + verdict;
  return verdict + ". Checked by runs of the proposed model: " + c.numbers + ": " +
         (c.rejected ? "the runs, too, leave misfit beyond noise" : "the runs agree, what it leaves is noise at alpha = " + a);
}

std::string diagnosis_text(const Diagnosis& d) {
  const auto& r = d.r;
  std::ostringstream os;
  char b[400];
  std::snprintf(b, sizeof b,
                "baseline: chi2 = %.4g over %zu samples (chi2/n = %.3g, p = %.3g), under the correlated-noise model: the stated\n"
                "uncertainty with its correlation time, plus the model's packing scatter with the correlation time of a replicate\n",
                r.chi2_base, r.n, r.chi2_base / std::max<size_t>(r.n, 1), r.p_base);
  os << b;
  os << d.candidates.size() << " candidates; each step of forward selection is tested at a false-alarm rate of " << 100 * d.alpha
     << " % against a null simulated over every candidate (look-elsewhere included)\n";
  for (size_t j = 0; j < r.steps.size(); ++j) {
    const auto& st = r.steps[j];
    std::snprintf(b, sizeof b, "  step %zu: %-34s removes %9.4g; null %g %% quantile %9.4g; p = %.3g: %s\n", j + 1,
                  d.candidates[st.candidate].label().c_str(), st.delta_chi2, 100 * (1 - d.alpha), st.threshold, st.p_value,
                  st.accepted ? "selected" : st.interval_holds_base ? "not supported: its interval holds no change" : "stop");
    os << b;
  }
  std::snprintf(b, sizeof b, "\n%-4s %-32s %-26s %11s %25s %23s %9s %9s  %s\n", "rank", "candidate", "parameter [unit]", "value*",
                "95 % interval", "searched", "dchi2", "p alone", "status");
  os << b;
  int rank = 0;
  for (size_t k : d.order()) {
    const auto& c = d.candidates[k];
    const auto& cr = r.candidates[k];
    const bool sel = std::find(r.selected.begin(), r.selected.end(), k) != r.selected.end();
    const std::string interval = !sel && c.kind != Candidate::Kind::Parameter
                                     ? "< " + fmt(cr.upper, 3) + (cr.upper_open ? "+" : "")
                                     : "[" + fmt(cr.lower, 3) + ", " + fmt(cr.upper, 3) + (cr.upper_open ? "+" : "") + "]";
    const std::string range = "[" + fmt(c.lo, 3) + ", " + fmt(c.hi, 3) + "]" + (cr.widenings ? " w" + std::to_string(cr.widenings) : "");
    std::string status = sel ? "SELECTED" : cr.p_local < d.alpha ? "alone beyond noise" : "-";
    if (cr.at_limit) status += ", at its limit";
    std::snprintf(b, sizeof b, "%-4d %-32s %-26s %11.4g %25s %23s %9.4g %9.3g  %s\n", ++rank, c.label().c_str(),
                  (c.param + (c.unit.empty() ? "" : " [" + c.unit + "]")).c_str(), sel || c.parameter() ? cr.value : cr.value,
                  interval.c_str(), range.c_str(), cr.delta_chi2, cr.p_local, status.c_str());
    os << b;
  }
  os << "(value*: fitted jointly with the selected; dchi2 and p alone: on the baseline, by itself; an effect not selected: its\n"
        " 95 % upper limit; '+': the interval reaches the searched range's top; w: widened)\n";
  os << "\nwhat remains" << (r.selected.empty() ? "" : " after the selected") << ", per experiment/channel/phase (p: its own; adjusted:\n"
     << "for the " << r.remaining.size() << " groups and the total, one test at " << fmt(d.alpha, 2) << "; flagged below it):\n";
  for (const auto& g : r.remaining) {
    std::snprintf(b, sizeof b, "  %-50s chi2/n %7.3g over %4zu samples, p = %8.3g, adjusted %8.3g%s\n", g.where.c_str(),
                  g.chi2 / std::max<size_t>(g.n, 1), g.n, g.p, g.p_adjusted, g.flagged ? "  UNEXPLAINED" : "");
    os << b;
  }
  if (r.undetermined)  // as many values fitted as samples: a zero misfit says nothing
    std::snprintf(b, sizeof b, "  %-50s chi2/n %7.3g over %4zu samples; no degree of freedom left: not a test\n", "total",
                  r.chi2_final / std::max<size_t>(r.n, 1), r.n);
  else
    std::snprintf(b, sizeof b, "  %-50s chi2/n %7.3g over %4zu samples, p = %8.3g; what remains is noise: p = %.3g\n", "total",
                  r.chi2_final / std::max<size_t>(r.n, 1), r.n, r.p_final, r.p_misfit);
  os << b;
  if (!r.selected.empty()) {
    os << "chi2 removed per experiment by the selected:";
    for (const auto& g : r.by_experiment_change) os << " " << g.where << " " << fmt(g.chi2, 4);
    os << "\n";
  }
  for (const auto& w : r.warnings) os << "\nwarning: " << w << "\n";
  os << "\n" << r.verdict << "\n";
  return os.str();
}

std::string diagnosis_csv(const Diagnosis& d) {
  std::ostringstream os;
  os.precision(8);
  os << "rank,kind,effect,pair,parameter,unit,base,value,lower,upper,upper_open,range_lo,range_hi,widenings,at_limit,delta_chi2,p_alone,"
        "selected,step,value_alone\n";
  int rank = 0;
  for (size_t k : d.order()) {
    const auto& c = d.candidates[k];
    const auto& cr = d.r.candidates[k];
    const auto sel = std::find(d.r.selected.begin(), d.r.selected.end(), k);
    const char* kind = c.mechanism() ? "mechanism" : c.parameter() ? "parameter" : "effect";
    os << ++rank << "," << kind << "," << c.effect << "," << c.pair << "," << c.param << "," << c.unit << "," << c.base << "," << cr.value
       << "," << cr.lower << "," << cr.upper << "," << cr.upper_open << "," << c.lo << "," << c.hi << "," << cr.widenings << ","
       << cr.at_limit << "," << cr.delta_chi2 << "," << cr.p_local << "," << (sel != d.r.selected.end() ? 1 : 0) << ","
       << (sel != d.r.selected.end() ? sel - d.r.selected.begin() + 1 : 0) << "," << cr.value_alone << "\n";
  }
  return os.str();
}

std::string remaining_csv(const Diagnosis& d) {
  std::ostringstream os;
  os.precision(8);
  os << "where,chi2,samples,chi2_per_sample,p,p_adjusted,unexplained\n";
  for (const auto& g : d.r.remaining)
    os << g.where << "," << g.chi2 << "," << g.n << "," << g.chi2 / std::max<size_t>(g.n, 1) << "," << g.p << "," << g.p_adjusted << ","
       << g.flagged << "\n";
  return os.str();
}

std::string signatures_csv(const Diagnosis& d, const Response& base) {
  std::ostringstream os;
  os.precision(8);
  os << "experiment,channel,t [s],measured,sigma,baseline,selected";
  const auto order = d.order();
  for (size_t k : order) os << "," << d.candidates[k].label();
  os << "\n";
  size_t i = 0;
  for (const auto& ch : base)
    for (size_t k = 0; k < ch.t.size(); ++k, ++i) {
      os << ch.experiment << "," << ch.channel << "," << ch.t[k] << "," << ch.measured[k] << "," << ch.sigma[k] << "," << ch.model[k] << ","
         << ch.model[k] + d.r.selected_change[i];
      for (size_t c : order) os << "," << ch.model[k] + d.r.candidates[c].signature[i];
      os << "\n";
    }
  return os.str();
}

}  // namespace dibble::loop
