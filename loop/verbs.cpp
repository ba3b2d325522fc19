// The loop's verbs: compare, diagnose, history (recalibrate.cpp, synthesize.cpp).
#include "verbs.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <stdexcept>

#include "csv.h"
#include "diagnose.h"
#include "ledger.h"
#include "plot.h"
#include "session.h"

namespace dibble::loop {
namespace fs = std::filesystem;

int compare(const Request& c, std::ostream& log) {
  const auto [ex, m, o] = open_session(c);
  const Response r = ensemble_response(ex, m, {}, o, "compare-" + m.name, log);
  report(r, m, c, ex, c.out + "/compare-" + m.name, log);
  log << "wrote " << c.out << "/compare-" << m.name << "/compare.csv, compare.txt, overlay.csv, compare.png\n";
  return 0;
}

int diagnose(const Request& c, std::ostream& log) {
  const auto [ex, m, o] = open_session(c);
  std::map<std::string, double> ranges;
  for (const auto& r : c.ranges) {
    const auto eq = r.find('='), colon = r.find(':', eq);
    if (eq == std::string::npos || colon == std::string::npos)
      throw std::invalid_argument("--range " + r + ": expected EFFECT=0:MAX or EFFECT.PARAM=0:MAX");
    ranges[r.substr(0, eq)] = parse_number(r.substr(colon + 1), "--range " + r + ": MAX");
  }
  Response base;
  const Diagnosis d = loop::diagnose(ex, m, o, ranges, log, &base);
  const std::string dir = c.out + "/diagnose-" + m.name;
  fs::create_directories(dir);
  std::ofstream(dir + "/diagnosis.csv") << diagnosis_csv(d);
  std::ofstream(dir + "/signatures.csv") << signatures_csv(d, base);
  const std::string text = diagnosis_text(d);
  std::ofstream(dir + "/diagnosis.txt") << text;
  log << "\n" << text;
  if (!d.ranked.empty() && d.ranked.front().supported) {
    const auto& t = d.ranked.front();
    ModelVersion next = m;
    next.parent = m.name;
    next.name = c.name.empty() ? m.name + "+" + t.c.effect : c.name;
    next.fitted_to = c.measurements;
    next.note = "dibble diagnose: " + t.c.label() + ", " + t.c.param + " fitted within [0, " + std::to_string(t.c.hi) + "]";
    // A planter effect goes to the experiments with a mechanism only (the other tests have none).
    if (t.c.mechanism())
      for (const auto& type : mechanism_types(ex))
        for (const auto& s : t.c.sets(t.strength)) next.by_type[type].push_back(s);
    else
      for (const auto& s : t.c.sets(t.strength)) next.sets.push_back(s);
    save_model(next, dir + "/next_model.toml");
    log << "the model with it: " << dir << "/next_model.toml (compare it, or refine with dibble recalibrate)\n";
  }
  experiments::plot_with("plot_diagnosis.py", dir, log);
  return 0;
}

int history(const std::string& ledger, std::ostream& log) {
  log << history_text(ledger);
  experiments::plot_with("plot_history.py", ledger, log);
  log << "plot: " << ledger << "/history.png\n";
  return 0;
}

}  // namespace dibble::loop
