// The effect library's extension contract: an effect defined outside the solver and registered with
// one Registrar is selectable by name in a scenario, validated and listed, with no other edit.
// (This effect lives in the test; a library effect is the same code in one file in models/effects/.)
#include <gtest/gtest.h>

#include "contact_law.h"
#include "effect.h"
#include "scenario.h"
#include "schema.h"

using namespace dibble;

namespace {
// Linear spring normal force F = k delta (a classic spring-dashpot without the dashpot).
class LinearSpring final : public models::Effect {
 public:
  explicit LinearSpring(const models::ParamValues& p) : k_(p.at("test_stiffness")) {}
  void apply(const models::ContactInput& in, models::ContactOutput& out, double*) const override {
    out.fn += k_ * in.delta;
    out.kn += k_;
  }

 private:
  double k_;
};

const models::Registrar reg({"test_linear", models::Role::Normal, "test-only linear spring", "Cundall & Strack 1979",
                             {{"test_stiffness", "N/m", 1e3, 1.0, 1e9, "spring stiffness"}}, 0,
                             [](const models::ParamValues& p) { return std::make_unique<LinearSpring>(p); }});

const char* kTwo = R"([[materials]]
name = "m"
density = 1000.0
shear_modulus = 1e7
poisson = 0.3
[[pairs]]
materials = ["m", "m"]
normal = "test_linear"
tangential = "none"
test_stiffness = 500.0
[domain]
min = [-1.0, -1.0, -1.0]
max = [1.0, 1.0, 1.0]
gravity = [0.0, 0.0, 0.0]
[time]
force = true
[[factories]]
type = "lattice"
material = "m"
region_min = [-0.0001, -0.0001, -0.0001]
region_max = [0.0021, 0.0001, 0.0001]
radius = 0.001
spacing = 0.002
)";
}  // namespace

TEST(Effects, AddedEffectIsUsableByNameWithNoOtherEdit) {
  auto sim = app::build_simulation(app::load_scenario_text(kTwo, "two.toml"), 1);
  dem::System& sys = sim->system();
  ASSERT_EQ(sys.particles().size(), 2u);  // lattice points x = 0 and 2 mm
  sys.particles().x[1].x() = 0.0019;     // overlap 0.1 mm
  sys.prepare();
  EXPECT_NEAR(sys.particles().f[1].x(), 500.0 * 1e-4, 1e-12);
  EXPECT_NE(sys.model().describe().find("test_linear(test_stiffness=500)"), std::string::npos);
  EXPECT_NE(app::schema_markdown().find("normal = \"test_linear\""), std::string::npos);  // documented
}

TEST(Effects, ItsParametersAreValidated) {
  std::string t = kTwo;
  t.replace(t.find("test_stiffness = 500.0"), 22, "test_stiffness = 0.5");
  try {
    app::load_scenario_text(t, "two.toml");
    FAIL();
  } catch (const app::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("pairs[0].test_stiffness = 0.5 is outside the allowed range [1, 1e+09] N/m"),
              std::string::npos) << e.what();
  }
}

TEST(Effects, RegistryListsEveryRoleAndRejectsConflicts) {
  auto& r = models::Registry::instance();
  EXPECT_NE(r.find(models::Role::Normal, "hertz"), nullptr);
  EXPECT_NE(r.find(models::Role::Tangential, "mindlin"), nullptr);
  EXPECT_NE(r.find(models::Role::Rolling, "cdt"), nullptr);
  EXPECT_NE(r.find(models::Role::Rolling, "epsd"), nullptr);
  // A same-named parameter with another range would make pair parameters ambiguous.
  EXPECT_THROW(r.add({"bad", models::Role::Extra, "", "", {{"friction", "-", 0.5, 0.0, 2.0, ""}}, 0, nullptr}),
               std::logic_error);
  EXPECT_THROW(r.add({"hertz", models::Role::Normal, "", "", {}, 0, nullptr}), std::logic_error);
}

