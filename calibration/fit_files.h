#pragma once
// The files of a response-surface fit (`dibble calibrate fit`): the CSV of runs it reads (a header
// row, # lines are comments), its report (ANOVA, coefficients, diagnostics), and what it writes for
// the plots and for later optimisation: DIR/fit.csv (factors, terms, coefficients in coded units),
// which read_fit reads back, and DIR/runs.csv (per run: coded levels and diagnostics).
#include <string>
#include <vector>

#include "response_surface.h"

namespace dibble::calibration {

struct RunsTable {
  std::vector<std::vector<double>> x;  // coded levels, runs x factors
  std::vector<double> y;               // the response
};
// Columns named by the factors' keys and `response`; `snap` rounds coded values within 0.1 of an
// integer (levels printed rounded). Errors name the file, the line and the column.
RunsTable read_runs_csv(const std::string& path, const std::vector<Factor>& factors, const std::string& response, bool snap);
// "linear", "quadratic", "seed-cubic" (4 factors), or extra terms on the quadratic ("A2B,AB2").
std::vector<Term> terms_named(const std::string& model, size_t factors);
std::string fit_text(const Fit& fit, const std::string& response, const std::string& source, const std::string& model);
void write_fit_files(const std::string& dir, const Fit& fit, const std::vector<std::vector<double>>& x, const std::string& response);
Fit read_fit(const std::string& dir);  // DIR/fit.csv

}  // namespace dibble::calibration
