#pragma once
// What the loop's verbs share: the model of a request, its options, the checks before any run, and
// the report of a comparison (files, ledger, plot).
#include <iosfwd>
#include <string>
#include <vector>

#include "runs.h"
#include "verbs.h"

namespace dibble::loop {

LoopOptions loop_options(const Request& r);
ModelVersion model_of(const Request& r);

// A request opened: its experiments and model, checked (check_scenarios) before anything runs.
struct Session {
  std::vector<Experiment> ex;
  ModelVersion m;
  LoopOptions o;
};
Session open_session(const Request& r);
// Every experiment's channels can be read and its scenario loads with the model's overrides,
// before anything runs.
void check_scenarios(const std::vector<Experiment>& ex, const ModelVersion& m, const std::string& file);
// Writes the comparison of response `resp` into `dir` (compare.csv, .txt, overlay.csv, .png) and
// the ledger; returns chi2.
double report(const Response& resp, const ModelVersion& m, const Request& r, const std::vector<Experiment>& ex,
              const std::string& dir, std::ostream& log);

}  // namespace dibble::loop
