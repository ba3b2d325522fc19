// Checkpoints of a whole run (Simulation::save / restore): the system, the factories, the sensors,
// the frame schedule and every step hook with state (the coupling and its mechanism).
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "dibble_version.h"
#include "simulation.h"
#include "state_archive.h"

namespace dibble::dem {

// Raised whenever what is stored changes; a checkpoint of another format is refused by name.
constexpr int64_t kCheckpointFormat = 4;

void Simulation::save(const std::string& path) const {
  StateArchive a;
  a.put_text("meta/program", std::string("dibble " DIBBLE_VERSION " (" DIBBLE_GIT ")"));
  a.put_text("meta/scenario", scenario_text_);
  a.put_int("meta/format", kCheckpointFormat);
  a.put_double("meta/time", sys_->time());
  a.put_int("meta/threads", sys_->settings().threads);
  sys_->save(a, "dem/");
  a.put(std::string("run/clock"), std::vector<double>{next_frame_, max_omega_dt_, max_omega_t_});
  a.put_int("run/warned_stiff", warned_stiff_);
  a.put("run/pending_broken", pending_broken_);
  for (const auto& f : factories_) f.save(a, "run/factories/" + f.spec().name + "/");
  for (size_t k = 0; k < sensors_.size(); ++k) {
    const std::string key = "run/sensors/" + sensors_[k]->spec().name + "/";
    sensors_[k]->save(a, key);
    a.put(key + "last", last_[k]);
  }
  for (const auto* h : hooks_)
    if (!h->state_key().empty()) h->save(a, "hooks/" + h->state_key() + "/");
  a.save(path);
}

std::vector<std::string> Simulation::restore(const std::string& path) {
  const StateArchive a = StateArchive::load(path);
  const int64_t format = a.has("meta/format") ? a.get_int("meta/format") : 1;
  if (format != kCheckpointFormat)
    throw std::runtime_error("checkpoint " + path + " has format " + std::to_string(format) + " (" +
                             (a.has("meta/program") ? a.get_text("meta/program") : std::string("an older dibble")) +
                             "); this dibble reads format " + std::to_string(kCheckpointFormat) + ": rerun the run that wrote it");
  sys_->set_dt(dt_at(a.get_double("meta/time")));  // the step the schedule takes there
  std::vector<std::string> notes = sys_->load(a, "dem/");
  std::vector<double> clock;
  a.get("run/clock", clock);
  next_frame_ = clock.at(0), max_omega_dt_ = clock.at(1), max_omega_t_ = clock.at(2);
  warned_stiff_ = static_cast<int>(a.get_int("run/warned_stiff"));
  a.get("run/pending_broken", pending_broken_);
  const double t = sys_->time();
  for (auto& f : factories_) {
    const std::string key = "run/factories/" + f.spec().name + "/";
    if (a.has(key + "counts")) {
      f.load(a, key);
    } else if (f.spec().type != "pour") {
      f.finish();
      notes.push_back("factory '" + f.spec().name + "' is not in the checkpoint: not run (the bed is the checkpoint's)");
    }
  }
  for (size_t k = 0; k < sensors_.size(); ++k) {
    const std::string key = "run/sensors/" + sensors_[k]->spec().name + "/";
    if (a.has(key + "next")) {
      sensors_[k]->load(a, key);
      a.get(key + "last", last_[k]);
    } else {
      sensors_[k]->start_at(t);
      notes.push_back("sensor '" + sensors_[k]->spec().name + "' is not in the checkpoint: starts at t = " +
                      std::to_string(t) + " s");
    }
  }
  for (auto* h : hooks_) {
    if (h->state_key().empty()) continue;
    const std::string key = "hooks/" + h->state_key() + "/";
    if (a.keys(key).empty()) {
      notes.push_back(h->state_key() + " is not in the checkpoint: it starts fresh");
      continue;
    }
    for (auto& n : h->load(a, key)) notes.push_back(std::move(n));
  }
  restored_ = true;
  return notes;
}

// The checkpoint text stored in a file, for a caller that compares scenarios before restoring.
std::string checkpoint_scenario(const std::string& path) {
  return StateArchive::load(path).get_text("meta/scenario");
}

}  // namespace dibble::dem
