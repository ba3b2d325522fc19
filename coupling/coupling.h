#pragma once
// Mechanism-DEM co-simulation (the only module that knows both sides).
//
// Staggered explicit scheme, one coupling interval Delta = N DEM steps at a time:
//   1. the mechanism applies the soil loads of the previous interval and steps once by Delta;
//   2. the DEM sub-cycles N steps; before each, every coupled mesh body gets its pose and velocity
//      interpolated between the mechanism's states at the interval's ends (position and velocity
//      linear, orientation slerp), at the time of that step's force evaluation;
//   3. each body's force and torque are averaged over the N steps (or the last step's values, when
//      `instantaneous`) and converted to a torque about the body's centre of mass.
// The loads therefore act on the mechanism one interval late; results converge as Delta shrinks
// (tests compare N = 1, 5, 20). Before `start_time` the bodies stay at the mechanism's initial pose,
// and, unless `idle_contacts`, take no contacts: the soil fills and settles as if the planter were
// not there (a soil bin is prepared before the planter runs into it; until 2026-12-24 the bodies
// took contacts from t = 0, and soil the fill rained onto the idle cup rested on it and was taken
// for the free surface). A particle overlapping a body when it switches on is counted and reported.
#include <memory>
#include <string>
#include <vector>

#include "driver.h"
#include "observer.h"
#include "simulation.h"

namespace dibble::coupling {

// The events a coupled run records (/series/events, by code k + 1 of kind k; the column header
// names them): a cup's lowest point and maximum opening (the mechanism's), and the entry and exit
// of cup 0's tip through the free surface before planting.
const std::vector<std::string>& event_kinds();

struct CouplingSettings {
  int substeps = 10;          // N DEM steps per mechanism step
  double start_time = 0;      // DEM time at which the mechanism starts moving [s]
  bool instantaneous = false; // pass the last step's loads instead of the interval average
  double record_interval = 0.005;  // mechanism rows written every ... [s]
  bool idle_contacts = false; // the bodies take contacts before start_time too (coupling.idle_planter = "present")
};

class Coupling : public dem::StepHook {
 public:
  // Adds one External mesh body per driver body to the system (call before the first step).
  Coupling(dem::System& sys, Driver& driver, CouplingSettings s);

  void before_step(dem::System& sys) override;
  void after_step(dem::System& sys) override;
  void record(dem::H5Writer& out) override;
  std::string summary() const override;
  bool wants_frame() override;
  // Checkpoints: the interval in progress, the mechanism's state, the impulse sums, events and the
  // observers' state. Before start_time nothing is stored but that it has not started (a
  // what-if run may then change the mechanism); after, load() needs the same mechanism.
  std::string state_key() const override { return "coupling"; }
  void save(dem::StateArchive& a, const std::string& key) const override;
  std::vector<std::string> load(const dem::StateArchive& a, const std::string& key) override;

  // Observers (observer.h) are called in the order they were added.
  void add_observer(std::unique_ptr<CouplingObserver> o) { observers_.push_back(std::move(o)); }

  const CouplingSettings& settings() const { return s_; }
  // Impulse the DEM has given each body so far, and the impulse passed to the mechanism [N s].
  const std::vector<Vec3>& dem_impulse() const { return dem_impulse_; }
  const std::vector<Vec3>& applied_impulse() const { return applied_impulse_; }
  const std::vector<dem::BodyLoad>& interval_loads() const { return avg_; }  // last completed interval
  // Particles that overlapped a body's surface when the bodies switched on at start_time (-1: not
  // switched on in this run; always -1 with idle_contacts).
  long overlapping_at_start() const { return overlapping_at_start_; }
  size_t body_index(int driver_body) const { return first_ + driver_body; }  // in sys.mesh_bodies()

 private:
  void start_interval(dem::System& sys);
  static int event_code(const std::string& name);  // as in /series/events
  BodyState interpolate(int b, double s) const;
  void set_contacts(dem::System& sys, bool on);  // switches the bodies' contacts; counts overlaps when on

  Driver& d_;
  CouplingSettings s_;
  size_t first_ = 0;     // first coupled body in the system's mesh bodies
  int nb_ = 0;
  double dt_ = 0;
  int k_ = 0;            // DEM steps done in the current interval (N = none started yet)
  bool started_ = false;
  bool first_call_ = true;  // the call before prepare(): the pose at time()
  std::vector<BodyState> s0_, s1_;
  std::vector<Vec3> com_off_;        // COM - reference point, body frame
  std::vector<dem::BodyLoad> sum_, last_, avg_;
  std::vector<Vec3> dem_impulse_, applied_impulse_;
  std::vector<double> rows_;         // buffered mechanism rows (time first)
  dem::System* sys_ = nullptr;
  double mech_start_ = 0;            // DEM time at which the mechanism's clock started
  std::vector<std::pair<std::string, double>> pending_events_;  // (name, DEM time)
  std::vector<std::string> event_notes_;
  std::vector<double> event_rows_;
  bool frame_ = false;
  double next_record_ = 0;
  long intervals_ = 0;
  long overlapping_at_start_ = -1;
  std::vector<std::unique_ptr<CouplingObserver>> observers_;
};

}  // namespace dibble::coupling
