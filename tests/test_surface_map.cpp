// The planting-hole measure (dem/surface_map.h): a rectangular pit dug into a lattice bed has the
// depth, length and width it was dug with.
#include <gtest/gtest.h>

#include "surface_map.h"

using namespace dibble;
using namespace dibble::dem;

TEST(SurfaceMap, HoleOfADugPit) {
  Particles bed, dug;
  const double r = 0.001, s = 0.002;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 30; ++j)
      for (int k = 0; k < 20; ++k) {
        const Vec3 x(-0.05 + s * i + r, -0.03 + s * j + r, s * k + r);
        bed.add(x, Vec3::Zero(), r, 0, 1000);
        // The pit: x in [-0.01, 0.014), y in [-0.006, 0.006), the top 10 layers removed.
        const bool pit = x.x() > -0.01 && x.x() < 0.014 && x.y() > -0.006 && x.y() < 0.006 && k >= 10;
        if (!pit) dug.add(x, Vec3::Zero(), r, 0, 1000);
      }
  const Vec3 lo(-0.05, -0.03, 0), hi(0.05, 0.03, 0.1);
  const auto a = SurfaceMap::of(bed, lo, hi, 0.004), b = SurfaceMap::of(dug, lo, hi, 0.004);
  const HoleGeometry g = hole_between(a, b, 2 * r);
  EXPECT_NEAR(g.depth, 10 * s, 1e-12);
  EXPECT_NEAR(g.length, 0.024, 1e-12);
  EXPECT_NEAR(g.width, 0.012, 1e-12);
  EXPECT_EQ(g.columns, 6 * 3);
}
