// The direct shear test's check of its consolidated sample (experiments/shear_test.h, issue #19):
// on sphere lattices whose height and solid fraction are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "cli_helpers.h"
#include "experiment_type.h"
#include "measurements.h"
#include "scenario.h"
#include "shear_test.h"
#include "virtual_tests.h"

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
// (pi/6) 2r / (0.6 r) scaled by the top (r + 4 dz + r); the top under the plane: all three warnings.
TEST(ShearSample, ASampleCrushedBelowTheShearPlaneIsFlaggedThrice) {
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
  ASSERT_EQ(q.warnings.size(), 3u);
  EXPECT_NE(q.warnings[0].find("below the shear plane"), std::string::npos) << q.warnings[0];
  EXPECT_NE(q.warnings[1].find("solid fraction"), std::string::npos) << q.warnings[1];
  EXPECT_GT(q.max_overlap, 1.4 - 1e-9);  // the vertical pairs: 2r - 0.6r = 1.4 r
  EXPECT_NE(q.warnings[2].find("overlap"), std::string::npos) << q.warnings[2];
}

// Columns of spheres 2.5 r apart across (no lateral contact) and dz upwards: each of the 4 x 4
// columns' 4 vertical pairs overlaps by 2r - dz, i.e. (2 - dz/r) of the radius; nothing else touches.
static std::vector<Eigen::Vector3d> columns(double r, double dz, std::vector<double>& rad) {
  std::vector<Eigen::Vector3d> x;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 5; ++k) x.emplace_back(-3.75 * r + 2.5 * r * i, -3.75 * r + 2.5 * r * j, r + dz * k), rad.push_back(r);
  return x;
}

TEST(ShearSample, OverlapsOfTouchingPairsAreMeasuredAgainstTheirClosedForm) {
  const double r = 0.003;
  ShearSpec s;
  s.box = 10 * r, s.lower = 2 * r, s.gap = 0.0006;
  std::vector<double> rad;
  const auto small = shear_sample(columns(r, 1.96 * r, rad), rad, s);  // 4 % of r: passes
  EXPECT_EQ(small.contacts, 64);
  EXPECT_NEAR(small.mean_overlap, 0.04, 1e-12);
  EXPECT_NEAR(small.max_overlap, 0.04, 1e-12);
  EXPECT_TRUE(small.warnings.empty()) << small.warnings.front();
  rad.clear();
  const auto big = shear_sample(columns(r, 1.8 * r, rad), rad, s);  // 20 % of r: over the 10 % line
  EXPECT_EQ(big.contacts, 64);
  EXPECT_NEAR(big.mean_overlap, 0.2, 1e-12);
  ASSERT_EQ(big.warnings.size(), 1u);
  EXPECT_NE(big.warnings[0].find("20.0 % of their radius"), std::string::npos) << big.warnings[0];
}

// A soil k times as stiff: G and the bond stiffnesses times k, a fixed step over sqrt(k) (the
// oscillation frequency of a Hertz or bond spring goes as sqrt(stiffness)); nothing for k = 1.
TEST(ShearSample, AStiffenedTestSoilScalesItsStiffnessesAndItsStep) {
  using dibble::experiments::stiffened_sets;
  EXPECT_TRUE(stiffened_sets(1, 1e6, 1e8, 7e7, 1.8e-5).empty());
  const auto v = stiffened_sets(4, 1e6, 1e8, 7e7, 1.8e-5);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0], "materials.soil.shear_modulus=4000000");
  EXPECT_EQ(v[1], "pairs.soil-soil.bond_normal_stiffness=400000000");
  EXPECT_EQ(v[2], "pairs.soil-soil.bond_shear_stiffness=280000000");
  EXPECT_EQ(v[3], "time.dt=9e-06");
  const auto no_bonds = stiffened_sets(9, 1e6, 0, 0, 0);  // no bond, the step from the Rayleigh time
  ASSERT_EQ(no_bonds.size(), 1u);
  EXPECT_EQ(no_bonds[0], "materials.soil.shear_modulus=9000000");
}

