// Hertz normal force vs overlap, and the Chung & Ooi (2011, Granular Matter 13:643) elastic normal
// impact tests 1 (two identical spheres) and 2 (sphere on a rigid plane) against Hertz theory.
#include <gtest/gtest.h>

#include "helpers.h"

using namespace dibble;
using namespace dibble::testing;

TEST(Hertz, ForceVersusOverlap) {
  const auto m = material("glass", 4.8e10, 0.2, 2800);
  auto sys = make_system(m, hm(), {{"restitution", 1.0}, {"friction", 0.0}}, 1e-7);
  const double r = 0.01;
  sys->particles().add(Vec3(0, 0, 0), Vec3::Zero(), r, 0, m.density);
  sys->particles().add(Vec3(0, 0, 2 * r), Vec3::Zero(), r, 0, m.density);
  const double e_eff = m.youngs_modulus / (2 * (1 - m.poisson * m.poisson));
  for (double delta : {1e-7, 1e-6, 1e-5, 1e-4}) {
    sys->particles().x[1] = Vec3(0, 0, 2 * r - delta);
    sys->invalidate();
    sys->compute_forces();
    const double f = sys->particles().f[1].z();
    EXPECT_NEAR(f / hertz_force(r / 2, e_eff, delta), 1.0, 1e-9) << "delta " << delta;
    EXPECT_NEAR(sys->particles().f[0].z(), -f, 1e-12 * f);
  }
}

namespace {
struct ImpactResult {
  double duration, max_overlap, max_force;
};

// Runs an elastic normal impact: two spheres approaching at +-v/2 each, or one sphere at v on a wall.
ImpactResult normal_impact(const models::Material& m, double r, double v, bool wall, double dt) {
  auto sys = make_system(m, hm(), {{"restitution", 1.0}, {"friction", 0.0}}, dt);
  if (wall) {
    sys->walls().push_back(floor_wall());
    sys->particles().add(Vec3(0, 0, r + 1e-9), Vec3(0, 0, -v), r, 0, m.density);
  } else {
    sys->particles().add(Vec3(0, 0, -r - 1e-9), Vec3(0, 0, v / 2), r, 0, m.density);
    sys->particles().add(Vec3(0, 0, r + 1e-9), Vec3(0, 0, -v / 2), r, 0, m.density);
  }
  ImpactResult res{0, 0, 0};
  double t_start = -1, t_end = -1;
  for (int k = 0; k < 1000000 && t_end < 0; ++k) {
    sys->step();
    const auto& p = sys->particles();
    const double delta = wall ? r - p.x[0].z() : 2 * r - (p.x[1].z() - p.x[0].z());
    if (delta > 0 && t_start < 0) t_start = sys->time() - dt;
    if (delta <= 0 && t_start >= 0) t_end = sys->time();
    res.max_overlap = std::max(res.max_overlap, delta);
    res.max_force = std::max(res.max_force, std::fabs(p.f[0].z()));
  }
  res.duration = t_end - t_start;
  return res;
}
}  // namespace

// Test 1: glass spheres R = 0.01 m colliding at 10 m/s relative (Chung & Ooi 2011, table 1 materials).
TEST(ChungOoi, Test1_TwoIdenticalSpheres) {
  for (const auto& m : {material("glass", 4.8e10, 0.20, 2800), material("limestone", 2.0e10, 0.25, 2500)}) {
    const double r = 0.010, v = 10.0;
    const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
    const double m_eff = mass / 2, r_eff = r / 2, e_eff = m.youngs_modulus / (2 * (1 - m.poisson * m.poisson));
    const double tc = 2.868 * std::pow(m_eff * m_eff / (r_eff * e_eff * e_eff * v), 0.2);
    const double dmax = hertz_max_overlap(m_eff, r_eff, e_eff, v);
    const auto res = normal_impact(m, r, v, false, tc / 2000);
    EXPECT_NEAR(res.duration / tc, 1.0, 2e-3) << m.name;
    EXPECT_NEAR(res.max_overlap / dmax, 1.0, 1e-3) << m.name;
    EXPECT_NEAR(res.max_force / hertz_force(r_eff, e_eff, dmax), 1.0, 2e-3) << m.name;
  }
}

// Test 2: aluminium oxide and cast iron spheres R = 0.1 m on a rigid plane at 0.2 m/s.
TEST(ChungOoi, Test2_SphereOnRigidPlane) {
  for (const auto& m : {material("Al oxide", 3.8e11, 0.23, 4000), material("cast iron", 1.0e11, 0.25, 7000)}) {
    const double r = 0.1, v = 0.2;
    const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
    const double e_eff = m.youngs_modulus / (1 - m.poisson * m.poisson);
    const double tc = 2.868 * std::pow(mass * mass / (r * e_eff * e_eff * v), 0.2);
    const double dmax = hertz_max_overlap(mass, r, e_eff, v);
    const auto res = normal_impact(m, r, v, true, tc / 2000);
    EXPECT_NEAR(res.duration / tc, 1.0, 2e-3) << m.name;
    EXPECT_NEAR(res.max_overlap / dmax, 1.0, 1e-3) << m.name;
    EXPECT_NEAR(res.max_force / hertz_force(r, e_eff, dmax), 1.0, 2e-3) << m.name;
  }
}
