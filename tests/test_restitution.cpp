// Normal restitution measured vs the input value (EDEM Hertz damping), particle-particle and
// particle-wall, e = 0.15, 0.35, 0.45, 0.75, within 2 %.
#include <gtest/gtest.h>

#include "helpers.h"

using namespace dibble;
using namespace dibble::testing;

namespace {
double measured_restitution(double e, bool wall) {
  const auto m = material("soil", 2.84e6, 0.42, 1452);
  const double r = 1e-3, v = 0.5;
  auto sys = make_system(m, hm(), {{"restitution", e}, {"friction", 0.0}}, 2e-7);
  if (wall) {
    sys->walls().push_back(floor_wall());
    sys->particles().add(Vec3(0, 0, r + 1e-8), Vec3(0, 0, -v), r, 0, m.density);
  } else {
    sys->particles().add(Vec3(0, 0, -r - 1e-8), Vec3(0, 0, v / 2), r, 0, m.density);
    sys->particles().add(Vec3(0, 0, r + 1e-8), Vec3(0, 0, -v / 2), r, 0, m.density);
  }
  for (int k = 0; k < 20000; ++k) sys->step();  // contact lasts ~1.5e-4 s = 750 steps
  const auto& p = sys->particles();
  return wall ? p.v[0].z() / v : (p.v[1].z() - p.v[0].z()) / v;
}
}  // namespace

class Restitution : public ::testing::TestWithParam<double> {};

TEST_P(Restitution, ParticleParticle) {
  const double e = GetParam();
  EXPECT_NEAR(measured_restitution(e, false), e, 0.02 * e);
}
TEST_P(Restitution, ParticleWall) {
  const double e = GetParam();
  EXPECT_NEAR(measured_restitution(e, true), e, 0.02 * e);
}
INSTANTIATE_TEST_SUITE_P(EdemValues, Restitution, ::testing::Values(0.15, 0.35, 0.45, 0.75));
