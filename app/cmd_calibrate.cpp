// dibble calibrate: designs of experiments, response-surface fits with ANOVA, and optimisation on
// them (calibration/). `design` writes a CSV of runs (coded and actual); `fit` reads a CSV of runs
// with a response column and prints the ANOVA, coefficients, diagnostics and, with --target or
// --maximise/--minimise, the optimum; it writes OUT/fit.csv (terms and coefficients) for the plots
// of examples/plot_response_surface.py.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <hdf5.h>

#include "campaign.h"
#include "commands.h"
#include "csv.h"
#include "design.h"
#include "h5_writer.h"
#include "optimise.h"
#include "h5_reader.h"
#include "lab.h"
#include "run_reader.h"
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

// A table as HDF5 (h5py: f["table"][()], f["table"].attrs["columns"]), beside its CSV.
void write_table_h5(const std::string& path, const std::vector<std::string>& columns, const std::vector<double>& data,
                    const std::string& source) {
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error("cannot write " + path);
  hsize_t dims[2] = {columns.empty() ? 0 : data.size() / columns.size(), columns.size()};
  hid_t sp = H5Screate_simple(2, dims, nullptr);
  hid_t ds = H5Dcreate2(f, "table", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (!data.empty()) H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  auto attr = [&](const char* name, const std::string& text) {
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, std::max<size_t>(1, text.size()));
    hid_t s1 = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(ds, name, t, s1, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, t, text.empty() ? "" : text.c_str());
    H5Aclose(a), H5Sclose(s1), H5Tclose(t);
  };
  std::string cols;
  for (size_t c = 0; c < columns.size(); ++c) cols += (c ? ";" : "") + columns[c];
  attr("columns", cols);
  attr("design", source);
  H5Dclose(ds), H5Sclose(sp), H5Fclose(f);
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
  std::ofstream csv(o.out + "/design.csv");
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
  std::cout << d.kind << " design: " << d.runs() << " runs of " << f.size() << " factors -> " << o.out << "/design.csv\n";
  return 0;
}

