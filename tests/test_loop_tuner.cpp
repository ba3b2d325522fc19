// The loop tuner (dem/loop_tuner.h) keeps the cheaper of two ways and leaves a way only for one
// clearly cheaper. (That the pair loop's two ways give the same bits, so that the tuner's choice
// never changes a result: test_mesh_bed.cpp, PairLoop.)
#include <gtest/gtest.h>

#include "loop_tuner.h"

using namespace dibble;

namespace {
// Runs `calls` calls of a tuner on synthetic costs per unit of work; returns the way it holds.
int settle_on(double cost0, double cost1, long calls) {
  dem::LoopTuner t(0, 64, 4);
  for (long c = 0; c < calls; ++c) {
    const int way = t.next();
    t.record(way, way == 0 ? cost0 : cost1);
  }
  return t.way();
}
}  // namespace

TEST(LoopTuner, KeepsTheCheaperWayAndIgnoresSmallDifferences) {
  EXPECT_EQ(settle_on(1.0, 0.5, 8), 1);    // the other way measured once (4 + 4 calls): switched
  EXPECT_EQ(settle_on(1.0, 0.5, 7), 0);    // not before both windows are measured
  EXPECT_EQ(settle_on(0.5, 1.0, 640), 0);  // the cheaper one from the start stays
  EXPECT_EQ(settle_on(1.0, 0.99, 640), 0); // 1 % cheaper: within the 2 % margin, not taken
  EXPECT_EQ(settle_on(1.0, 0.97, 640), 1); // 3 % cheaper: taken
  // A way that becomes the dearer later is left at the next measurement.
  dem::LoopTuner t(0, 64, 4);
  for (long c = 0; c < 200; ++c) {
    const int way = t.next();
    const double c1 = c < 64 ? 0.5 : 2.0;
    t.record(way, way == 0 ? 1.0 : c1);
  }
  EXPECT_EQ(t.way(), 0);
  t.fix(1);
  EXPECT_EQ(t.next(), 1);
}
