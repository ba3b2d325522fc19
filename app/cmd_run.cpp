#include <csignal>
#include "atomic_file.h"
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.h"
#include "h5_reader.h"
#include "h5_writer.h"
#include "planting_metrics.h"
#include "scenario.h"

namespace dibble::app {

static void on_sigint(int) { dem::stop_requested().store(true); }

int cmd_run(const RunOptions& o) {
  Scenario sc = load_scenario(o.scenario, o.overrides);
  dem::TimeStepReport ts;
  std::vector<std::string> changes;
  if (!o.from.empty()) changes = checkpoint_changes(sc, o.from);  // refuses inconsistent continuations
  auto sim = build_simulation(sc, o.threads, &ts, o.from.empty());
  std::filesystem::create_directories(o.out);
  sc.run.checkpoint_dir = o.out;
  sim->set_run_settings(sc.run);
  std::vector<std::string> restore_notes;
  if (!o.from.empty()) {
    restore_notes = sim->restore(o.from);
    if (sim->system().time() >= sc.run.end_time - 1e-12)
      throw std::runtime_error("checkpoint " + o.from + " is at t = " + std::to_string(sim->system().time()) +
                               " s, not before run.end_time = " + std::to_string(sc.run.end_time) + " s: nothing to run");
  }
  const std::string h5 = o.out + "/" + sc.output;
  std::cout << "dibble run: " << sc.name << " (" << sc.source << "), " << o.threads << " thread(s)\n";
  for (const auto& n : sc.notes) std::cout << n << "\n";
  if (!o.from.empty()) {
    std::cout << "continuing from " << o.from << " at t = " << sim->system().time() << " s"
              << (changes.empty() ? " (same scenario: the continuation repeats the uninterrupted run)" : "") << "\n";
    for (const auto& c : changes) std::cout << "  changed " << c << "\n";
    for (const auto& n : restore_notes) std::cout << "  note: " << n << "\n";
  }
  std::cout
            << "time step: " << ts.message << (ts.safe ? "" : "  [UNSAFE, forced]") << "\n"
            << "model:\n" << sim->system().model().describe()
            << "particles at start: " << sim->system().particles().size() << ", end time " << sc.run.end_time
            << " s\nresults: " << h5 << " (open the .xdmf in ParaView)\n";
  dem::H5Writer out(h5, sc.text, sim->system().model().describe(), o.threads);
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  dem::RunResult r;
  try {
    r = sim->run(&out, std::cout);
  } catch (const std::exception& e) {
    // The frames so far stay in the file; record why the run stopped, then report the error.
    try {
      out.close("run STOPPED at t = " + std::to_string(sim->system().time()) + " s: " + e.what() + "\n");
    } catch (const std::exception&) {  // (a full disk: the first error is the one to report)
    }
    throw;
  }
  std::signal(SIGINT, SIG_DFL);
  std::string summary = r.summary;
  if (sc.coupling && dem::H5Reader(h5).has("series/mechanism")) {  // (none when it ended before the planter started)
    // The planting results a sweep compares (and measurements are compared with): OUT/metrics.csv.
    const auto m = experiments::planting_metrics(h5);
    write_file_atomically(o.out + "/metrics.csv", experiments::metrics_csv(m));
    summary += "planting results (" + o.out + "/metrics.csv):\n" + experiments::metrics_text(m);
  }
  std::cout << summary;
  write_file_atomically(o.out + "/summary.txt", summary);
  return r.interrupted ? 130 : 0;
}

int cmd_check(const std::string& file, const std::vector<std::string>& overrides) {
  Scenario sc = load_scenario(file, overrides);
  models::ContactModel cm = build_contact_model(sc);
  const dem::TimeStepReport ts = check_time_step(sc, cm);
  for (const auto& n : sc.notes) std::cout << n << "\n";
  std::cout << file << ": OK\n  " << sc.materials.size() << " materials, " << sc.pairs.size() << " pairs, "
            << sc.walls.size() << " walls, " << sc.bodies.size() << " mesh bodies, " << sc.factories.size() << " factories, " << sc.sensors.size()
            << " sensors\n  time step: " << ts.message << (ts.safe ? "" : "  [UNSAFE, forced]") << "\n"
            << "  model:\n" << cm.describe();
  return 0;
}

}  // namespace dibble::app
