// Solver-level properties: bitwise determinism for a given thread count, contact history surviving
// neighbour rebuilds and spatial re-sorting, and 1 vs 2 threads agreeing to roundoff.
#include <gtest/gtest.h>

#include <cstring>
#include <map>

#include "scenario.h"

using namespace dibble;

namespace {
// The settled-bed benchmark case, shortened.
std::unique_ptr<dem::Simulation> bed(int threads) {
  app::Scenario sc = app::load_scenario("builtin:bench_bed");
  return app::build_simulation(sc, threads);
}

std::vector<std::pair<int64_t, Vec3>> state(const dem::System& s) {
  std::vector<std::pair<int64_t, Vec3>> v;
  for (size_t i = 0; i < s.particles().size(); ++i) v.push_back({s.particles().id[i], s.particles().x[i]});
  std::sort(v.begin(), v.end(), [](auto& a, auto& b) { return a.first < b.first; });
  return v;
}
}  // namespace

TEST(Solver, TwoRunsAreBitwiseIdentical) {
  for (int threads : {1, 2}) {
    auto a = bed(threads), b = bed(threads);
    for (int k = 0; k < 600; ++k) a->system().step(), b->system().step();
    const auto& pa = a->system().particles();
    const auto& pb = b->system().particles();
    ASSERT_EQ(pa.size(), pb.size());
    EXPECT_EQ(0, std::memcmp(pa.x.data(), pb.x.data(), pa.size() * sizeof(Vec3))) << threads << " threads";
    EXPECT_EQ(0, std::memcmp(pa.w.data(), pb.w.data(), pa.size() * sizeof(Vec3))) << threads << " threads";
    EXPECT_GT(a->system().rebuilds(), 1);
  }
}

// A random fill of seed soil collapsing onto a tilted floor: many sliding and rolling contacts.
const char* kHeap = R"(
[library]
materials = "builtin:seed"
[time]
impact_speed = 0.5
# The domain reaches well past the heap: a particle leaving it is removed at the next rebuild, and
# a forced rebuild would remove it sooner (from among its neighbours' contacts) than the other run.
[domain]
min = [-0.03, -0.03, -0.03]
max = [0.03, 0.03, 0.05]
[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.2, 0.0, 1.0]
material = "steel"
[[walls]]
name = "x+"
point = [0.01, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
material = "steel"
[[factories]]
type = "fill"
material = "soil"
region_min = [-0.01, -0.01, 0.003]
region_max = [0.01, 0.01, 0.03]
radius_min = 0.0009
radius_max = 0.0011
count = 1200
seed = 7
# EPSD rolling springs (history) instead of CDT: CDT's sign function amplifies roundoff, which
# would hide what this test looks for.
[[pairs]]
materials = ["soil", "soil"]
rolling = "epsd"
restitution = 0.45
friction = 0.4
rolling_friction = 0.3
[[pairs]]
materials = ["soil", "steel"]
rolling = "epsd"
restitution = 0.35
friction = 0.85
rolling_friction = 0.13
)";

// Forcing a rebuild (and re-sort) every step must give the same trajectory as rebuilding only when
// the skin is used up: the tangential and rolling springs are carried over by particle ids. Without
// the carry-over the springs reset at every rebuild and the trajectories part at ~1e-6 m.
TEST(Solver, ContactHistorySurvivesRebuildsAndResorting) {
  app::Scenario sc = app::load_scenario_text(kHeap, "heap");
  auto a = app::build_simulation(sc, 1), b = app::build_simulation(sc, 1);
  for (int k = 0; k < 4000; ++k) a->system().step(), b->system().step();
  const long rebuilds_before = b->system().rebuilds();
  // A granular flow is chaotic (roundoff grows ~10x per few collisions), so compare the contact
  // forces over a few steps, before any growth.
  double worst = 0, scale = 0;
  for (int k = 0; k < 5; ++k) {
    a->system().step();
    b->system().invalidate();
    b->system().step();
    const auto& pa = a->system().particles();
    const auto& pb = b->system().particles();
    std::map<int64_t, size_t> slot;
    for (size_t i = 0; i < pa.size(); ++i) slot[pa.id[i]] = i;
    for (size_t i = 0; i < pb.size(); ++i) {
      const size_t j = slot.at(pb.id[i]);
      worst = std::max(worst, (pa.f[j] - pb.f[i]).norm() + (pa.t[j] - pb.t[i]).norm() / pa.r[j]);
      scale = std::max(scale, pa.f[j].norm());
    }
  }
  EXPECT_EQ(b->system().rebuilds() - rebuilds_before, 5);
  EXPECT_EQ(a->system().lost(), b->system().lost());  // the same particles compared
  EXPECT_LT(worst / scale, 1e-9);  // summation order differs; no spring lost
  EXPECT_GT(a->system().neighbors().touching(), 400u);  // springs loaded
}

TEST(Solver, ThreadCountChangesOnlyRoundoff) {
  auto a = bed(1), b = bed(2);
  for (int k = 0; k < 600; ++k) a->system().step(), b->system().step();
  const auto sa = state(a->system()), sb = state(b->system());
  ASSERT_EQ(sa.size(), sb.size());
  double worst = 0;
  for (size_t i = 0; i < sa.size(); ++i) worst = std::max(worst, (sa[i].second - sb[i].second).norm());
  EXPECT_LT(worst, 1e-10);
}
