// Single-particle motion against closed-form mechanics: sliding with Coulomb friction, CDT rolling
// friction stopping distance, and energy conservation of an elastic frictionless bouncing sphere.
#include <gtest/gtest.h>

#include "helpers.h"

using namespace dibble;
using namespace dibble::testing;

namespace {
const double g = 9.81;

// Static Hertz overlap under weight m g on a plane: m g = 4/3 E* sqrt(R) d^1.5.
double resting_overlap(double mass, double r, double e_eff) {
  return std::pow(3.0 * mass * g / (4.0 * e_eff * std::sqrt(r)), 2.0 / 3.0);
}
}  // namespace

// A sphere launched without spin slides, decelerating at mu g, until its contact point sticks at
// v = 5/7 v0 after t* = 2 v0 / (7 mu g), then rolls on (rigid-body mechanics, e.g. Brilliantov &
// Poeschel 2004, sect. 3).
TEST(Motion, SlidingDeceleratesAtMuGUntilRolling) {
  const auto m = material("stone", 1e8, 0.3, 2500);
  const double r = 0.005, mu = 0.3, v0 = 1.0;
  auto sys = make_system(m, hm(), {{"restitution", 0.5}, {"friction", mu}}, 2e-6, Vec3(0, 0, -g));
  sys->walls().push_back(floor_wall());
  const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_eff = m.youngs_modulus / (1 - m.poisson * m.poisson);
  sys->particles().add(Vec3(0, 0, r - resting_overlap(mass, r, e_eff)), Vec3(v0, 0, 0), r, 0, m.density);
  const double t_roll = 2 * v0 / (7 * mu * g);
  while (sys->time() < 0.5 * t_roll) sys->step();
  EXPECT_NEAR(sys->particles().v[0].x(), v0 - mu * g * sys->time(), 5e-3 * v0);
  while (sys->time() < 1.5 * t_roll) sys->step();
  EXPECT_NEAR(sys->particles().v[0].x(), 5.0 / 7.0 * v0, 5e-3 * v0);
  EXPECT_NEAR(sys->particles().w[0].y() * r, 5.0 / 7.0 * v0, 5e-3 * v0);
}

// Rolling friction type A (CDT) on a plane: M = mu_r R m g decelerates a rolling sphere at
// a = M / (R (m + I/R^2)) = 5/7 mu_r g, so it stops after s = v0^2 / (2 a) = 7 v0^2 / (10 mu_r g).
TEST(Motion, CdtStopsRollingSphereAtAnalyticalDistance) {
  const auto m = material("stone", 1e8, 0.3, 2500);
  const double r = 0.005, mu_r = 0.05, v0 = 0.2;
  auto sys = make_system(m, hm("cdt"), {{"restitution", 0.5}, {"friction", 0.5}, {"rolling_friction", mu_r}}, 2e-6,
                         Vec3(0, 0, -g));
  sys->walls().push_back(floor_wall());
  const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_eff = m.youngs_modulus / (1 - m.poisson * m.poisson);
  sys->particles().add(Vec3(0, 0, r - resting_overlap(mass, r, e_eff)), Vec3(v0, 0, 0), r, 0, m.density);
  sys->particles().w[0] = Vec3(0, v0 / r, 0);
  const double s_expect = 7 * v0 * v0 / (10 * mu_r * g), t_expect = v0 / (5.0 / 7.0 * mu_r * g);
  while (sys->particles().v[0].x() > 0 && sys->time() < 2 * t_expect) sys->step();
  EXPECT_NEAR(sys->particles().x[0].x(), s_expect, 0.01 * s_expect);
  EXPECT_NEAR(sys->time(), t_expect, 0.01 * t_expect);
  // and it stays at rest: no creep from the torque's sign flips
  const double x_stop = sys->particles().x[0].x();
  for (int k = 0; k < 20000; ++k) sys->step();
  EXPECT_NEAR(sys->particles().x[0].x(), x_stop, 1e-6 * s_expect);
}

// e = 1, mu = 0: a sphere bouncing on a plane under gravity keeps its total energy (kinetic +
// potential + Hertz elastic energy 8/15 E* sqrt(R) d^(5/2)) to 1e-6 relative over 1e5 steps, measured
// in flight (inside a contact velocity Verlet conserves a shadow energy that differs by O(dt^2)).
TEST(Motion, ElasticBouncingConservesEnergy) {
  const auto m = material("soil", 2.84e6, 0.42, 1452);
  const double r = 0.001, dt = 1e-6;
  auto sys = make_system(m, hm(), {{"restitution", 1.0}, {"friction", 0.0}}, dt, Vec3(0, 0, -g));
  sys->walls().push_back(floor_wall());
  sys->particles().add(Vec3(0, 0, r + 0.0005), Vec3(0.01, 0, 0), r, 0, m.density);
  const double e_eff = m.youngs_modulus / (1 - m.poisson * m.poisson);
  auto energy = [&] {
    const auto& p = sys->particles();
    const double d = std::max(0.0, r - p.x[0].z());
    return 0.5 * p.m[0] * p.v[0].squaredNorm() + 0.5 / p.inv_i[0] * p.w[0].squaredNorm() + p.m[0] * g * p.x[0].z() +
           8.0 / 15.0 * e_eff * std::sqrt(r) * std::pow(d, 2.5);
  };
  const double e0 = energy();
  double worst = 0;
  int bounces = 0;
  bool in_contact = false;
  for (int k = 0; k < 100000; ++k) {
    sys->step();
    const bool c = sys->particles().x[0].z() < r;
    if (!c) worst = std::max(worst, std::fabs(energy() - e0) / e0);
    if (c && !in_contact) ++bounces;
    in_contact = c;
  }
  EXPECT_GE(bounces, 3);
  EXPECT_LT(worst, 1e-6);
}
