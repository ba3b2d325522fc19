// The files of `dibble calibrate fit`: the runs table it reads, its report, fit.csv and runs.csv.
#include "fit_files.h"
#include "atomic_file.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "csv.h"

namespace dibble::calibration {

RunsTable read_runs_csv(const std::string& path, const std::vector<Factor>& f, const std::string& response, bool snap) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("calibrate fit: cannot read " + path);
  std::vector<std::string> head;
  RunsTable t;
  auto& x = t.x;
  auto& y = t.y;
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
        if (head[c] == response) ycol = int(c);
      for (size_t i = 0; i < f.size(); ++i)
        if (col[i] < 0) throw std::invalid_argument(path + ": no column '" + f[i].key + "' (the header has: " + line + ")");
      if (ycol < 0) throw std::invalid_argument(path + ": no response column '" + response + "' (the header has: " + line + ")");
      continue;
    }
    std::vector<double> c;
    try {
      for (size_t i = 0; i < f.size(); ++i) {
        double v = f[i].coded(std::stod(cells.at(col[i])));
        if (snap && std::fabs(v - std::round(v)) < 0.1) v = std::round(v);  // printed levels rounded
        c.push_back(v);
      }
      y.push_back(std::stod(cells.at(ycol)));
    } catch (const std::exception&) {
      throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": not a number in '" + line + "'");
    }
    x.push_back(c);
  }
  return t;
}

std::vector<Term> terms_named(const std::string& model, size_t k) {
  std::vector<Term> terms;
  if (model == "linear") terms = linear_terms(k);
  else if (model == "quadratic") terms = quadratic_terms(k);
  else if (model == "seed-cubic") {
    if (k != 4) throw std::invalid_argument("--model seed-cubic needs 4 factors");
    terms = seed_reduced_cubic();
  } else {
    terms = quadratic_terms(k);
    for (const auto& t : parse_terms(model, k)) terms.push_back(t);
  }
  return terms;
}

std::string fit_text(const Fit& fit, const std::string& response, const std::string& source, const std::string& model) {
  std::ostringstream os;
  os << "response " << response << " from " << source << ": " << fit.runs.size() << " runs, " << fit.terms.size() << " terms ("
     << model << "); factors:";
  const auto L = letters(fit.factors.size());
  for (size_t i = 0; i < fit.factors.size(); ++i) os << " " << L[i] << " = " << fit.factors[i].key << " [" << fit.factors[i].low << ", " << fit.factors[i].high << "]";
  os << "\n\nANOVA (Type III sums of squares)\n" << fit.anova_table() << "\ncoded: " << fit.equation_coded() << "\n";
  if (!fit.coef_actual.empty()) {
    os << "actual: y = ";
    for (size_t k = 0; k < fit.terms.size(); ++k)
      os << (k ? (fit.coef_actual[k] < 0 ? " - " : " + ") : "") << (k ? std::fabs(fit.coef_actual[k]) : fit.coef_actual[k])
         << (k ? " " + term_name(fit.terms[k], L) : "");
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
  return os.str();
}

void write_fit_files(const std::string& dir, const Fit& fit, const std::vector<std::vector<double>>& x, const std::string& response) {
  const auto L = letters(fit.factors.size());
  AtomicFileStream c(dir + "/fit.csv");
  c << "# response surface of " << response << " (coded units); factors";
  for (size_t i = 0; i < fit.factors.size(); ++i) c << " " << L[i] << "=" << fit.factors[i].key << ":" << fit.factors[i].low << ":" << fit.factors[i].high;
  c << "\nterm";
  for (const auto& l : L) c << "," << l;
  c << ",coefficient\n";
  for (size_t k = 0; k < fit.terms.size(); ++k) {
    c << term_name(fit.terms[k], L);
    for (int e : fit.terms[k]) c << "," << e;
    char b[32];
    std::snprintf(b, sizeof b, ",%.12g\n", fit.coef[k]);
    c << b;
  }
  c.commit();
  AtomicFileStream runs(dir + "/runs.csv");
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
  runs.commit();
}

// Reads a fit written by `calibrate fit` (OUT/fit.csv) back into a Fit (terms, coefficients,
// factors) for prediction and optimisation.
Fit read_fit(const std::string& dir) {
  std::ifstream in(dir + "/fit.csv");
  if (!in) throw std::invalid_argument("calibrate verify: no " + dir + "/fit.csv (run calibrate fit first)");
  Fit fit;
  std::string line;
  std::getline(in, line);
  std::istringstream head(line.substr(line.find("factors") + 7));
  for (std::string tok; head >> tok;) {
    const auto eq = tok.find('='), c2 = tok.rfind(':'), c1 = tok.rfind(':', c2 - 1);
    fit.factors.push_back({tok.substr(eq + 1, c1 - eq - 1), std::stod(tok.substr(c1 + 1, c2 - c1 - 1)), std::stod(tok.substr(c2 + 1))});
  }
  const size_t k = fit.factors.size();
  fit.factor_letters = letters(k);
  std::getline(in, line);  // column names
  while (std::getline(in, line)) {
    const auto cells = split_csv(line);
    if (cells.size() < k + 2) continue;
    Term t;
    for (size_t i = 0; i < k; ++i) t.push_back(std::stoi(cells[1 + i]));
    fit.terms.push_back(t), fit.coef.push_back(std::stod(cells[1 + k]));
  }
  if (fit.terms.empty()) throw std::invalid_argument(dir + "/fit.csv has no terms");
  return fit;
}

}  // namespace dibble::calibration
