// dibble calibrate: designs of experiments, response-surface fits with ANOVA, and optimisation on
// them (calibration/). `design` writes a CSV of runs (coded and actual); `fit` reads a CSV of runs
// with a response column and prints the ANOVA, coefficients, diagnostics and, with --target or
// --maximise/--minimise, the optimum; it writes OUT/fit.csv (terms and coefficients) for the plots
// of examples/plot_response_surface.py.
#include <algorithm>
#include "atomic_file.h"
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "campaign.h"
#include "commands.h"
#include "csv.h"
#include "design.h"
#include "fit_files.h"
#include "h5_writer.h"
#include "optimise.h"
#include "h5_reader.h"
#include "lab.h"
#include "design_campaign.h"
#include "virtual_tests.h"
#include "scenario.h"
#include "response_surface.h"

namespace dibble::app {
namespace {

using calibration::Factor;

// KEY=LOW:HIGH
Factor parse_factor(const std::string& s) {
  const auto eq = s.find('='), colon = s.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || colon == std::string::npos)
    throw std::invalid_argument("--factor '" + s + "' is not KEY=LOW:HIGH (e.g. pairs.soil-steel.friction=0.5:1.2)");
  Factor f{s.substr(0, eq), 0, 0};
  try {
    f.low = std::stod(s.substr(eq + 1, colon - eq - 1)), f.high = std::stod(s.substr(colon + 1));
  } catch (const std::exception&) {
    throw std::invalid_argument("--factor '" + s + "': LOW and HIGH must be numbers");
  }
  if (!(f.high > f.low)) throw std::invalid_argument("--factor '" + s + "': HIGH must exceed LOW");
  return f;
}

}  // namespace

int cmd_calibrate_design(const CalibrateOptions& o) {
  std::vector<Factor> f;
  for (const auto& s : o.factors) f.push_back(parse_factor(s));
  calibration::Design d;
  if (o.design == "box-behnken") d = calibration::box_behnken(f, o.centre);
  else if (o.design == "central-composite") d = calibration::central_composite(f, o.centre, false);
  else if (o.design == "face-centred") d = calibration::central_composite(f, o.centre, true);
  else if (o.design == "factorial") d = calibration::full_factorial(f, o.levels);
  else d = calibration::latin_hypercube(f, o.runs, o.seed);
  std::filesystem::create_directories(o.out);
  AtomicFileStream csv(o.out + "/design.csv");
  csv << "# " << d.kind << " design, " << d.runs() << " runs; run with: dibble sweep is per key, a design's runs are "
      << "its cases\nrun,point";
  for (const auto& x : f) csv << ",coded " << x.key;
  for (const auto& x : f) csv << "," << x.key;
  csv << "\n";
  for (size_t r = 0; r < d.runs(); ++r) {
    csv << r + 1 << "," << d.point[r];
    for (double c : d.coded[r]) csv << "," << c;
    for (double a : d.actual(r)) csv << "," << a;
    csv << "\n";
  }
  csv.commit();
  std::cout << d.kind << " design: " << d.runs() << " runs of " << f.size() << " factors -> " << o.out << "/design.csv\n";
  return 0;
}

int cmd_calibrate_fit(const CalibrateOptions& o) {
  std::vector<Factor> f;
  for (const auto& s : o.factors) f.push_back(parse_factor(s));
  if (f.empty()) throw std::invalid_argument("calibrate fit: give the factors as --factor COLUMN=LOW:HIGH");
  const calibration::RunsTable runs = calibration::read_runs_csv(o.data, f, o.response, o.snap);
  const auto terms = calibration::terms_named(o.model, f.size());
  const calibration::Fit fit = calibration::fit_response(f, runs.x, runs.y, terms);
  std::string text = calibration::fit_text(fit, o.response, o.data, o.model);
  auto add = [&text](const std::string& line) { text.append("\n").append(line).append("\n"); };
  if (o.has_target) add(calibration::optimise_target(fit, o.target).message);
  if (o.maximise) add(calibration::optimise_extreme(fit, true).message);
  if (o.minimise) add(calibration::optimise_extreme(fit, false).message);
  std::cout << text;
  std::filesystem::create_directories(o.out);
  write_file_atomically(o.out + "/fit.txt", text);
  calibration::write_fit_files(o.out, fit, runs.x, o.response);
  std::cout << "wrote " << o.out << "/fit.txt, fit.csv, runs.csv (plot: /usr/bin/python3 examples/plot_response_surface.py "
            << o.out << ")\n";
  return 0;
}