int cmd_calibrate_fit(const CalibrateOptions& o) {
  std::vector<Factor> f;
  for (const auto& s : o.factors) f.push_back(parse_factor(s));
  if (f.empty()) throw std::invalid_argument("calibrate fit: give the factors as --factor COLUMN=LOW:HIGH");
  std::ifstream in(o.data);
  if (!in) throw std::invalid_argument("calibrate fit: cannot read " + o.data);
  std::vector<std::string> head;
  std::vector<std::vector<double>> x;
  std::vector<double> y;
  std::string line;
  int lineno = 0;
  std::vector<int> col(f.size(), -1);
  int ycol = -1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    const auto cells = split_csv(line);
    if (head.empty()) {
      head = cells;
      for (size_t i = 0; i < f.size(); ++i)
        for (size_t c = 0; c < head.size(); ++c)
          if (head[c] == f[i].key) col[i] = int(c);
      for (size_t c = 0; c < head.size(); ++c)
        if (head[c] == o.response) ycol = int(c);
      for (size_t i = 0; i < f.size(); ++i)
        if (col[i] < 0) throw std::invalid_argument(o.data + ": no column '" + f[i].key + "' (the header has: " + line + ")");
      if (ycol < 0) throw std::invalid_argument(o.data + ": no response column '" + o.response + "' (the header has: " + line + ")");
      continue;
    }
    std::vector<double> c;
    try {
      for (size_t i = 0; i < f.size(); ++i) {
        double v = f[i].coded(std::stod(cells.at(col[i])));
        if (o.snap && std::fabs(v - std::round(v)) < 0.1) v = std::round(v);  // printed levels rounded
        c.push_back(v);
      }
      y.push_back(std::stod(cells.at(ycol)));
    } catch (const std::exception&) {
      throw std::invalid_argument(o.data + ":" + std::to_string(lineno) + ": not a number in '" + line + "'");
    }
    x.push_back(c);
  }
  std::vector<calibration::Term> terms;
  if (o.model == "linear") terms = calibration::linear_terms(f.size());
  else if (o.model == "quadratic") terms = calibration::quadratic_terms(f.size());
  else if (o.model == "seed-cubic") {
    if (f.size() != 4) throw std::invalid_argument("--model seed-cubic needs 4 factors");
    terms = calibration::seed_reduced_cubic();
  } else {
    terms = calibration::quadratic_terms(f.size());
    for (const auto& t : calibration::parse_terms(o.model, f.size())) terms.push_back(t);
  }
  const calibration::Fit fit = calibration::fit_response(f, x, y, terms);
  std::ostringstream os;
  os << "response " << o.response << " from " << o.data << ": " << y.size() << " runs, " << terms.size() << " terms ("
     << o.model << "); factors:";
  const auto L = calibration::letters(f.size());
  for (size_t i = 0; i < f.size(); ++i) os << " " << L[i] << " = " << f[i].key << " [" << f[i].low << ", " << f[i].high << "]";
  os << "\n\nANOVA (Type III sums of squares)\n" << fit.anova_table() << "\ncoded: " << fit.equation_coded() << "\n";
  if (!fit.coef_actual.empty()) {
    os << "actual: y = ";
    for (size_t k = 0; k < terms.size(); ++k)
      os << (k ? (fit.coef_actual[k] < 0 ? " - " : " + ") : "") << (k ? std::fabs(fit.coef_actual[k]) : fit.coef_actual[k])
         << (k ? " " + calibration::term_name(terms[k], L) : "");
    os << "\n";
  }
  os << "\nrun  actual  predicted  residual  leverage  ext.student  Cook's D\n";
  for (size_t r = 0; r < fit.runs.size(); ++r) {
    const auto& d = fit.runs[r];
    char b[160];
    std::snprintf(b, sizeof b, "%3zu %8.4g %10.4g %9.3g %9.3f %12.3f %9.3f%s\n", r + 1, d.actual, d.predicted, d.residual,
                  d.leverage, d.student_ext, d.cooks, d.flagged ? "  <- outlying" : "");
    os << b;
  }
  if (o.has_target) os << "\n" << calibration::optimise_target(fit, o.target).message << "\n";
  if (o.maximise) os << "\n" << calibration::optimise_extreme(fit, true).message << "\n";
  if (o.minimise) os << "\n" << calibration::optimise_extreme(fit, false).message << "\n";
  std::cout << os.str();
  std::filesystem::create_directories(o.out);
  std::ofstream(o.out + "/fit.txt") << os.str();
  std::ofstream c(o.out + "/fit.csv");
  c << "# response surface of " << o.response << " (coded units); factors";
  for (size_t i = 0; i < f.size(); ++i) c << " " << L[i] << "=" << f[i].key << ":" << f[i].low << ":" << f[i].high;
  c << "\nterm";
  for (const auto& l : L) c << "," << l;
  c << ",coefficient\n";
  for (size_t k = 0; k < terms.size(); ++k) {
    c << calibration::term_name(terms[k], L);
    for (int e : terms[k]) c << "," << e;
    char b[32];
    std::snprintf(b, sizeof b, ",%.12g\n", fit.coef[k]);
    c << b;
  }
  std::ofstream runs(o.out + "/runs.csv");
  runs << "run";
  for (const auto& l : L) runs << ",coded " << l;
  runs << ",actual,predicted,residual,leverage,external studentised,cooks\n";
  for (size_t r = 0; r < fit.runs.size(); ++r) {
    runs << r + 1;
    for (double v : x[r]) runs << "," << v;
    const auto& d = fit.runs[r];
    runs << "," << d.actual << "," << d.predicted << "," << d.residual << "," << d.leverage << "," << d.student_ext << ","
         << d.cooks << "\n";
  }
  std::cout << "wrote " << o.out << "/fit.txt, fit.csv, runs.csv (plot: /usr/bin/python3 examples/plot_response_surface.py "
            << o.out << ")\n";
  return 0;
}

experiments::VirtualTestOptions virtual_test(const CalibrateOptions& o) {
  return {o.params, o.overrides, o.out, o.threads, o.replicates};
}

int cmd_calibrate_repose(const CalibrateOptions& o) { return experiments::run_repose_test(virtual_test(o), std::cout); }

