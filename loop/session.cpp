#include "session.h"
#include "atomic_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <stdexcept>

#include "channels.h"
#include "experiment_type.h"
#include "ledger.h"
#include "model_info.h"
#include "scenario.h"
#include "plot.h"

namespace dibble::loop {
namespace fs = std::filesystem;

LoopOptions loop_options(const Request& r) {
  LoopOptions o;
  o.out = r.out, o.beds = r.beds, o.jobs = r.jobs, o.threads = r.threads, o.executor = r.executor, o.scatter = !r.no_scatter, o.from_beds = r.from_beds;
  return o;
}

ModelVersion model_of(const Request& r) {
  ModelVersion m = r.model.empty() ? ModelVersion{} : load_model(r.model);
  for (const auto& s : r.sets) m.sets.push_back(s);
  return m;
}

void check_scenarios(const std::vector<Experiment>& ex, const ModelVersion& m, const std::string& file) {
  for (const auto& e : ex) {
    check_channels(e, file);
    if (!e.type_of().has_bed()) continue;
    app::Scenario sc;
    try {
      sc = app::load_scenario(e.scenario, m.overrides_for(e));
    } catch (const app::ScenarioError& err) {
      throw std::runtime_error(file + ": experiment '" + e.name + "' with model '" + m.name + "':\n" + err.what());
    }
    // Its bed is the checkpoint at the end of settling: without one the first run would settle and
    // then fail to find it.
    if (sc.run.checkpoint_times.empty())
      throw std::runtime_error(file + ": experiment '" + e.name + "' (type " + e.type + ") continues from a settled bed, but its "
                               "scenario " + e.scenario + " writes no checkpoint: set run.checkpoint_at to the end of settling" +
                               (e.kind && !experiments::experiment_types().contains(e.type) ? " (or bed = false in its type)" : ""));
  }
}

// --only: the named experiments of the file, in the file's order; a name it lacks is an error
// that lists what it has.
std::vector<Experiment> only_named(std::vector<Experiment> ex, const Request& r) {
  if (r.only.empty()) return ex;
  std::string names;
  for (const auto& e : ex) names += (names.empty() ? "" : ", ") + e.name;
  for (const auto& n : r.only)
    if (std::none_of(ex.begin(), ex.end(), [&](const Experiment& e) { return e.name == n; }))
      throw std::invalid_argument("--only " + n + ": " + r.measurements + " has no experiment of that name (it has: " + names + ")");
  ex.erase(std::remove_if(ex.begin(), ex.end(),
                          [&](const Experiment& e) { return std::find(r.only.begin(), r.only.end(), e.name) == r.only.end(); }),
           ex.end());
  return ex;
}

Session open_session(const Request& r) {
  Session s{only_named(load_measurements(r.measurements), r), model_of(r), loop_options(r)};
  check_scenarios(s.ex, s.m, r.measurements);
  // The ledger is written after the runs (hours of them in a diagnosis): a path that cannot be a
  // folder is refused before any run, not after.
  if (!r.ledger.empty() && fs::exists(r.ledger) && !fs::is_directory(r.ledger))
    throw std::invalid_argument("--ledger " + r.ledger + ": exists and is not a folder (a ledger is a folder of models.csv and errors.csv)");
  return s;
}

std::string folder_suffix(const Request& r) {
  std::string s;
  for (size_t k = 0; k < r.only.size(); ++k) s += (k ? "+" : "-") + r.only[k];
  return s;
}

std::string data_label(const Request& r) {
  std::string s = r.measurements;
  for (size_t k = 0; k < r.only.size(); ++k) s += (k ? ", " : " (experiments ") + r.only[k] + (k + 1 == r.only.size() ? ")" : "");
  return s;
}

namespace {
// The contact model of the first experiment with a scenario (its file's, or the one a lab test
// generates): what the ledger records of the model.
std::string describe(const std::vector<Experiment>& ex, const ModelVersion& m) {
  for (const auto& e : ex)
    if (const auto sc = model_scenario(e, m)) return app::build_contact_model(*sc).describe();
  return "";
}
}  // namespace

double report(const Response& resp, const ModelVersion& m, const Request& r, const std::vector<Experiment>& ex,
              const std::string& dir, std::ostream& log) {
  fs::create_directories(dir);
  const auto rows = misfit_table(resp);
  size_t n = 0;
  const double chi2 = total_chi2(resp, &n);
  write_file_atomically(dir + "/compare.csv", misfit_csv(rows));
  write_file_atomically(dir + "/overlay.csv", overlay_csv(resp));
  char b[300];
  std::snprintf(b, sizeof b, "model %s: chi2 = %.5g over %zu samples, chi2/n = %.4g (p = %.3g)\n", m.name.c_str(), chi2, n,
                chi2 / std::max<size_t>(n, 1), calibration::chi2_p_value(chi2, static_cast<double>(n)));
  const std::string text = misfit_text(rows) + "\n" + b;
  write_file_atomically(dir + "/compare.txt", text);
  log << text;
  if (!r.ledger.empty()) {
    ledger_add(r.ledger, m, data_label(r), rows, chi2, n, describe(ex, m));
    log << "ledger " << r.ledger << ": model " << m.name << " recorded\n";
  }
  experiments::plot_with("plot_compare.py", dir, log);
  return chi2;
}

}  // namespace dibble::loop