// An override "test.NAME=VALUE" is the test parameter NAME=VALUE (as --param): the way a
// measurement file's conditions, a model version's sets or a design's factors reach the test's
// own parameters (its particle size, box, stresses), which are not scenario keys.
experiments::VirtualTestOptions virtual_test(const CalibrateOptions& o) {
  experiments::VirtualTestOptions v{o.params, {}, o.out, o.threads, o.replicates};
  for (const auto& x : o.overrides)
    (x.rfind("test.", 0) == 0 ? v.params : v.overrides).push_back(x.rfind("test.", 0) == 0 ? x.substr(5) : x);
  return v;
}

int cmd_calibrate_repose(const CalibrateOptions& o) { return experiments::run_repose_test(virtual_test(o), std::cout); }

// Runs every case of a design CSV as virtual tests (experiments/design_campaign.h).
int cmd_calibrate_run(const CalibrateOptions& o) {
  return experiments::run_design_campaign(o.data, o.test, virtual_test(o), o.jobs, std::cout, o.executor);
}

// The direct-shear series: one run per normal stress (in this process), the peak shear stress of
// each, the Coulomb fit over them; OUT/shear.csv, OUT/curves.csv, OUT/shear.png.
int cmd_calibrate_shear(const CalibrateOptions& o) { return experiments::run_shear_test(virtual_test(o), std::cout); }

// Optimisation on a stored fit: a target value, or the largest or smallest response in the bounds.
int cmd_calibrate_optimise(const CalibrateOptions& o) {
  const calibration::Fit fit = calibration::read_fit(o.data);
  if (!o.has_target && !o.maximise && !o.minimise)
    throw std::invalid_argument("calibrate optimise: give --target VALUE, --maximise or --minimise");
  if (o.has_target) std::cout << calibration::optimise_target(fit, o.target).message << "\n";
  if (o.maximise) std::cout << calibration::optimise_extreme(fit, true).message << "\n";
  if (o.minimise) std::cout << calibration::optimise_extreme(fit, false).message << "\n";
  return 0;
}

// Verification (the seed: predicted 34.71 deg, measured 36.23 deg): the optimum of a fitted surface
// for the measured value, then the repose test rerun there with replicates; prints the prediction,
// the simulations' mean and the measurement side by side.
int cmd_calibrate_verify(const CalibrateOptions& o) {
  const calibration::Fit fit = calibration::read_fit(o.data);
  const calibration::Optimum opt = calibration::optimise_target(fit, o.target);
  std::cout << opt.message << "\n";
  CalibrateOptions run = o;
  for (size_t i = 0; i < fit.factors.size(); ++i) {
    char b[64];
    std::snprintf(b, sizeof b, "%.6g", opt.actual[i]);
    run.overrides.push_back(fit.factors[i].key + "=" + b);
  }
  run.out = o.out + "/verification";
  const int rc = cmd_calibrate_repose(run);
  const std::vector<double> a = experiments::repose_angles(run.out);
  double m = 0;
  for (double x : a) m += x / a.size();
  char b[256];
  std::snprintf(b, sizeof b, "verification: predicted %.2f deg, simulated %.2f deg (mean of %zu), measured %.2f deg; "
                "simulation - prediction %+.2f, simulation - measurement %+.2f\n",
                opt.value, m, a.size(), o.target, m - opt.value, m - o.target);
  std::cout << b;
  write_file_atomically(o.out + "/verification.txt", opt.message + "\n" + b);
  return rc;
}

}  // namespace dibble::app
