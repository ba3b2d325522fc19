// The time-step schedule (time.settle_dt until time.settle_until, then time.dt; dem/simulation.cpp,
// Simulation::dt_at): the steps it takes, the exactness velocity Verlet keeps across the change,
// and checkpoints taken while settling.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <sstream>

#include "cli_helpers.h"
#include "scenario.h"
#include "small_planting.h"

using namespace dibble;

namespace {

// One 30 mm sphere falling freely (no walls): Rayleigh time 3.4 ms, so 0.8 ms and 0.2 ms are both
// safe steps.
const char* kFall = R"([run]
end_time = 0.3
frame_interval = 0.0
progress_interval = 0.0
[library]
materials = "builtin:seed"
[time]
dt = 2.0e-4
settle_dt = 8.0e-4
settle_until = 0.1
[domain]
min = [-0.1, -0.1, -1.0]
max = [0.1, 0.1, 0.1]
[[factories]]
type = "fill"
material = "soil"
region_min = [-0.04, -0.04, -0.04]
region_max = [0.04, 0.04, 0.04]
radius = 0.03
count = 1
seed = 1
)";

}  // namespace

// Velocity Verlet is exact for a constant force whatever the step (x + v dt - g dt^2 / 2 and
// v - g dt are the parabola's own values), so a free fall across the step change must land on
// z0 - g t^2 / 2 and -g t to round-off, after 125 steps of 0.8 ms and 1,000 of 0.2 ms.
TEST(SettleStep, FreeFallStaysExactAcrossTheStepChange) {
  auto sim = app::build_simulation(app::load_scenario_text(kFall, "fall.toml"), 1);
  const double z0 = sim->system().particles().x[0].z();
  std::ostringstream log;
  const dem::RunResult r = sim->run(nullptr, log);
  EXPECT_EQ(r.steps, 125 + 1000) << log.str();
  EXPECT_NE(log.str().find("time step 0.0002 s from t = 0.1 s (0.0008 s before)"), std::string::npos) << log.str();
  const double t = sim->system().time(), g = 9.81;
  EXPECT_NEAR(t, 0.3, 1e-12);
  const auto& p = sim->system().particles();
  EXPECT_NEAR(p.v[0].z(), -g * t, 1e-12);
  EXPECT_NEAR(p.x[0].z(), z0 - 0.5 * g * t * t, 1e-12);
  EXPECT_EQ(sim->system().settings().dt, 2.0e-4);  // the solver's dt after the change
  // The run's record (its summary, stored in results.h5) says both steps.
  EXPECT_NE(r.summary.find("time step: 0.0002 s (0.0008 s until t = 0.1 s)"), std::string::npos) << r.summary;
}

// A checkpoint taken while the larger step runs (the pour still pouring, before bonds and planter)
// continues with that step, changes at settle_until and repeats the uninterrupted run bit for bit.
TEST(SettleStep, ContinuationFromASettlingCheckpointRepeatsTheRunBitwise) {
  const std::string dir = fresh_dir("dibble_settle_step");
  std::ofstream(dir + "/case.toml") << kSmallPlanting;
  const std::string sets = " --set time.dt=2.4e-5 --set time.settle_dt=9.6e-5 --set time.settle_until=0.0199"
                           " --set run.checkpoint_at=0.01 --threads 2";
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml" + sets + " --out " + dir + "/a"), 0) << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("time step 2.4e-05 s from t = 0.019872 s (9.6e-05 s before)"),
            std::string::npos)
      << read_text(dir + "/log.txt");
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml" + sets + " --from " + dir + "/a/checkpoint_0.01.h5 --out " + dir + "/b"),
            0)
      << read_text(dir + "/log.txt");
  const std::string log = read_text(dir + "/log.txt");
  EXPECT_EQ(log.find("time step changed"), std::string::npos) << log;  // the checkpoint's step is the schedule's
  const std::string a = dir + "/a/checkpoint.h5", b = dir + "/b/checkpoint.h5";
  for (const char* key : {"dem/particles/x", "dem/particles/v", "dem/particles/w", "dem/neighbors/hist",
                          "dem/bonds/state", "dem/clock", "hooks/coupling/mechanism", "run/sensors/flow/last"}) {
    const auto x = file_dataset(a, key), y = file_dataset(b, key);
    ASSERT_FALSE(x.empty()) << key;
    EXPECT_EQ(x, y) << key;  // bit for bit
  }
  // 207 steps of 9.6e-5 s (to t = 0.019872 s, the bonds form at 0.02 s), then 0.060128 s at 2.4e-5 s
  // (2,505 steps).
  const auto clock = file_dataset(a, "dem/clock");
  EXPECT_NEAR(clock.at(0), 0.019872 + 2505 * 2.4e-5, 1e-12);
  EXPECT_EQ(clock.at(3), 2.4e-5);
  EXPECT_EQ(file_dataset(dir + "/a/checkpoint_0.01.h5", "dem/clock").at(3), 9.6e-5);
}
