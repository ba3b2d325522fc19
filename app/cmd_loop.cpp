// dibble compare, diagnose, recalibrate, history: the model-vs-measurement loop (issue #8).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <stdexcept>

#include "campaign.h"
#include "commands.h"
#include "csv.h"
#include "diagnose.h"
#include "ledger.h"
#include "misfit.h"
#include "model_loop.h"
#include "scenario.h"

namespace dibble::app {
namespace fs = std::filesystem;
namespace {

LoopOptions loop_options(const LoopCliOptions& c) {
  LoopOptions o;
  o.out = c.out, o.beds = c.beds, o.jobs = c.jobs, o.threads = c.threads, o.scatter = !c.no_scatter, o.from_beds = c.from_beds;
  return o;
}

ModelVersion model_of(const LoopCliOptions& c) {
  ModelVersion m = c.model.empty() ? ModelVersion{} : load_model(c.model);
  for (const auto& s : c.sets) m.sets.push_back(s);
  return m;
}

// Every experiment's scenario must load with the model's overrides before anything runs.
void check_scenarios(const std::vector<Experiment>& ex, const ModelVersion& m, const std::string& file) {
  for (const auto& e : ex) {
    check_channels(e, file);
    if (!has_bed(e.type)) continue;
    const std::vector<std::string> o = m.overrides_for(e);
    try {
      load_scenario(e.scenario, o);
    } catch (const ScenarioError& err) {
      throw std::runtime_error(file + ": experiment '" + e.name + "' with model '" + m.name + "':\n" + err.what());
    }
  }
}

void plot(const std::string& script, const std::string& arg) {
  const std::string path = std::string(DIBBLE_SOURCE_DIR) + "/examples/" + script;
  if (fs::exists(path) && fs::exists("/usr/bin/python3"))
    if (std::system(("/usr/bin/python3 " + path + " " + arg).c_str()) != 0) std::cout << "(plot failed: " << script << ")\n";
}

std::string describe(const std::vector<Experiment>& ex, const ModelVersion& m) {
  for (const auto& e : ex)
    if (has_bed(e.type)) {
      return build_contact_model(load_scenario(e.scenario, m.overrides_for(e))).describe();
    }
  return "";
}

// Writes the comparison of response `r` into `dir` and the ledger; returns chi2.
double report(const Response& r, const ModelVersion& m, const LoopCliOptions& c, const std::vector<Experiment>& ex,
              const std::string& dir) {
  fs::create_directories(dir);
  const auto rows = misfit_table(r);
  size_t n = 0;
  const double chi2 = total_chi2(r, &n);
  std::ofstream(dir + "/compare.csv") << misfit_csv(rows);
  std::ofstream(dir + "/overlay.csv") << overlay_csv(r);
  char b[300];
  std::snprintf(b, sizeof b, "model %s: chi2 = %.5g over %zu samples, chi2/n = %.4g (p = %.3g)\n", m.name.c_str(), chi2, n,
                chi2 / std::max<size_t>(n, 1), calibration::chi2_p_value(chi2, static_cast<double>(n)));
  const std::string text = misfit_text(rows) + "\n" + b;
  std::ofstream(dir + "/compare.txt") << text;
  std::cout << text;
  if (!c.ledger.empty()) {
    ledger_add(c.ledger, m, c.measurements, rows, chi2, n, describe(ex, m));
    std::cout << "ledger " << c.ledger << ": model " << m.name << " recorded\n";
  }
  plot("plot_compare.py", dir);
  return chi2;
}

}  // namespace

int cmd_compare(const LoopCliOptions& c) {
  const auto ex = load_measurements(c.measurements);
  const ModelVersion m = model_of(c);
  check_scenarios(ex, m, c.measurements);
  const LoopOptions o = loop_options(c);
  const Response r = ensemble_response(ex, m, {}, o, "compare-" + m.name, std::cout);
  report(r, m, c, ex, c.out + "/compare-" + m.name);
  std::cout << "wrote " << c.out << "/compare-" << m.name << "/compare.csv, compare.txt, overlay.csv, compare.png\n";
  return 0;
}

int cmd_diagnose(const LoopCliOptions& c) {
  const auto ex = load_measurements(c.measurements);
  const ModelVersion m = model_of(c);
  check_scenarios(ex, m, c.measurements);
  std::map<std::string, double> ranges;
  for (const auto& r : c.ranges) {
    const auto eq = r.find('='), colon = r.find(':', eq);
    if (eq == std::string::npos || colon == std::string::npos)
      throw std::invalid_argument("--range " + r + ": expected EFFECT=0:MAX or EFFECT.PARAM=0:MAX");
    ranges[r.substr(0, eq)] = parse_number(r.substr(colon + 1), "--range " + r + ": MAX");
  }
  const LoopOptions o = loop_options(c);
  Response base;
  const Diagnosis d = diagnose(ex, m, o, ranges, std::cout, &base);
  const std::string dir = c.out + "/diagnose-" + m.name;
  fs::create_directories(dir);
  std::ofstream(dir + "/diagnosis.csv") << diagnosis_csv(d);
  std::ofstream(dir + "/signatures.csv") << signatures_csv(d, base);
  const std::string text = diagnosis_text(d);
  std::ofstream(dir + "/diagnosis.txt") << text;
  std::cout << "\n" << text;
  if (!d.ranked.empty() && d.ranked.front().supported) {
    const auto& t = d.ranked.front();
    ModelVersion next = m;
    next.parent = m.name;
    next.name = c.name.empty() ? m.name + "+" + t.c.effect : c.name;
    next.fitted_to = c.measurements;
    next.note = "dibble diagnose: " + t.c.label() + ", " + t.c.param + " fitted within [0, " + std::to_string(t.c.hi) + "]";
    // A planter effect goes to the planting experiments only (the other tests have no mechanism).
    auto& to = t.c.pair == "mechanism" ? next.by_type["planting"] : next.sets;
    for (const auto& s : t.c.sets(t.strength)) to.push_back(s);
    save_model(next, dir + "/next_model.toml");
    std::cout << "the model with it: " << dir << "/next_model.toml (compare it, or refine with dibble recalibrate)\n";
  }
  plot("plot_diagnosis.py", dir);
  return 0;
}

int cmd_recalibrate(const LoopCliOptions& c) {
  if (c.fits.empty() || c.fits.size() > 2) throw std::invalid_argument("recalibrate: give one or two --fit KEY=LOW:HIGH");
  const auto ex = load_measurements(c.measurements);
  const ModelVersion m = model_of(c);
  check_scenarios(ex, m, c.measurements);
  struct Fit {
    std::string key;
    double lo, hi;
  };
  std::vector<Fit> fits;
  for (const auto& f : c.fits) {
    const auto eq = f.find('='), colon = f.find(':', eq);
    if (eq == std::string::npos || colon == std::string::npos) throw std::invalid_argument("--fit " + f + ": expected KEY=LOW:HIGH");
    fits.push_back({f.substr(0, eq), parse_number(f.substr(eq + 1, colon - eq - 1), "--fit " + f + ": LOW"),
                    parse_number(f.substr(colon + 1), "--fit " + f + ": HIGH")});
    if (!(fits.back().hi > fits.back().lo)) throw std::invalid_argument("--fit " + f + ": HIGH must exceed LOW");
  }
  auto sets_at = [&](const std::vector<double>& x) {
    std::vector<std::string> s;
    for (size_t k = 0; k < fits.size(); ++k) {
      char b[64];
      std::snprintf(b, sizeof b, "%.10g", x[k]);
      s.push_back(fits[k].key + "=" + b);
    }
    return s;
  };
  {  // the fitted keys must be scenario keys (and the range inside what they allow) before anything runs
    ModelVersion probe = m;
    for (const double end : {0.0, 1.0}) {
      std::vector<double> x;
      for (const auto& f : fits) x.push_back(f.lo + end * (f.hi - f.lo));
      probe.sets = m.sets;
      for (const auto& s : sets_at(x)) probe.sets.push_back(s);
      check_scenarios(ex, probe, c.measurements);
    }
  }
  // A 3-level full factorial from the beds; per sample a quadratic surface in the fitted values.
  std::vector<std::vector<double>> pts;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < (fits.size() > 1 ? 3 : 1); ++j) {
      std::vector<double> x{fits[0].lo + 0.5 * i * (fits[0].hi - fits[0].lo)};
      if (fits.size() > 1) x.push_back(fits[1].lo + 0.5 * j * (fits[1].hi - fits[1].lo));
      pts.push_back(x);
    }
  std::vector<Variant> vars;
  for (size_t k = 0; k < pts.size(); ++k) vars.push_back({"r" + std::to_string(k), sets_at(pts[k])});
  const LoopOptions o = loop_options(c);
  const std::string tag = c.name.empty() ? m.name + "-recal" : c.name;
  auto resp = run_variants(ex, m, vars, o, "recalibrate-" + tag, std::cout);
  const auto scatter = model_scatter(ex, m, resp.front(), o, std::cout);
  for (auto& r : resp) add_scatter(r, scatter);
  // Least squares of y = sum of the quadratic terms at the design points, per sample.
  auto terms = [&](const std::vector<double>& x) {
    std::vector<double> u;
    for (size_t k = 0; k < x.size(); ++k) u.push_back((x[k] - fits[k].lo) / (fits[k].hi - fits[k].lo) * 2 - 1);
    if (u.size() == 1) return std::vector<double>{1, u[0], u[0] * u[0]};
    return std::vector<double>{1, u[0], u[1], u[0] * u[0], u[1] * u[1], u[0] * u[1]};
  };
  const size_t nt = terms(pts[0]).size();
  std::vector<std::vector<double>> coef;  // per flattened sample
  std::vector<double> d, s;
  for (size_t ch = 0; ch < resp[0].size(); ++ch)
    for (size_t i = 0; i < resp[0][ch].t.size(); ++i) {
      d.push_back(resp[0][ch].measured[i]), s.push_back(resp[0][ch].sigma[i]);
      // Normal equations (nt <= 6), Gauss-Jordan.
      std::vector<std::vector<double>> a(nt, std::vector<double>(nt + 1, 0.0));
      bool finite = true;
      for (size_t p = 0; p < pts.size(); ++p) {
        const auto t = terms(pts[p]);
        const double y = resp[p][ch].model[i];
        finite &= std::isfinite(y);
        for (size_t r = 0; r < nt; ++r) {
          for (size_t q = 0; q < nt; ++q) a[r][q] += t[r] * t[q];
          a[r][nt] += t[r] * y;
        }
      }
      for (size_t col = 0; col < nt; ++col)
        for (size_t r = 0; r < nt; ++r)
          if (r != col) {
            const double f = a[r][col] / a[col][col];
            for (size_t q = col; q <= nt; ++q) a[r][q] -= f * a[col][q];
          }
      std::vector<double> cf(nt);
      for (size_t r = 0; r < nt; ++r) cf[r] = finite ? a[r][nt] / a[r][r] : NAN;
      coef.push_back(cf);
    }
  auto chi2_at = [&](const std::vector<double>& x) {
    const auto t = terms(x);
    double sum = 0;
    for (size_t i = 0; i < d.size(); ++i) {
      if (!std::isfinite(coef[i][0])) continue;
      double y = 0;
      for (size_t r = 0; r < nt; ++r) y += coef[i][r] * t[r];
      sum += std::pow((y - d[i]) / s[i], 2);
    }
    return sum;
  };
  std::vector<double> best{fits[0].lo};
  if (fits.size() == 1) {
    best[0] = calibration::minimise_1d([&](double x) { return chi2_at({x}); }, fits[0].lo, fits[0].hi);
  } else {
    best.push_back(fits[1].lo);
    double fb = INFINITY;
    for (int i = 0; i <= 100; ++i)
      for (int j = 0; j <= 100; ++j) {
        std::vector<double> x{fits[0].lo + i * (fits[0].hi - fits[0].lo) / 100, fits[1].lo + j * (fits[1].hi - fits[1].lo) / 100};
        if (const double f = chi2_at(x); f < fb) fb = f, best = x;
      }
  }
  const double predicted = chi2_at(best);
  const Response fitted = ensemble_response(ex, m, sets_at(best), o, "recalibrate-" + tag + "-verify", std::cout);
  ModelVersion next = m;
  next.parent = m.name, next.name = tag, next.fitted_to = c.measurements;
  next.note = "dibble recalibrate:";
  for (const auto& f : fits) next.note += " " + f.key + " in [" + std::to_string(f.lo) + ", " + std::to_string(f.hi) + "]";
  for (const auto& f : fits)  // the fitted keys replace the model's values
    next.sets.erase(std::remove_if(next.sets.begin(), next.sets.end(), [&](auto& x) { return x.rfind(f.key + "=", 0) == 0; }),
                    next.sets.end());
  for (const auto& x : sets_at(best)) next.sets.push_back(x);
  const std::string dir = c.out + "/recalibrate-" + tag;
  fs::create_directories(dir);
  save_model(next, dir + "/model.toml");
  std::cout << "recalibrated:";
  for (size_t k = 0; k < fits.size(); ++k) std::cout << " " << fits[k].key << " = " << best[k];
  std::cout << " (surface chi2 " << predicted << ")\n";
  report(fitted, next, c, ex, dir);
  std::cout << "the recalibrated model: " << dir << "/model.toml\n";
  return 0;
}