// The effective values are stiffened: the model's own bond stiffness (a --set line), the builtin
// seed soil's G = 1 MPa, the bond effect's default shear stiffness; the step from the Rayleigh time
// (no fixed dt) is left to the loader, which then gives a step 1/sqrt(k) as long.
TEST(ShearSample, AStiffenedShearScenarioHasKTimesTheModelsStiffnesses) {
  const ShearSpec spec;
  const std::string text = dibble::experiments::shear_scenario(spec, 1e5);
  const std::vector<std::string> model{"pairs.soil-soil.bond=parallel", "pairs.soil-soil.bond_normal_stiffness=2e8"};
  const auto soft = dibble::app::load_scenario_text(text, "shear.toml", model);
  const auto ov = dibble::experiments::stiffened_overrides(text, "shear.toml", model, 4);
  ASSERT_EQ(ov.size(), model.size() + 3);  // G and the two bond stiffnesses; no time.dt
  const auto stiff = dibble::app::load_scenario_text(text, "shear.toml", ov);
  auto soil = [](const dibble::app::Scenario& sc) {
    for (const auto& m : sc.materials)
      if (m.name == "soil") return m;
    return dibble::models::Material{};
  };
  auto bond = [](const dibble::app::Scenario& sc, const char* key) {
    for (const auto& p : sc.pairs)
      if (p.a == "soil" && p.b == "soil") return p.values.at(key);
    return 0.0;
  };
  EXPECT_DOUBLE_EQ(soil(soft).shear_modulus, 1e6);
  EXPECT_DOUBLE_EQ(soil(stiff).shear_modulus, 4e6);
  EXPECT_DOUBLE_EQ(bond(stiff, "bond_normal_stiffness"), 8e8);
  EXPECT_DOUBLE_EQ(bond(stiff, "bond_shear_stiffness"), 4 * bond(soft, "bond_shear_stiffness"));
  EXPECT_DOUBLE_EQ(soil(stiff).density, soil(soft).density);  // a strength or a mass is not a stiffness
  EXPECT_DOUBLE_EQ(bond(stiff, "bond_normal_strength"), bond(soft, "bond_normal_strength"));
  EXPECT_EQ(dibble::experiments::stiffened_overrides(text, "shear.toml", model, 1), model);
}

// Bad test parameters are refused by name, with what is allowed.
TEST(ShearSample, BadStiffnessAndLidParametersAreRefusedByName) {
  ShearSpec spec;
  auto message = [&](const std::string& a) {
    try {
      dibble::experiments::set_shear_param(spec, a);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("stiffness_scale=0").find("--param stiffness_scale must be positive"), std::string::npos);
  EXPECT_NE(message("lid_speed=0.5").find("give (0, 0.2]"), std::string::npos) << message("lid_speed=0.5");
  EXPECT_EQ(message("lid_speed=0.2"), "");
  EXPECT_DOUBLE_EQ(spec.lid_speed, 0.2);
  EXPECT_NE(message("stifness_scale=3").find("unknown"), std::string::npos);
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

// A peak belongs to one normal stress and a Coulomb line to two or more: the shear type refuses
// a measurement that compares either where its experiment runs the other (before anything runs),
// naming the file, the experiment and what to give instead.
TEST(ShearSample, PeaksAreComparedAtOneStressCoulombLinesAtSeveral) {
  using dibble::experiments::Experiment;
  using dibble::experiments::MeasuredScalar;
  const auto& shear = *dibble::experiments::experiment_types().at("shear");
  auto message = [&](std::vector<std::string> conditions, const std::string& channel) {
    Experiment e{"shear-a", "shear", "", std::move(conditions), {}, {}, nullptr};
    MeasuredScalar m;
    m.channel = channel;
    e.scalars.push_back(m);
    try {
      shear.check(e, "m.toml");
    } catch (const std::invalid_argument& x) {
      return std::string(x.what());
    }
    return std::string();
  };
  EXPECT_EQ(message({"test.stresses=100e3"}, "peak_shear_stress"), "");
  EXPECT_EQ(message({"test.stresses=100e3,400e3"}, "cohesion"), "");
  EXPECT_EQ(message({}, "friction_angle"), "");  // the test's own four stresses
  const std::string two = message({"test.stresses=100e3,400e3"}, "peak_shear_stress");
  EXPECT_NE(two.find("m.toml: experiment 'shear-a': channel peak_shear_stress is the peak at one normal stress, and this "
                     "experiment runs 2"), std::string::npos) << two;
  EXPECT_NE(two.find("one experiment per normal stress"), std::string::npos) << two;
  EXPECT_NE(message({}, "peak_shear_stress").find("runs 4"), std::string::npos);
  const std::string one = message({"test.stresses=100e3"}, "cohesion");
  EXPECT_NE(one.find("channel cohesion comes from a Coulomb line, which needs two or more normal stresses"), std::string::npos) << one;
  EXPECT_NE(message({"test.stresses=100e3,-5"}, "cohesion").find("condition test.stresses=100e3,-5: --param stresses=100e3,-5: "
                                                                 "every normal stress must be positive"), std::string::npos);
}

// The shipped four-peak file (examples/seed/measurements_shear_peaks.toml): each peak on the seed's
// Coulomb line (its eq. 1, C = 20.46 kPa, phi = 15.64 deg) at its experiment's one stress.
TEST(ShearSample, TheSeedsFourPeaksLieOnItsCoulombLine) {
  const auto ex = dibble::loop::load_measurements(std::string(DIBBLE_SOURCE_DIR) + "/examples/seed/measurements_shear_peaks.toml");
  ASSERT_EQ(ex.size(), 4u);
  for (const auto& e : ex) {
    ASSERT_EQ(e.scalars.size(), 1u);
    ASSERT_EQ(e.scalars[0].channel, "peak_shear_stress");
    double sigma = 0;
    for (const auto& c : e.conditions)
      if (c.rfind("test.stresses=", 0) == 0) sigma = std::stod(c.substr(14));
    EXPECT_NEAR(e.scalars[0].value, 20.46e3 + sigma * std::tan(15.64 * M_PI / 180), 1.0) << e.name;
    EXPECT_DOUBLE_EQ(e.scalars[0].uncertainty, 2.0e3);
  }
}
