// dibble sweep: a what-if study. Every combination of the varied keys' values is one case; all
// cases continue from one checkpoint of the settled soil (made once, in OUT/base, unless --from
// names one) and run as parallel processes (calibration/campaign.h: resumable). Then one table
// of the planting results per case (OUT/sweep.csv) and PNG plots of each result against the
// varied keys (examples/plot_sweep.py).

#include <cmath>
#include "atomic_file.h"
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "campaign.h"
#include "commands.h"
#include "design.h"
#include "planting_metrics.h"
#include "plot.h"
#include "scenario.h"

namespace dibble::app {
namespace fs = std::filesystem;
namespace {

std::atomic<bool> g_stop{false};
void on_sigint(int) { g_stop.store(true); }


// Keys that change the soil before the planter starts: their cases cannot share a soil checkpoint.
bool changes_the_soil(const std::string& key) {
  for (const char* p : {"mechanism.", "coupling.", "run.", "sensors."})
    if (key.rfind(p, 0) == 0) return false;
  return true;
}

std::string csv_escape(const std::string& s) {
  return s.find_first_of(",\"") == std::string::npos ? s : "\"" + s + "\"";
}

}  // namespace

int cmd_sweep(const SweepOptions& o) {
  if (o.vary.empty()) throw std::invalid_argument("sweep: give at least one --vary KEY=VALUES (e.g. mechanism.lambda=1.0,1.068,1.1)");
  calibration::ValueGrid grid;
  for (const auto& v : o.vary) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument("sweep: --vary '" + v + "' is not KEY=VALUES (VALUES: a,b,c or from:to:count)");
    grid.keys.push_back(v.substr(0, eq));
    try {
      grid.values.push_back(calibration::parse_values(v.substr(eq + 1)));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("sweep: --vary " + grid.keys.back() + ": " + e.what());
    }
  }
  const auto combos = grid.combinations();
  // Every case is validated before anything runs: a bad key or value fails now, not after hours.
  std::vector<calibration::CampaignCase> cases;
  for (size_t c = 0; c < combos.size(); ++c) {
    calibration::CampaignCase cc;
    char id[16];
    std::snprintf(id, sizeof id, "%03zu", c);
    cc.id = id;
    for (size_t k = 0; k < grid.keys.size(); ++k) cc.overrides.push_back(grid.keys[k] + "=" + combos[c][k]);
    std::vector<std::string> all = o.overrides;
    all.insert(all.end(), cc.overrides.begin(), cc.overrides.end());
    try {
      load_scenario(o.scenario, all);
    } catch (const ScenarioError& e) {
      // The varied values reach the loader as overrides; say they came from --vary.
      std::vector<std::string> problems;
      for (std::string p : e.problems()) {
        for (const auto& ov : cc.overrides)
          if (p.rfind("--set " + ov + ":", 0) == 0) p = "--vary " + ov.substr(0, ov.find('=')) + " (case " + cc.id + ": " + ov + ")" + p.substr(6 + ov.size());
        problems.push_back(p);
      }
      throw ScenarioError(problems);
    }
    cases.push_back(cc);
  }
  const Scenario base = load_scenario(o.scenario, o.overrides);
  // The table is of planting metrics (drive torque, draft, jaw loads, the hole): a scenario without
  // a coupled planter has none, which is known now, not after every case has run (issue #16).
  if (!base.coupling)
    throw std::invalid_argument("sweep: " + o.scenario + " has no [coupling] (a planter in the soil): a sweep tabulates planting "
                                "results (for a scenario without a planter, run each variant with `dibble run --set`)");
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  const std::string program = calibration::this_program();
  std::string from = o.from;
  bool soil_varied = false;
  for (const auto& k : grid.keys) soil_varied |= changes_the_soil(k);
  if (from.empty() && base.coupling && !soil_varied) {
    // The settled soil, once: the base scenario up to the planter's start.
    calibration::CampaignSpec soil;
    soil.dir = o.out + "/base";
    soil.program = program;
    soil.command = {"run", o.scenario};
    for (const auto& s : o.overrides) soil.command.insert(soil.command.end(), {"--set", s});
    char t[64];
    std::snprintf(t, sizeof t, "run.end_time=%.10g", base.coupling->settings.start_time);
    soil.cases = {{"soil", {t, "run.checkpoint_end=true"}}};
    soil.threads = o.threads * o.jobs;
    soil.executor = o.executor;
    std::cout << "sweep: the settled soil up to the planter's start (t = " << base.coupling->settings.start_time
              << " s), once, in " << soil.dir << "\n";
    const auto r = calibration::run_campaign(soil, std::cout, &g_stop);
    if (r[0].state != calibration::CaseResult::State::Done && r[0].state != calibration::CaseResult::State::AlreadyDone)
      throw std::runtime_error("sweep: the settled-soil run failed (see " + r[0].dir + "/log.txt)");
    from = r[0].dir + "/checkpoint.h5";
  } else if (from.empty()) {
    std::cout << "sweep: a varied key changes the soil, so every case runs from the start\n";
  }
  calibration::CampaignSpec spec;
  spec.dir = o.out;
  spec.program = program;
  spec.command = {"run", o.scenario};
  if (!from.empty()) spec.command.insert(spec.command.end(), {"--from", fs::absolute(from).string()});
  for (const auto& s : o.overrides) spec.command.insert(spec.command.end(), {"--set", s});
  spec.cases = cases;
  spec.jobs = o.jobs;
  spec.threads = o.threads;
  spec.executor = o.executor;
  std::cout << "sweep: " << cases.size() << " cases";
  for (size_t k = 0; k < grid.keys.size(); ++k) std::cout << (k ? " x " : " over ") << grid.keys[k] << " (" << grid.values[k].size() << ")";
  std::cout << "\n";
  const auto results = calibration::run_campaign(spec, std::cout, &g_stop);
  std::signal(SIGINT, SIG_DFL);

  // The comparison table: varied values and planting results per finished case.
  std::ostringstream csv, table;
  std::vector<std::string> names;
  size_t done = 0;
  for (size_t c = 0; c < results.size(); ++c) {
    const auto& r = results[c];
    const bool ok = r.state == calibration::CaseResult::State::Done || r.state == calibration::CaseResult::State::AlreadyDone;
    std::vector<experiments::Metric> m;
    if (ok) m = experiments::planting_metrics(r.dir + "/results.h5");
    if (names.empty() && !m.empty()) {
      csv << "case";
      for (const auto& k : grid.keys) csv << "," << k;
      for (const auto& x : m) csv << "," << x.name << " [" << x.unit << "]", names.push_back(x.name);
      csv << ",wall time [s]\n";
    }
    if (!ok) continue;
    ++done;
    csv << r.id;
    for (const auto& v : combos[c]) csv << "," << csv_escape(v);
    for (const auto& x : m) {
      char b[32];
      std::snprintf(b, sizeof b, "%.6g", x.value);
      csv << "," << b;
    }
    csv << "," << r.wall_time << "\n";
  }
  write_file_atomically(o.out + "/sweep.csv", csv.str());
  std::cout << "\nsweep: " << done << "/" << results.size() << " cases finished; table " << o.out << "/sweep.csv\n" << csv.str();
  if (done) experiments::plot_with("plot_sweep.py", o.out + "/sweep.csv", std::cout);
  if (done < results.size()) {
    std::cout << "sweep: " << results.size() - done << " case(s) not finished; run the same command again to resume\n";
    return g_stop.load() ? 130 : 1;
  }
  return 0;
}

}  // namespace dibble::app