int cmd_synthesize(const LoopCliOptions& c, const std::string& file, uint64_t noise_seed) {
  auto ex = load_measurements(c.measurements);
  const ModelVersion truth = model_of(c);
  check_scenarios(ex, truth, c.measurements);
  LoopOptions o = loop_options(c);
  o.beds = c.out + "/" + calibration::content_id("truth-" + truth.name, {}, [&] {
    std::vector<std::string> all = truth.sets;
    for (const auto& [type, list] : truth.by_type)
      for (const auto& x : list) all.push_back(type + ":" + x);
    return all;
  }());
  o.scatter = true;
  const Response r = run_variants(ex, truth, {{"base", {}}}, o, "truth-" + truth.name, std::cout).front();
  // A lab states the repeatability of its test: the instrument's noise (the template's uncertainty,
  // added as Gaussian noise) and the soil's own test-to-test scatter, here that of the truth model
  // over its replicate packings (RMS over the channel).
  const Scatter soil = model_scatter(ex, truth, r, o, std::cout);
  std::mt19937_64 rng(noise_seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  size_t k = 0;
  for (auto& e : ex) {
    for (auto& s : e.scalars) {
      s.value = r[k].model[0] + s.uncertainty * gauss(rng);
      s.uncertainty = std::sqrt(s.uncertainty * s.uncertainty + soil[k][0] * soil[k][0]);
      ++k;
    }
    for (auto& s : e.series) {
      double ms = 0;
      for (double x : soil[k]) ms += x * x / soil[k].size();
      const double instrument = s.uncertainty;
      s.uncertainty = std::sqrt(instrument * instrument + ms);
      for (size_t i = 0; i < s.t.size(); ++i) {
        if (!std::isfinite(r[k].model[i]))
          throw std::runtime_error("synthesize: experiment '" + e.name + "' channel " + s.channel + ": the model has no value at t = " +
                                   std::to_string(s.t[i]) + " s");
        s.values[i] = r[k].model[i] + instrument * gauss(rng);
      }
      ++k;
    }
  }
  std::ofstream(file + ".partial") << measurements_toml(
      ex, "Synthetic measurements (dibble synthesize): the model in " + c.model + " run on the experiments of " + c.measurements +
              ",\nwith Gaussian instrument noise of the template's uncertainty (noise seed " + std::to_string(noise_seed) +
              "); the uncertainties stated here add the soil's test-to-test scatter (the model over replicate packings).");
  fs::rename(file + ".partial", file);
  load_measurements(file);  // it reads back
  std::cout << "wrote " << file << "\n";
  return 0;
}

int cmd_history(const std::string& ledger) {
  std::cout << history_text(ledger);
  plot("plot_history.py", ledger);
  std::cout << "plot: " << ledger << "/history.png\n";
  return 0;
}

}  // namespace dibble::app
