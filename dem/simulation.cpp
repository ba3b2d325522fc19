#include "simulation.h"

#include "duration.h"

#include <algorithm>
#include <stdexcept>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

namespace dibble::dem {

std::atomic<bool>& stop_requested() {
  static std::atomic<bool> flag{false};
  return flag;
}

Simulation::Simulation(std::unique_ptr<System> sys, std::vector<FactorySpec> factories,
                       std::vector<SensorSpec> sensors, RunSettings run)
    : sys_(std::move(sys)), run_(run), dt_main_(sys_->settings().dt) {
  for (auto& f : factories) factories_.emplace_back(std::move(f));
  for (auto& s : sensors) sensors_.push_back(make_sensor(s));
  last_.resize(sensors_.size());
}

// The time-step schedule: run.settle_dt while t is before run.settle_until (to within half a step),
// the solver's dt after. Velocity Verlet takes a new dt between two steps as it is: each step
// (half kick, drift, forces, half kick) uses one dt, and the contact springs' increments are the
// relative motion over that step (LIGGGHTS changes its step the same way, with `timestep`
// between two `run` commands).
double Simulation::dt_at(double t) const {
  return run_.settle_dt > 0 && t + 0.5 * run_.settle_dt < run_.settle_until ? run_.settle_dt : dt_main_;
}

long Simulation::steps_to(double until) const {
  const double u = std::min(until, run_.end_time);
  if (switch_k_ > k_ && u > switch_t_)  // settling now, the solver's dt after the switch
    return (switch_k_ - k_) + std::max(0L, std::lround((u - switch_t_) / dt_main_));
  return std::max(0L, std::lround((u - sys_->time()) / sys_->settings().dt));
}

void Simulation::setup() {
  for (auto& f : factories_) f.insert(*sys_);
}

void Simulation::sample(H5Writer* out) {
  const double t = sys_->time();
  for (size_t k = 0; k < sensors_.size(); ++k) {
    Sensor& s = *sensors_[k];
    if (!s.due(t)) continue;
    last_[k] = s.sample(*sys_);
    if (out) out->append_row(s.spec().name, s.columns(), t, last_[k]);
    s.advance();
  }
}

// Broken bonds are collected every step and written with the next frame, in one block: the XDMF
// file (rewritten with each frame) then always describes exactly the rows in the HDF5 file.
void Simulation::record_broken_bonds() {
  if (!sys_->has_bond_events()) return;
  for (const auto& e : sys_->take_bond_events())
    pending_broken_.insert(pending_broken_.end(), {e.time, e.position.x(), e.position.y(), e.position.z(),
                                                   double(e.id_i), double(e.id_j), double(static_cast<int>(e.mode))});
}

void Simulation::write_frame(H5Writer& out) {
  out.append_rows("broken_bonds", {"x [m]", "y [m]", "z [m]", "id_i [-]", "id_j [-]", "mode [1 tension, 2 shear]"},
                  pending_broken_);
  pending_broken_.clear();
  out.write_frame(*sys_);
  for (auto* h : hooks_) h->record(out);
}


void Simulation::report_sizes(std::ostream& log) {  // each factory with a size distribution, once, when it has finished
  size_reported_.resize(factories_.size(), false);
  for (size_t f = 0; f < factories_.size(); ++f)
    if (!size_reported_[f] && factories_[f].finished() && factories_[f].size_report()) {
      log << factories_[f].size_report()->text(factories_[f].spec().name) << std::flush;
      size_reported_[f] = true;
    }
}

RunResult Simulation::run(H5Writer* out, std::ostream& log) {
  start(out, log);
  advance(run_.end_time);
  return finish();
}

void Simulation::start(H5Writer* out, std::ostream& log) {
  if (started_) throw std::logic_error("Simulation::start called twice");
  started_ = true;
  out_ = out, log_ = &log;
  res_ = RunResult();
  const double t_start = sys_->time(), dt = dt_at(t_start);
  sys_->set_dt(dt);
  k_ = 0;
  switch_k_ = -1;
  if (dt != dt_main_ && run_.end_time > run_.settle_until) {
    switch_k_ = std::lround((run_.settle_until - t_start) / dt);
    switch_t_ = t_start + static_cast<double>(switch_k_) * dt;  // where the settling steps end, to round-off
    total_ = switch_k_ + std::lround((run_.end_time - switch_t_) / dt_main_);
  } else {
    total_ = std::lround((run_.end_time - t_start) / dt);
  }
  t0_ = std::chrono::steady_clock::now();
  last_print_ = t0_;
  // A restored run keeps the checkpoint's frame schedule (and its valid forces: prepare() is then
  // a no-op, and before_step() sets the same poses the loop's first call sets again).
  if (!restored_) next_frame_ = sys_->time();
  for (auto* h : hooks_) h->before_step(*sys_);  // poses for the first force evaluation
  sys_->prepare();
  sample(out);
  if (out) {
    write_frame(*out);
    if (!restored_) next_frame_ += run_.frame_interval;
  }
  report_sizes(log);
  ck_.clear();
  for (double t : run_.checkpoint_times)
    if (t > sys_->time() + 0.5 * dt) ck_.push_back(t);
  std::sort(ck_.begin(), ck_.end());
  next_ck_ = 0;
}

// Steps until `until` (at most run.end_time) or until stopped; the loop of one uninterrupted run,
// so that a run advanced in pieces takes exactly the steps, frames and checkpoints of one in one go.
bool Simulation::advance(double until, const ProgressCallback& callback, long callback_every) {
  using clock = std::chrono::steady_clock;
  if (!started_ || finished_) throw std::logic_error("Simulation::advance outside start()..finish()");
  H5Writer* out = out_;
  std::ostream& log = *log_;
  const long stop_at = std::min(total_, k_ + steps_to(until));
  const bool checkpoints = !run_.checkpoint_dir.empty();
  const long total = total_;
  try {
    for (long& k = k_; k < stop_at; ++k) {
      for (auto& f : factories_)
        if (f.spec().type == "pour" && !f.finished()) {
          f.insert(*sys_);
          if (f.finished()) report_sizes(log);
        }
      for (auto* h : hooks_) h->before_step(*sys_);
      sys_->step();
      if (k + 1 == switch_k_) {
        sys_->set_dt(dt_main_);
        log << "time step " << dt_main_ << " s from t = " << sys_->time() << " s (" << run_.settle_dt
            << " s before)" << std::endl;
      }
      const double dt = sys_->settings().dt;
      bool frame_now = false;
      for (auto* h : hooks_) {
        h->after_step(*sys_);
        frame_now |= h->wants_frame();
      }
      record_broken_bonds();
      for (auto& s : sensors_) s->after_step(*sys_);
      sample(out);
      ++res_.steps;
      if (out && run_.frame_interval > 0 && sys_->time() + 1e-12 >= next_frame_ && k + 1 < total) {
        write_frame(*out);
        next_frame_ += run_.frame_interval;
      } else if (out && frame_now && k + 1 < total) {
        write_frame(*out);
      }
      // A checkpoint is a frame (so the results file holds everything up to it: the hooks' rows,
      // broken bonds) plus the state.
      if (checkpoints && next_ck_ < ck_.size() && sys_->time() + 0.5 * dt >= ck_[next_ck_]) {
        if (out) write_frame(*out);
        char name[64];
        std::snprintf(name, sizeof name, "/checkpoint_%.6g.h5", ck_[next_ck_]);
        save(run_.checkpoint_dir + name);
        written_.push_back(run_.checkpoint_dir + name);
        log << "checkpoint at t = " << sys_->time() << " s: " << written_.back() << std::endl;
        ++next_ck_;
      }
      // Every 500 steps: is the contact network still stable at this step (see contact_omega_dt)?
      // The Gershgorin bound can overstate, so this warns and records, it does not stop the run.
      if ((k + 1) % 500 == 0) {
        const double w = sys_->contact_omega_dt();
        if (w > max_omega_dt_) max_omega_dt_ = w, max_omega_t_ = sys_->time();
        const int level = w > 2.0 ? 2 : w > sys_->settings().max_bond_omega_dt ? 1 : 0;
        if (level > warned_stiff_) {
          log << "warning: at t = " << sys_->time() << " s the contacts' omega_max dt = " << w
              << (level == 2 ? " > 2: velocity Verlet is likely unstable (watch for particles gaining speed)"
                             : " (unstable beyond 2)")
              << "; consider time.dt <= " << sys_->settings().dt * 1.5 / w << " s" << std::endl;
          warned_stiff_ = level;
        }
      }
      if (stop_requested().load()) {
        res_.interrupted = true;
        ++k;
        return false;
      }
      if (run_.stop_kinetic_energy > 0 && (k + 1) % 200 == 0 && sys_->time() >= run_.stop_not_before &&
          sys_->particles().size() &&
          sys_->kinetic_energy() < run_.stop_kinetic_energy * double(sys_->particles().size())) {
        res_.at_rest = true;
        log << "at rest at t = " << sys_->time() << " s (kinetic energy per particle below "
            << run_.stop_kinetic_energy << " J)" << std::endl;
        ++k;
        total_ = k;  // the run is over: nothing further to step
        return false;
      }
      // The clock is read only when a callback or a progress line may be due (not every step).
      const bool call_now = callback && callback_every > 0 && (k + 1) % callback_every == 0;
      if (!call_now && run_.progress_interval <= 0) continue;
      const auto now = clock::now();
      const double el = std::chrono::duration<double>(now - t0_).count();
      const double rate = el > 0 ? res_.steps / el : 0;
      if (call_now) {
        const Progress pr{k + 1, total, sys_->time(), sys_->particles().size(), rate,
                          rate > 0 ? (total - k - 1) / rate : 0};
        if (!callback(pr)) {
          res_.interrupted = true;
          ++k;
          return false;
        }
      }
      if (run_.progress_interval > 0) {
        const double since = std::chrono::duration<double>(now - last_print_).count();
        if (since >= run_.progress_interval) {
          char b[256];
          std::snprintf(b, sizeof b, "step %ld/%ld  t = %.4f s  %.0f steps/s  particles %zu  ETA %s", k + 1, total,
                        sys_->time(), rate, sys_->particles().size(), format_duration((total - k - 1) / rate).c_str());
          log << b;
          if (sys_->model().has_bonds()) log << "  bonds " << sys_->bonds().size() << " (" << sys_->bonds().broken() << " broken)";
          log << std::endl;
          last_print_ = now;
        }
      }
    }
  } catch (...) {
    // A run stopped by an error keeps what the hooks gathered since the last frame (the caller
    // closes the file with the reason).
    if (out) for (auto* h : hooks_) h->record(*out);
    throw;
  }
  return k_ < total_;
}

RunResult Simulation::finish() {
  if (!started_ || finished_) throw std::logic_error("Simulation::finish outside start()");
  finished_ = true;
  H5Writer* out = out_;
  RunResult& res = res_;
  res.sim_time = sys_->time();
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  if (k_ < total_ && !res.at_rest) res.interrupted = true;  // finished before run.end_time
  if (out) {
    write_frame(*out);
    // What each factory with a size distribution inserted against its target: /series/psd_NAME.
    for (const auto& f : factories_)
      if (f.size_report() && !f.size_report()->count.empty())
        out->append_rows("psd_" + f.spec().name, SizeReport::columns(), f.size_report()->rows(sys_->time()));
  }
  if (!run_.checkpoint_dir.empty() && run_.checkpoint_end) {
    save(run_.checkpoint_dir + "/checkpoint.h5");
    written_.push_back(run_.checkpoint_dir + "/checkpoint.h5");
  }
  res.summary = summary(res);
  if (out) out->close(res.summary);
  return res;
}

std::string Simulation::summary(const RunResult& r) const {
  std::ostringstream os;
  const System& s = *sys_;
  os << (r.interrupted ? "run INTERRUPTED at" : r.at_rest ? "run at rest (stop_kinetic_energy) at" : "run finished at") << " t = " << r.sim_time << " s after "
     << r.steps << " steps (" << r.wall_time << " s wall, "
     << (r.wall_time > 0 ? r.steps / r.wall_time : 0) << " steps/s, "
     << (r.wall_time > 0 ? r.steps * double(s.particles().size()) / r.wall_time : 0) << " particle-steps/s)\n";
  os << "particles: " << s.particles().size() << " (mass " << s.particles().mass_total() << " kg, lost "
     << s.lost() << ")\n";
  double top = 0;
  for (size_t i = 0; i < s.particles().size(); ++i)
    top = std::max(top, s.particles().x[i].z() + s.particles().r[i]);
  os << "kinetic energy: " << s.kinetic_energy() << " J; coordination number: " << s.coordination_number()
     << "; bed top: " << top << " m\n";
  // The step taken (time.dt = 0 chooses it from the model: docs/physics.md), so a run's record says it.
  os << "time step: " << dt_main_ << " s";
  if (run_.settle_dt > 0) os << " (" << run_.settle_dt << " s until t = " << run_.settle_until << " s)";
  os << "\n";
  os << "neighbour list rebuilds: " << s.rebuilds() << "\n";
  if (max_omega_dt_ > 0)
    os << "largest contact omega_max dt (Gershgorin, every 500 steps): " << max_omega_dt_ << " at t = " << max_omega_t_
       << " s (velocity Verlet is unstable beyond 2)\n";
  if (s.model().has_bonds()) {
    const BondList& b = s.bonds();
    os << "bonds: " << b.formed() << " formed, " << b.size() << " intact, " << b.broken() << " broken ("
       << b.broken_tension() << " in tension, " << b.broken() - b.broken_tension() << " in shear), " << b.lost()
       << " lost with particles\n";
  }
  for (const auto& f : factories_)
    os << "factory " << f.spec().name << " (" << f.spec().type << "): " << f.inserted() << " particles, "
       << f.inserted_mass() << " kg" << (f.failed() ? ", " + std::to_string(f.failed()) + " not placed" : "") << "\n";
  for (const auto& f : factories_)
    if (f.size_report() && !f.size_report()->count.empty()) {
      os << f.size_report()->text(f.spec().name);
      for (const auto& n : f.spec().radius.psd->notes()) os << "  note: " << n << "\n";
    }
  for (size_t k = 0; k < sensors_.size(); ++k) {
    os << "sensor " << sensors_[k]->spec().name << " (" << sensors_[k]->spec().type << "):";
    const auto cols = sensors_[k]->columns();
    for (size_t c = 0; c < last_[k].size(); ++c) os << (c ? "," : "") << " " << cols[c] << " = " << last_[k][c];
    os << "\n";
  }
  for (const auto* h : hooks_) os << h->summary();
  for (const auto& c : written_) os << "checkpoint: " << c << "\n";
  return os.str();
}

}  // namespace dibble::dem
