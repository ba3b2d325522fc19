// Solver-level properties: bitwise determinism for a given thread count, contact history surviving
// neighbour rebuilds and spatial re-sorting, and 1 vs 2 threads agreeing to roundoff.
#include <gtest/gtest.h>

#include <cstring>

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

// Forcing a rebuild (and re-sort) every step must give the same trajectory as rebuilding only when
// the skin is used up: the tangential and rolling springs are carried over by particle ids. Without
// the carry-over the springs would reset at every rebuild and the runs would differ at O(1e-6 m).
TEST(Solver, ContactHistorySurvivesRebuildsAndResorting) {
  auto a = bed(1), b = bed(1);
  for (int k = 0; k < 600; ++k) {
    a->system().step();
    b->system().invalidate();
    b->system().step();
  }
  EXPECT_GT(b->system().rebuilds(), 10 * a->system().rebuilds());
  const auto sa = state(a->system()), sb = state(b->system());
  ASSERT_EQ(sa.size(), sb.size());
  double worst = 0;
  for (size_t i = 0; i < sa.size(); ++i) worst = std::max(worst, (sa[i].second - sb[i].second).norm());
  EXPECT_LT(worst, 1e-10);  // summation order differs; no spring lost
  // There are sticking contacts whose springs matter.
  EXPECT_GT(a->system().neighbors().touching(), 5000u);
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
