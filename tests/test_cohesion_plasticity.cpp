// The effects a diagnosis can find missing (issue #8), against closed-form contact theory:
// SJKR cohesion and DMT adhesion (a sphere at rest on a plate: the overlap where Hertz balances
// weight plus attraction; DMT's pull-off force) and the plastic hysteresis contact (the rebound
// speed of an undamped impact, e = sqrt(1 - phi), and the permanent overlap phi delta_max).
#include <gtest/gtest.h>

#include "helpers.h"

using namespace dibble;
using namespace dibble::testing;

namespace {
const double kR = 0.001, kG = 9.81;
const auto kSoil = material("soil", 2.84e6, 0.42, 1452);

std::vector<models::EffectChoice> with_extra(const char* extra) {
  auto c = hm();
  c.push_back({models::Role::Extra, extra});
  return c;
}

// A sphere settled on a floor under gravity: its overlap after the oscillation has died out.
double rest_overlap(const char* extra, const models::ParamValues& v, double* mass = nullptr) {
  models::ParamValues values = v;
  values["restitution"] = 0.2, values["friction"] = 0.5;
  auto sys = make_system(kSoil, with_extra(extra), values, 2e-7, Vec3(0, 0, -kG), kSoil);
  sys->walls().push_back(floor_wall());
  sys->particles().add(Vec3(0, 0, kR), Vec3::Zero(), kR, 0, kSoil.density);
  for (int k = 0; k < 100000; ++k) sys->step();
  if (mass) *mass = 1.0 / sys->particles().inv_m[0];
  return kR - sys->particles().x[0].z();
}

// Bisection for the overlap where 4/3 E* sqrt(R) d^(3/2) = load(d).
template <class F>
double balance(F load, double e_eff) {
  double lo = 0, hi = 1e-3;
  for (int k = 0; k < 200; ++k) {
    const double d = 0.5 * (lo + hi);
    (hertz_force(kR, e_eff, d) > load(d) ? hi : lo) = d;
  }
  return 0.5 * (lo + hi);
}

// Sphere on a floor of the same soil: E* = E / (2 (1 - nu^2)).
const double kEeff = kSoil.youngs_modulus / (2 * (1 - kSoil.poisson * kSoil.poisson));
}  // namespace

TEST(Cohesion, SjkrRestingOverlapMatchesForceBalance) {
  const double k = 2e4;  // J/m^3
  double m = 0;
  const double d = rest_overlap("sjkr", {{"cohesion_energy_density", k}}, &m);
  const double expect = balance([&](double x) { return m * kG + 2 * M_PI * k * kR * x; }, kEeff);
  const double plain = balance([&](double) { return m * kG; }, kEeff);
  EXPECT_NEAR(d / expect, 1.0, 1e-3);
  EXPECT_GT(expect / plain, 1.2);  // the cohesion matters at this k (it pulls 20 % deeper at least)
}

TEST(Adhesion, DmtRestingOverlapAndPullOff) {
  const double w = 0.05;  // J/m^2
  double m = 0;
  const double d = rest_overlap("dmt", {{"adhesion_work", w}}, &m);
  const double fa = 2 * M_PI * w * kR;  // DMT pull-off of a sphere on a flat
  EXPECT_NEAR(d / balance([&](double) { return m * kG + fa; }, kEeff), 1.0, 1e-3);
  // Pulled up slowly with 2 % less than weight + pull-off the sphere stays; with 2 % more it comes off.
  for (double factor : {0.98, 1.02}) {
    auto sys = make_system(kSoil, with_extra("dmt"), {{"restitution", 0.2}, {"friction", 0.5}, {"adhesion_work", w}}, 2e-7,
                           Vec3(0, 0, -kG), kSoil);
    sys->walls().push_back(floor_wall());
    sys->particles().add(Vec3(0, 0, kR - d), Vec3::Zero(), kR, 0, kSoil.density);
    for (int k = 0; k < 100000; ++k) {  // ramped up over 10 ms (quasi-static), then held
      sys->particles().f_ext[0] = Vec3(0, 0, factor * (m * kG + fa) * std::min(1.0, k / 50000.0));
      sys->step();
    }
    const bool off = sys->particles().x[0].z() > kR;
    EXPECT_EQ(off, factor > 1) << factor;
  }
}

TEST(Plasticity, UndampedImpactReboundsAtSqrtOneMinusPhi) {
  for (double phi : {0.0, 0.25, 0.5}) {
    auto sys = make_system(kSoil, with_extra("hysteresis"), {{"restitution", 1.0}, {"friction", 0.0}, {"plasticity_ratio", phi}},
                           2e-8, Vec3::Zero(), kSoil);
    sys->walls().push_back(floor_wall());
    const double v = 0.5;
    sys->particles().add(Vec3(0, 0, kR + 1e-9), Vec3(0, 0, -v), kR, 0, kSoil.density);
    const double m = 1.0 / sys->particles().inv_m[0];
    double dmax = 0, d_end = 0;
    bool touched = false;
    for (int k = 0; k < 2000000; ++k) {
      sys->step();
      const double d = kR - sys->particles().x[0].z();
      if (d > 0) touched = true;
      if (touched && sys->particles().f[0].z() <= 0 && d < dmax) {  // the force is gone: contact over
        d_end = d;
        break;
      }
      dmax = std::max(dmax, d);
    }
    // Loading is Hertz's: the largest overlap of an elastic impact.
    EXPECT_NEAR(dmax / hertz_max_overlap(m, kR, kEeff, v), 1.0, 2e-3) << phi;
    EXPECT_NEAR(d_end / dmax, phi, 2e-3) << phi;
    for (int k = 0; k < 20000; ++k) sys->step();  // fly off
    EXPECT_NEAR(sys->particles().v[0].z() / v, std::sqrt(1 - phi), 2e-3) << phi;
  }
}
