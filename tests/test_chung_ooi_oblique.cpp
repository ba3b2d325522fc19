// Chung & Ooi (2011, Granular Matter 13:643-656) oblique impact tests on a rigid plane:
//  Test 4: constant resultant speed 3.9 m/s at incident angles 5..85 deg (aluminium oxide, R = 2.5 mm,
//          mu = 0.092, elastic), rebound angle, tangential restitution and spin.
//  Test 6: constant normal speed 0.2 m/s with initial spin 0.175..21 rad/s (aluminium alloy,
//          R = 0.1 m, mu = 0.4, elastic).
// Where the sphere slides throughout (tan(theta) >= 7/2 mu (1 + e)), rigid-body impulse theory is
// exact: v_t' = v_t - mu (1+e) v_n, omega' R = 5/2 mu (1+e) v_n (Maw et al. 1976; Chung & Ooi eq. 9-11).
// Below that (stick and micro-slip), the reference is an independent 2-D integration of the same
// Hertz-Mindlin contact, written out below with a ten times smaller step.
#include <gtest/gtest.h>

#include "helpers.h"

using namespace dibble;
using namespace dibble::testing;

namespace {

struct Rebound {
  double vt, vn, w;  // tangential velocity (along +x), normal (up), spin about +y
};

Rebound dibble_impact(const models::Material& m, double r, double mu, double vt, double vn, double w0, double dt) {
  auto sys = make_system(m, hm(), {{"restitution", 1.0}, {"friction", mu}}, dt);
  sys->walls().push_back(floor_wall());
  sys->particles().add(Vec3(0, 0, r + 1e-9), Vec3(vt, 0, -vn), r, 0, m.density);
  sys->particles().w[0] = Vec3(0, w0, 0);
  bool touched = false;
  for (int k = 0; k < 2000000; ++k) {
    sys->step();
    const bool touching = sys->particles().x[0].z() < r;
    if (touching) touched = true;
    if (touched && !touching) break;
  }
  const auto& p = sys->particles();
  return {p.v[0].x(), p.v[0].z(), p.w[0].y()};
}

// Independent reference: sphere on a rigid plane in 2-D (x, z, spin about y), Hertz normal force,
// Mindlin tangential spring with Coulomb limit, symplectic Euler.
Rebound reference_impact(const models::Material& m, double r, double mu, double vt, double vn, double w0, double dt) {
  const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r, inertia = 0.4 * mass * r * r;
  const double e_eff = m.youngs_modulus / (1 - m.poisson * m.poisson);
  const double g_eff = m.shear_modulus / (2 - m.poisson);
  double z = r + 1e-9, vz = -vn, vx = vt, w = w0, xi = 0;
  bool touched = false;
  for (int k = 0; k < 20000000; ++k) {
    const double d = r - z;
    double fn = 0, ft = 0;
    if (d > 0) {
      touched = true;
      fn = 4.0 / 3.0 * e_eff * std::sqrt(r) * std::pow(d, 1.5);
      const double st = 8.0 * g_eff * std::sqrt(r * d);
      xi += (vx - z * w) * dt;  // contact point slip: v + w x (-z e_z)
      if (st * std::fabs(xi) > mu * fn) xi = std::copysign(mu * fn / st, xi);
      ft = -st * xi;
    } else if (touched) {
      break;
    }
    vx += ft / mass * dt;
    vz += fn / mass * dt;
    w += -z * ft / inertia * dt;
    z += vz * dt;
  }
  return {vx, vz, w};
}

const models::Material al_oxide = material("aluminium oxide", 3.8e11, 0.23, 4000);
const models::Material al_alloy = material("aluminium alloy", 7.0e10, 0.33, 2700);

double contact_time(const models::Material& m, double r, double vn) {
  const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
  return models::hertz_contact_time(mass, r, m.youngs_modulus / (1 - m.poisson * m.poisson), vn);
}

}  // namespace

class Test4 : public ::testing::TestWithParam<double> {};

TEST_P(Test4, ReboundAtIncidentAngle) {
  const double theta = GetParam() * M_PI / 180, v = 3.9, r = 0.0025, mu = 0.092;
  const double vt = v * std::sin(theta), vn = v * std::cos(theta);
  const double dt = contact_time(al_oxide, r, vn) / 400;
  const Rebound d = dibble_impact(al_oxide, r, mu, vt, vn, 0, dt);
  EXPECT_NEAR(d.vn / vn, 1.0, 2e-3);  // elastic: normal restitution 1
  if (std::tan(theta) >= 3.5 * mu * 2) {
    EXPECT_NEAR(d.vt, vt - mu * 2 * vn, 1e-3 * vt) << "gross sliding, rigid-body theory";
    EXPECT_NEAR(d.w * r, 2.5 * mu * 2 * vn, 5e-3 * 2.5 * mu * 2 * vn);  // spin about +y (forward roll)
    const double rebound = std::atan2(d.vt, d.vn), expect = std::atan2(vt - 2 * mu * vn, vn);
    EXPECT_NEAR(rebound, expect, 2e-3);
  } else {
    const Rebound ref = reference_impact(al_oxide, r, mu, vt, vn, 0, dt / 10);
    EXPECT_NEAR(d.vt, ref.vt, 1e-2 * vt) << "stick / micro-slip, reference integration";
    EXPECT_NEAR(d.w, ref.w, 1e-2 * std::fabs(ref.w) + 1e-3);
  }
}
INSTANTIATE_TEST_SUITE_P(ChungOoi, Test4, ::testing::Values(5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0));

class Test6 : public ::testing::TestWithParam<double> {};

TEST_P(Test6, ReboundWithInitialSpin) {
  const double w0 = GetParam(), vn = 0.2, r = 0.1, mu = 0.4;
  const double dt = contact_time(al_alloy, r, vn) / 400;
  const Rebound d = dibble_impact(al_alloy, r, mu, 0, vn, w0, dt);
  EXPECT_NEAR(d.vn / vn, 1.0, 2e-3);
  // Spin about +y moves the contact point (at -r e_z) along -x: friction pushes the sphere along +x.
  if (w0 * r >= 3.5 * mu * 2 * vn) {
    EXPECT_NEAR(d.vt, mu * 2 * vn, 2e-3 * mu * 2 * vn) << "gross sliding, rigid-body theory";
    EXPECT_NEAR(d.w, w0 - 2.5 * mu * 2 * vn / r, 2e-3 * w0);
  } else {
    const Rebound ref = reference_impact(al_alloy, r, mu, 0, vn, w0, dt / 10);
    EXPECT_NEAR(d.vt, ref.vt, 1e-2 * std::fabs(ref.vt) + 1e-5) << "stick / micro-slip, reference integration";
    EXPECT_NEAR(d.w, ref.w, 1e-2 * std::fabs(ref.w) + 1e-4);
  }
}
INSTANTIATE_TEST_SUITE_P(ChungOoi, Test6, ::testing::Values(0.175, 1.0, 3.0, 5.0, 7.0, 10.0, 15.0, 21.0));