// Runs every case of a design CSV (calibrate design) as a campaign of `dibble calibrate repose`
// processes (resumable, --jobs at a time), then gathers each case's mean angle over its replicates
// into OUT/responses.csv, ready for `calibrate fit`.
int cmd_calibrate_run(const CalibrateOptions& o) {
  std::ifstream in(o.data);
  if (!in) throw std::invalid_argument("calibrate run: cannot read the design " + o.data);
  std::vector<std::string> keys, head;
  std::vector<calibration::CampaignCase> cases;
  std::vector<std::vector<std::string>> values;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto cells = split_csv(line);
    if (head.empty()) {
      head = cells;
      for (const auto& h : head)
        if (h != "run" && h != "point" && h.rfind("coded ", 0) != 0) keys.push_back(h);
      if (keys.empty()) throw std::invalid_argument(o.data + ": no factor columns (expected a calibrate design CSV)");
      continue;
    }
    calibration::CampaignCase c;
    char id[16];
    std::snprintf(id, sizeof id, "%03zu", cases.size() + 1);
    c.id = id;
    std::vector<std::string> v;
    for (size_t k = 0; k < head.size() && k < cells.size(); ++k)
      if (std::find(keys.begin(), keys.end(), head[k]) != keys.end()) c.overrides.push_back(head[k] + "=" + cells[k]), v.push_back(cells[k]);
    cases.push_back(c), values.push_back(v);
  }
  calibration::CampaignSpec spec;
  spec.dir = o.out;
  spec.program = calibration::this_program();
  const bool shear = o.test == "shear";
  spec.command = {"calibrate", shear ? "shear" : "repose"};
  if (!shear) spec.command.insert(spec.command.end(), {"--replicates", std::to_string(o.replicates)});
  for (const auto& p : o.params) spec.command.insert(spec.command.end(), {"--param", p});
  for (const auto& s : o.overrides) spec.command.insert(spec.command.end(), {"--set", s});
  spec.cases = cases;
  spec.jobs = o.jobs, spec.threads = o.threads;
  const auto res = calibration::run_campaign(spec, std::cout);
  const std::vector<std::string> rnames =
      shear ? std::vector<std::string>{"cohesion_kPa", "phi_deg", "coulomb_r2"}
            : std::vector<std::string>{"repose_angle_deg", "replicates", "spread_between_replicates_deg"};
  std::vector<std::string> columns{"run"};
  columns.insert(columns.end(), keys.begin(), keys.end());
  columns.insert(columns.end(), rnames.begin(), rnames.end());
  std::ofstream out(o.out + "/responses.csv");
  for (size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << columns[c];
  out << "\n";
  std::vector<double> table;  // rows x columns, for responses.h5
  size_t done = 0;
  for (size_t c = 0; c < res.size(); ++c) {
    if (res[c].state != calibration::CaseResult::State::Done && res[c].state != calibration::CaseResult::State::AlreadyDone) continue;
    std::vector<double> resp;
    try {
      if (shear) {
        const std::string f = res[c].dir + "/coulomb.csv";
        resp = {experiments::csv_column(f, "cohesion", false) / 1e3, experiments::csv_column(f, "phi", false),
                experiments::csv_column(f, "r2", false)};
      } else {
        const std::vector<double> a = experiments::repose_angles(res[c].dir);
        double m = 0, s2 = 0;
        for (double x : a) m += x / a.size();
        for (double x : a) s2 += (x - m) * (x - m);
        resp = {m, double(a.size()), a.size() > 1 ? std::sqrt(s2 / (a.size() - 1)) : 0.0};
      }
    } catch (const std::exception& err) {
      std::cout << "case " << cases[c].id << ": " << err.what() << "\n";
      continue;
    }
    if (resp.size() != rnames.size()) continue;
    out << cases[c].id;
    table.push_back(std::stod(cases[c].id));
    for (const auto& v : values[c]) out << "," << v, table.push_back(std::stod(v));
    for (double v : resp) out << "," << v, table.push_back(v);
    out << "\n";
    ++done;
  }
  out.close();
  write_table_h5(o.out + "/responses.h5", columns, table, o.data);
  std::cout << done << "/" << res.size() << " cases -> " << o.out << "/responses.csv and responses.h5 (fit it with: "
            << "dibble calibrate fit " << o.out << "/responses.csv --response " << rnames[0] << " --factor KEY=LOW:HIGH ...)\n";
  return done == res.size() ? 0 : 1;
}

// The direct-shear series: one run per normal stress (in this process), the peak shear stress of
// each, the Coulomb fit over them; OUT/shear.csv, OUT/curves.csv, OUT/shear.png.
int cmd_calibrate_shear(const CalibrateOptions& o) { return experiments::run_shear_test(virtual_test(o), std::cout); }

// Reads a fit written by `calibrate fit` (OUT/fit.csv) back into a Fit (terms, coefficients,
// factors) for prediction and optimisation.
static calibration::Fit read_fit(const std::string& dir) {
  std::ifstream in(dir + "/fit.csv");
  if (!in) throw std::invalid_argument("calibrate verify: no " + dir + "/fit.csv (run calibrate fit first)");
  calibration::Fit fit;
  std::string line;
  std::getline(in, line);
  std::istringstream head(line.substr(line.find("factors") + 7));
  for (std::string tok; head >> tok;) {
    const auto eq = tok.find('='), c2 = tok.rfind(':'), c1 = tok.rfind(':', c2 - 1);
    fit.factors.push_back({tok.substr(eq + 1, c1 - eq - 1), std::stod(tok.substr(c1 + 1, c2 - c1 - 1)), std::stod(tok.substr(c2 + 1))});
  }
  const size_t k = fit.factors.size();
  fit.factor_letters = calibration::letters(k);
  std::getline(in, line);  // column names
  while (std::getline(in, line)) {
    const auto cells = split_csv(line);
    if (cells.size() < k + 2) continue;
    calibration::Term t;
    for (size_t i = 0; i < k; ++i) t.push_back(std::stoi(cells[1 + i]));
    fit.terms.push_back(t), fit.coef.push_back(std::stod(cells[1 + k]));
  }
  if (fit.terms.empty()) throw std::invalid_argument(dir + "/fit.csv has no terms");
  return fit;
}

// Optimisation on a stored fit: a target value, or the largest or smallest response in the bounds.
int cmd_calibrate_optimise(const CalibrateOptions& o) {
  const calibration::Fit fit = read_fit(o.data);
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
  const calibration::Fit fit = read_fit(o.data);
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
  std::ofstream(o.out + "/verification.txt") << opt.message << "\n" << b;
  return rc;
}

}  // namespace dibble::app
