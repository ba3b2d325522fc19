// The direct shear test's check of its consolidated sample (experiments/shear_test.h, issue #19):
// on sphere lattices whose height and solid fraction are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "cli_helpers.h"
#include "experiment_type.h"
#include "shear_test.h"

using dibble::experiments::ShearSpec;
using dibble::experiments::shear_sample;

namespace {
// A simple cubic lattice of `layers` layers of 10 x 10 spheres of radius r, spacing 2r across and
// `dz` upwards, the lowest centre at z = r, filling a box of side 20 r.
void lattice(int layers, double r, double dz, std::vector<Eigen::Vector3d>& x, std::vector<double>& rad) {
  for (int k = 0; k < layers; ++k)
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j) {
        x.emplace_back(-9 * r + 2 * r * i, -9 * r + 2 * r * j, r + dz * k);
        rad.push_back(r);
      }
}
}  // namespace

// Touching spheres: the top is 2 r n, the solid fraction pi/6 (a cube of side 2r per sphere), the
// layers above a plane at 2 r m are n - m; nothing to warn of.
TEST(ShearSample, SimpleCubicLatticeHasItsClosedFormHeightAndSolidFraction) {
  const double r = 0.003;
  ShearSpec s;
  s.box = 20 * r, s.lower = 4 * r - 0.0006, s.gap = 0.0006;  // the plane after 2 layers
  std::vector<Eigen::Vector3d> x;
  std::vector<double> rad;
  lattice(5, r, 2 * r, x, rad);
  x.emplace_back(0.5 * s.box + 0.01, 0, 0.2);  // escaped through the gap: not in the box, not counted
  rad.push_back(r);
  const auto q = shear_sample(x, rad, s);
  EXPECT_NEAR(q.top, 10 * r, 1e-15);
  EXPECT_NEAR(q.plane, 4 * r, 1e-15);
  EXPECT_NEAR(q.layers_above, 3.0, 1e-12);
  EXPECT_NEAR(q.solid_fraction, M_PI / 6, 1e-12);
  EXPECT_TRUE(q.warnings.empty());
}

// The same spheres pressed to 0.6 r apart upwards (overlaps of 1.4 r): solid fraction
// (pi/6) 2r / (0.6 r) scaled by the top (r + 4 dz + r); the top under the plane: both warnings.
TEST(ShearSample, ASampleCrushedBelowTheShearPlaneIsFlaggedTwice) {
  const double r = 0.003, dz = 0.6 * r;
  ShearSpec s;
  s.box = 20 * r, s.lower = 6 * r, s.gap = 0.0006;
  std::vector<Eigen::Vector3d> x;
  std::vector<double> rad;
  lattice(5, r, dz, x, rad);
  const auto q = shear_sample(x, rad, s);
  const double top = 2 * r + 4 * dz;
  EXPECT_NEAR(q.top, top, 1e-15);
  EXPECT_NEAR(q.solid_fraction, 500 * 4.0 / 3.0 * M_PI * r * r * r / (s.box * s.box * top), 1e-12);
  EXPECT_GT(q.solid_fraction, 0.74);
  EXPECT_NEAR(q.layers_above, (top - 6 * r - 0.0006) / (2 * r), 1e-12);
  ASSERT_EQ(q.warnings.size(), 2u);
  EXPECT_NE(q.warnings[0].find("below the shear plane"), std::string::npos) << q.warnings[0];
  EXPECT_NE(q.warnings[1].find("solid fraction"), std::string::npos) << q.warnings[1];
}

TEST(ShearSample, AnEmptyBoxSaysSo) {
  const auto q = shear_sample({}, {}, ShearSpec{});
  ASSERT_EQ(q.warnings.size(), 1u);
  EXPECT_NE(q.warnings[0].find("no particle"), std::string::npos);
}

// What the loop is told: the shear experiment type reads the warnings its run wrote into
// coulomb.txt (and nothing from a run whose sample passed).
TEST(ShearSample, TheShearTypeHandsTheRunsWarningsToTheLoop) {
  const auto& shear = *dibble::experiments::experiment_types().at("shear");
  const dibble::experiments::Experiment e{"direct-shear-seed", "shear", "", {}, {}, {}, nullptr};
  const std::string dir = fresh_dir("dibble_shear_warnings");
  std::ofstream(dir + "/coulomb.txt") << "Coulomb fit (seed eq. 1): C = 21.75 kPa, phi = 12.67 deg, R2 = 1.0000\n"
                                          "warning at 400 kPa: solid fraction 1.04 > 0.74\n";
  const auto w = shear.run_warnings(e, dir);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "at 400 kPa: solid fraction 1.04 > 0.74");
  std::ofstream(dir + "/coulomb.txt") << "Coulomb fit (seed eq. 1): C = 21.75 kPa, phi = 12.67 deg, R2 = 1.0000\n";
  EXPECT_TRUE(shear.run_warnings(e, dir).empty());
}