// EDEM mixing rules: 1/E* = sum (1 - nu^2)/E, 1/G* = sum (2 - nu)/G; seed eq. (2)-(4) helpers.
TEST(Effects, MaterialMixingAndSeedHelpers) {
  models::Material soil{"soil", 1452, 1e6, 0, 0.42};
  soil = models::complete_material(soil);
  EXPECT_NEAR(soil.youngs_modulus, 2.84e6, 1);  // E = 2 G (1 + nu)
  EXPECT_NEAR(models::effective_youngs(soil, soil), 2.84e6 / (2 * (1 - 0.42 * 0.42)), 1e-6);
  EXPECT_NEAR(models::effective_shear(soil, soil), 1e6 / (2 * (2 - 0.42)), 1e-9);
  // seed: phi = 15.64 deg -> K0 = 1 - sin(phi) = 0.7304, nu = K0 / (1 + K0) = 0.4221 (the seed's 0.42)
  const double k0 = models::k0_from_friction_angle(15.64 * M_PI / 180);
  EXPECT_NEAR(k0, 0.73040, 1e-4);
  EXPECT_NEAR(models::poisson_from_k0(k0), 0.42210, 1e-4);
}

// A fused law (kernel_effect.h) and the same effects called one by one give the same bits: forces,
// torques, energies and history, over a sequence of contacts that load, slide, roll and unload
// (random but reproducible inputs), through apply() and through apply_batch().
TEST(Effects, FusedLawEqualsItsEffectsOneByOne) {
  models::Material soil = models::complete_material({"soil", 1452, 1e6, 0, 0.42});
  const models::ParamValues v{{"restitution", 0.45}, {"friction", 0.4}, {"rolling_friction", 0.3}};
  using models::Role;
  using Choices = std::vector<models::EffectChoice>;
  const Choices hmc{{Role::Normal, "hertz"}, {Role::Tangential, "mindlin"}, {Role::Rolling, "cdt"}};
  const Choices hm{{Role::Normal, "hertz"}, {Role::Tangential, "mindlin"}};
  for (const auto& choice : {hmc, hm}) {
    const models::PairLaw fused(soil, soil, choice, v), plain(soil, soil, choice, v, false);
    ASSERT_TRUE(fused.fused());
    ASSERT_FALSE(plain.fused());
    const int hs = fused.history_slots();
    std::vector<double> h1(hs, 0.0), h2(hs, 0.0), h3(hs, 0.0);
    uint64_t seed = 12345;
    auto rnd = [&seed] {  // uniform in [-1, 1), a fixed sequence
      seed = seed * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<double>(seed >> 11) / 4503599627370496.0 - 1.0;
    };
    int slides = 0;
    for (int step = 0; step < 400; ++step) {
      models::ContactInput in;
      in.n = Vec3(0.1 * rnd(), 0.1 * rnd(), 1.0).normalized();
      in.delta = 1e-6 * (1.0 + 0.9 * std::sin(0.05 * step));
      in.r_eff = 5e-4, in.m_eff = 3e-6, in.roll_inertia = 1.2e-12;
      in.v_rel = Vec3(1e-3 + 2e-3 * rnd(), 2e-3 * rnd(), 0.01 * rnd());
      in.w_rel = Vec3(20 * rnd(), 20 * rnd(), 5 * rnd());
      in.dt = 5e-5;
      in.energy = step % 2 == 0;
      models::ContactInput in2 = in, in3 = in;
      models::ContactOutput o1, o2, o3;
      fused.apply(in, o1, h1.data());
      plain.apply(in2, o2, h2.data());
      double* hp = h3.data();
      plain.apply_batch(&in3, &o3, &hp, 1);
      for (const auto* o : {&o2, &o3}) {
        ASSERT_EQ(o1.fn, o->fn) << step;
        ASSERT_EQ(o1.ft, o->ft) << step;
        ASSERT_EQ(o1.torque, o->torque) << step;
        ASSERT_EQ(o1.dissipated, o->dissipated) << step;
        ASSERT_EQ(o1.stored, o->stored) << step;
      }
      ASSERT_EQ(h1, h2) << step;
      ASSERT_EQ(h1, h3) << step;
      if (o1.ft.norm() >= 0.4 * std::fabs(o1.fn) * (1 - 1e-12)) ++slides;
    }
    EXPECT_GT(slides, 20);  // the Coulomb limit was reached: both branches compared
    EXPECT_LT(slides, 380);
  }
}
