#pragma once
// A run: the solver plus factories, sensors, frame output and progress reporting.
#include <atomic>
#include <chrono>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "factories.h"
#include "h5_writer.h"
#include "sensors.h"
#include "system.h"

namespace dibble::dem {

struct RunSettings {
  double end_time = 1.0;        // [s]
  double frame_interval = 0.1;  // particle frames every ... [s]; 0 = first and last only
  double progress_interval = 2; // wall-clock seconds between progress lines; 0 = silent
  std::vector<double> checkpoint_times;  // write a checkpoint at these times [s] ...
  bool checkpoint_end = true;            // ... and at the end (also when interrupted)
  std::string checkpoint_dir;            // where (empty: no checkpoints); files checkpoint_<t>.h5, checkpoint.h5
  double stop_kinetic_energy = 0;        // end early once the kinetic energy per particle is below [J] ...
  double stop_not_before = 0;            // ... after this time [s]
  // A larger step before settle_until [s] (filling and settling, before bonds and tools act; the
  // solver's own dt from then on); 0 = one step throughout. See Simulation::dt_at.
  double settle_dt = 0, settle_until = 0;
};

struct RunResult {
  long steps = 0;
  double sim_time = 0, wall_time = 0;
  bool interrupted = false;
  bool at_rest = false;  // ended early by stop_kinetic_energy
  std::string summary;  // multi-line, printed and stored in the results file
};

// Set by the CLI's SIGINT handler; the run finishes the current step, writes a frame and closes.
std::atomic<bool>& stop_requested();

// The scenario text a checkpoint file was written with (throws naming the file if unreadable).
std::string checkpoint_scenario(const std::string& path);

// Something that acts around every DEM step (coupling/ drives mesh bodies this way; dem/ knows
// nothing of what is behind it).
class StepHook {
 public:
  virtual ~StepHook() = default;
  virtual void before_step(System&) {}  // e.g. set External bodies' poses for the coming step
  virtual void after_step(System&) {}   // e.g. collect the bodies' loads
  virtual void record(H5Writer&) {}     // write what it gathered (called with every frame and at the end)
  virtual std::string summary() const { return ""; }
  virtual bool wants_frame() { return false; }  // asks for a particle frame now (once per request)
  // Checkpoints: a hook with state stores it under its key (empty: nothing to store).
  virtual std::string state_key() const { return ""; }
  virtual void save(StateArchive&, const std::string& /*key*/) const {}
  // Returns notes on what was not carried over.
  virtual std::vector<std::string> load(const StateArchive&, const std::string& /*key*/) { return {}; }
};

// Where a run stands, for a progress callback (the Python module's `progress=`).
struct Progress {
  long step = 0, total = 0;      // steps taken of this run's steps
  double time = 0;               // simulated time [s]
  size_t particles = 0;
  double steps_per_second = 0, eta_seconds = 0;
};
// Returns false to stop the run (it then ends as interrupted: frame, checkpoint, summary).
using ProgressCallback = std::function<bool(const Progress&)>;

class Simulation {
 public:
  Simulation(std::unique_ptr<System> sys, std::vector<FactorySpec> factories, std::vector<SensorSpec> sensors,
             RunSettings run);
  System& system() { return *sys_; }
  // Runs the instant factories (lattice, fill) and the first pour insertion.
  void setup();
  RunResult run(H5Writer* out, std::ostream& log);  // start(), advance(run.end_time), finish()
  // The same run in pieces (the Python module's run(until=t)): start() once, advance() as often as
  // wanted (returns false when the run is over or stopped), finish() once. Between advance() calls
  // a caller may set External bodies' poses or read particles; the steps, frames and checkpoints
  // are those of one uninterrupted run.
  void start(H5Writer* out, std::ostream& log);
  bool advance(double until, const ProgressCallback& callback = {}, long callback_every = 0);
  RunResult finish();
  bool started() const { return started_; }
  bool finished() const { return finished_; }
  double end_time() const { return run_.end_time; }
  const std::vector<std::unique_ptr<Sensor>>& sensors() const { return sensors_; }
  void add_hook(StepHook* h) { hooks_.push_back(h); }  // not owned ...
  void keep(std::shared_ptr<void> owner) { kept_.push_back(std::move(owner)); }  // ... unless kept here
  const std::vector<Factory>& factories() const { return factories_; }
  // Checkpoints (checkpoint_run.cpp): the system, factories, sensors, frame schedule and every
  // hook with state. restore() replaces setup(): the run continues from the checkpoint's time.
  // Sensors and factories are matched by name; ones the checkpoint lacks start fresh (noted).
  void save(const std::string& path) const;
  std::vector<std::string> restore(const std::string& path);
  const std::vector<std::string>& checkpoints_written() const { return written_; }
  // Last sampled row of each sensor, for the summary.
  const std::vector<std::vector<double>>& last_rows() const { return last_; }

 private:
  void sample(H5Writer* out);
  void report_sizes(std::ostream& log);
  void record_broken_bonds();
  void write_frame(H5Writer& out);  // pending broken bonds, then the particle frame
  std::string summary(const RunResult& r) const;
  double dt_at(double t) const;      // the step the schedule takes at time t
  long steps_to(double until) const; // steps from now to min(until, run.end_time)

  std::unique_ptr<System> sys_;
  std::vector<Factory> factories_;
  std::vector<std::unique_ptr<Sensor>> sensors_;
  std::vector<std::vector<double>> last_;
  RunSettings run_;
  std::vector<double> pending_broken_;  // broken-bond rows not yet written
  std::vector<StepHook*> hooks_;
  int warned_stiff_ = 0;                 // 1: above the limit, 2: above 2
  double max_omega_dt_ = 0, max_omega_t_ = 0;
  std::vector<std::shared_ptr<void>> kept_;
  double next_frame_ = 0;
  bool restored_ = false;
  std::vector<std::string> written_;
  std::string scenario_text_;  // stored with checkpoints (what made them)
  // The run in progress (start() .. finish()).
  bool started_ = false, finished_ = false;
  H5Writer* out_ = nullptr;
  std::ostream* log_ = nullptr;
  RunResult res_;
  long total_ = 0, k_ = 0;
  double dt_main_ = 0;  // the solver's dt (after settle_until)
  long switch_k_ = -1;  // the step after which dt_main_ takes over (-1: no change in this run) ...
  double switch_t_ = 0; // ... at about this time [s]
  std::chrono::steady_clock::time_point t0_, last_print_;
  std::vector<double> ck_;
  size_t next_ck_ = 0;
  std::vector<bool> size_reported_;
 public:
  void set_scenario_text(std::string t) { scenario_text_ = std::move(t); }
  void set_run_settings(RunSettings r) { run_ = std::move(r); }
};

}  // namespace dibble::dem
