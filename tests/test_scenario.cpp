// Scenario validation: every documented bad-input error is produced, naming file, line, key, value
// and what is allowed; --set goes through the same checks; docs/scenarios.md matches the schema.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "repose_test.h"
#include "scenario.h"
#include "schema.h"

using namespace dibble;

namespace {
const char* kBase = R"([library]
materials = "builtin:seed"
[domain]
min = [-0.01, -0.01, -0.01]
max = [0.01, 0.01, 0.02]
[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
[[factories]]
name = "f"
type = "fill"
material = "soil"
region_min = [-0.005, -0.005, 0.001]
region_max = [0.005, 0.005, 0.01]
radius = 0.001
count = 10
)";

std::string error_of(const std::string& text, const std::vector<std::string>& over = {}) {
  try {
    app::load_scenario_text(text, "case.toml", over);
  } catch (const app::ScenarioError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scenario, BaseIsValid) { EXPECT_EQ(error_of(kBase), ""); }

TEST(Scenario, UnknownKeyNamesFileLineAndNearestKey) {
  const std::string e = error_of(std::string(kBase) + "[run]\nend_tme = 1.0\n");
  EXPECT_NE(e.find("case.toml:20:1"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'end_tme' in run"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'end_time'"), std::string::npos) << e;
}

TEST(Scenario, UnknownSectionSuggestsNearest) {
  const std::string e = error_of(std::string(kBase) + "[[wals]]\nname = \"x\"\n");
  EXPECT_NE(e.find("unknown section 'wals'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'walls'"), std::string::npos) << e;
}

TEST(Scenario, WrongTypeNamesKeyValueAndExpectedType) {
  const std::string e = error_of(std::string(kBase) + "[run]\nend_time = \"long\"\n");
  EXPECT_NE(e.find("run.end_time = \"long\" has the wrong type: expected float"), std::string::npos) << e;
}

TEST(Scenario, OutOfRangeNamesKeyValueAndRange) {
  const std::string e = error_of(std::string(kBase) + "[time]\nrayleigh_fraction = 1.5\n");
  EXPECT_NE(e.find("time.rayleigh_fraction = 1.5 is outside the allowed range [0.01, 1]"), std::string::npos) << e;
}

TEST(Scenario, EffectParameterRangeIsChecked) {
  const std::string e = error_of(kBase, {"pairs.soil-steel.friction=-0.2"});
  EXPECT_NE(e.find("pairs[1].friction = -0.2 is outside the allowed range [0, 10]"), std::string::npos) << e;
  EXPECT_NE(e.find("--set pairs.soil-steel.friction=-0.2"), std::string::npos) << e;  // where it came from
}

TEST(Scenario, UnknownEffectListsKnownOnes) {
  const std::string e = error_of(kBase, {"pairs.soil-soil.rolling=cdtt"});
  EXPECT_NE(e.find("unknown rolling effect 'cdtt' (known: cdt, epsd, none)"), std::string::npos) << e;
}

TEST(Scenario, BondEffectAndItsParametersAreValidated) {
  const std::string e = error_of(kBase, {"pairs.soil-soil.bond=glue"});
  EXPECT_NE(e.find("unknown bond effect 'glue' (known: parallel, none)"), std::string::npos) << e;
  // Bond parameters are keys of the pair only when it bonds ...
  const std::string e2 = error_of(kBase, {"pairs.soil-soil.bond_time=0.1"});
  EXPECT_NE(e2.find("unknown key 'bond_time' in pairs[0]"), std::string::npos) << e2;
  // ... and then range-checked like every effect parameter.
  const std::string e3 = error_of(kBase, {"pairs.soil-soil.bond=parallel", "pairs.soil-soil.bond_disc_radius=0"});
  EXPECT_NE(e3.find("pairs[0].bond_disc_radius = 0 is outside the allowed range [1e-09, 10] m"), std::string::npos) << e3;
  EXPECT_EQ(error_of(kBase, {"pairs.soil-soil.bond=parallel", "pairs.soil-soil.bond_time=0.1"}), "");
}

TEST(Scenario, WallLoadSensorNamesAnExistingWall) {
  const std::string t = std::string(kBase) + "[[sensors]]\nname = \"load\"\ntype = \"wall_load\"\nwall = \"flor\"\n";
  const std::string e = error_of(t);
  EXPECT_NE(e.find("sensors.wall = \"flor\" is not a wall (walls: floor) (did you mean 'floor'?)"), std::string::npos) << e;
}

TEST(Scenario, KeyOfAnotherFactoryTypeIsRejected) {
  const std::string e = error_of(kBase, {"factories.f.mass_rate=1.0"});
  EXPECT_NE(e.find("factories[0].mass_rate does not apply to factories of type 'fill' (it applies to: pour)"),
            std::string::npos) << e;
}

TEST(Scenario, MissingRequiredKeyAndUnknownMaterial) {
  std::string t = kBase;
  t.replace(t.find("material = \"steel\""), 18, "material = \"stel\"");
  const std::string e = error_of(t);
  EXPECT_NE(e.find("walls.material = \"stel\" is not a material (known: soil, steel) (did you mean 'steel'?)"),
            std::string::npos) << e;
  const std::string e2 = error_of("[domain]\nmin = [0.0, 0.0, 0.0]\n");
  EXPECT_NE(e2.find("domain is missing the required key 'max'"), std::string::npos) << e2;
}

TEST(Scenario, OverridesAreAppliedAndValidated) {
  const auto sc = app::load_scenario_text(kBase, "case.toml", {"run.end_time=0.25", "walls.floor.velocity=[0,0,0.1]"});
  EXPECT_DOUBLE_EQ(sc.run.end_time, 0.25);
  EXPECT_DOUBLE_EQ(sc.walls[0].wall.velocity.z(), 0.1);
  EXPECT_NE(sc.text.find("end_time = 0.25"), std::string::npos);  // recorded in the results
  const std::string e = error_of(kBase, {"walls.roof.velocity=[0,0,1]"});
  EXPECT_NE(e.find("no walls entry 'roof' (there are 1: indices 0..0, names floor)"), std::string::npos) << e;
  const std::string e2 = error_of(kBase, {"run.end_time=-1"});
  EXPECT_NE(e2.find("--set run.end_time=-1"), std::string::npos) << e2;
  EXPECT_NE(e2.find("outside the allowed range [0, 1e+06]"), std::string::npos) << e2;
}

// A library material given by its shear modulus takes a --set of its Young's modulus instead (one
// replaces the other): G = E / (2 (1 + nu)), seed eq. 2, with the seed soil's nu = 0.42.
TEST(Scenario, SettingOneElasticModulusReplacesTheOther) {
  auto soil = [](const app::Scenario& sc) {
    for (const auto& m : sc.materials)
      if (m.name == "soil") return m;
    return models::Material{};
  };
  const auto e = app::load_scenario_text(kBase, "case.toml", {"materials.soil.youngs_modulus=2.84e6"});
  EXPECT_DOUBLE_EQ(soil(e).youngs_modulus, 2.84e6);
  EXPECT_NEAR(soil(e).shear_modulus, 2.84e6 / (2 * 1.42), 1e-6);
  const auto g = app::load_scenario_text(kBase, "case.toml", {"materials.soil.youngs_modulus=2.84e6", "materials.soil.shear_modulus=3e6"});
  EXPECT_DOUBLE_EQ(soil(g).shear_modulus, 3e6);  // the last one given
}

TEST(Scenario, SyntaxErrorNamesFileAndLine) {
  const std::string e = error_of("[run]\nend_time = = 1\n");
  EXPECT_NE(e.find("case.toml:2:"), std::string::npos) << e;
}

TEST(Scenario, UnsafeTimeStepIsRefusedWithNumbersUnlessForced) {
  const auto sc = app::load_scenario_text(kBase, "case.toml", {"time.dt=1e-4"});
  try {
    app::build_simulation(sc, 1);
    FAIL() << "unsafe step accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    // soil G = 1e6, r = 1 mm: T_R = pi 1e-3 sqrt(1452/1e6)/(0.1631*0.42 + 0.8766) = 1.2667e-4 s
    EXPECT_NE(m.find("unsafe time step: dt = 0.0001 s = 78.9 % of the Rayleigh time 0.0001267 s"), std::string::npos) << m;
    EXPECT_NE(m.find("time.force = true"), std::string::npos) << m;
  }
  const auto forced = app::load_scenario_text(kBase, "case.toml", {"time.dt=1e-4", "time.force=true"});
  dem::TimeStepReport ts;
  EXPECT_NO_THROW(app::build_simulation(forced, 1, &ts));
  EXPECT_FALSE(ts.safe);
  // The default is the seed's 28 % of T_R.
  app::build_simulation(app::load_scenario_text(kBase, "case.toml"), 1, &ts);
  EXPECT_NEAR(ts.dt, 0.28 * 1.26665e-4, 1e-9);
}

// A bonded soil's virtual repose test: its bonds form at bond_time = 1000 s, after the run's end, so
// they never exist there and must not refuse its step. (The full seed pipeline stopped on this: the
// probe of a softer soil, G = 0.6 MPa, lengthens the Rayleigh time and so the test's 28 % step,
// which the bond bound then refused.) The same test with bonds forming inside the run is refused.
TEST(Scenario, BondsFormingAfterTheRunsEndDoNotBoundItsStep) {
  experiments::ReposeSpec spec;
  for (const char* k : {"diameter=0.12", "gap=0.03", "height=0.12", "outlet=0.06", "radius=0.003"})
    experiments::set_repose_param(spec, k);
  const std::string text = experiments::repose_scenario(spec);
  std::vector<std::string> sets{"pairs.soil-soil.bond=parallel", "pairs.soil-soil.bond_contact_radius=0.0045",
                                "pairs.soil-soil.bond_disc_radius=0.003", "pairs.soil-soil.bond_normal_stiffness=1.0e8",
                                "pairs.soil-soil.bond_shear_stiffness=7.0e7", "materials.soil.shear_modulus=600000"};
  sets.push_back("pairs.soil-soil.bond_time=1000");
  const auto late = app::load_scenario_text(text, "repose.toml", sets);
  ASSERT_LT(late.run.end_time, 1000);
  dem::TimeStepReport ts;
  ASSERT_NO_THROW(app::build_simulation(late, 1, &ts));
  // T_R = pi r_min sqrt(rho / G) / (0.1631 nu + 0.8766) with r_min = 0.95 x 3 mm (the test's radii
  // within 5 %), rho 1452, G 0.6 MPa, nu 0.42 (EDEM manual's Rayleigh time); dt = 28 % of it.
  const double tr = M_PI * 0.95 * 0.003 * std::sqrt(1452 / 6e5) / (0.1631 * 0.42 + 0.8766);
  EXPECT_NEAR(ts.rayleigh, tr, 1e-9);
  EXPECT_NEAR(ts.dt, 0.28 * tr, 1e-10);
  EXPECT_EQ(ts.bond_omega, 0.0);
  EXPECT_NE(ts.message.find("bonds not counted: they form after the run's end"), std::string::npos) << ts.message;
  sets.back() = "pairs.soil-soil.bond_time=0.5";  // inside the run: the one-bond bound is checked
  try {
    app::build_simulation(app::load_scenario_text(text, "repose.toml", sets), 1);
    FAIL() << "an unstable bond step was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("one bond: omega_max dt = 1.62 (limit 1.5"), std::string::npos) << e.what();
  }
  // Softer still (G = 0.05 MPa, where the diagnosis widened the soil's range next): 28 % of T_R would
  // leave 4.3 steps per Hertz contact, under the minimum 5, so the automatic step is the contact's
  // fifth. The shortest contact is soil on steel at the test's impact speed sqrt(2 g (gap + H)):
  // t = 2.868 (m*^2 / (R* E*^2 v))^(1/5) (Hertz; Johnson 1985), m* = m, R* = r (the wall rigid).
  sets.back() = "pairs.soil-soil.bond_time=1000";
  sets[5] = "materials.soil.shear_modulus=50000";
  ASSERT_NO_THROW(app::build_simulation(app::load_scenario_text(text, "repose.toml", sets), 1, &ts));
  const double r = 0.95 * 0.003, m = 1452 * 4.0 / 3.0 * M_PI * r * r * r, v = std::sqrt(2 * 9.81 * (0.03 + 0.12));
  const double e_soil = 2 * 5e4 * 1.42, e_steel = 2 * 7e10 * 1.3;
  const double e_eff = 1 / ((1 - 0.42 * 0.42) / e_soil + (1 - 0.3 * 0.3) / e_steel);
  const double tc = 2.868 * std::pow(m * m / (r * e_eff * e_eff * v), 0.2);
  EXPECT_NEAR(ts.contact_time, tc, 1e-9 * tc);
  EXPECT_NEAR(ts.dt, tc / 5, 1e-9 * tc);
  EXPECT_LT(ts.dt, 0.28 * ts.rayleigh);
  EXPECT_TRUE(ts.safe);
  EXPECT_NE(ts.message.find("(automatic: 28 % of the Rayleigh time would leave fewer steps per contact)"), std::string::npos)
      << ts.message;
}

TEST(Scenario, MissingPairIsNamed) {
  std::string t = std::string("[[materials]]\nname = \"clay\"\ndensity = 1800.0\nshear_modulus = 1e6\npoisson = 0.4\n") + kBase;
  t.replace(t.find("material = \"soil\""), 17, "material = \"clay\"");
  try {
    app::build_simulation(app::load_scenario_text(t, "case.toml"), 1);
    FAIL();
  } catch (const app::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("no [[pairs]] entry for materials clay-clay"), std::string::npos) << e.what();
  }
}

// Compared with what the dibble program prints (this test binary also holds a test-only effect).
TEST(Scenario, DocsAreCurrent) {
  std::ifstream f(DIBBLE_SOURCE_DIR "/docs/scenarios.md");
  std::stringstream ss;
  ss << f.rdbuf();
  std::string printed;
  FILE* p = popen(DIBBLE_CLI " docs -", "r");
  ASSERT_NE(p, nullptr);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) printed.append(buf, n);
  EXPECT_EQ(pclose(p), 0);
  EXPECT_EQ(ss.str(), printed) << "regenerate with: build/app/dibble docs docs/scenarios.md";
  EXPECT_NE(printed.find("| `rayleigh_fraction` | float | - | `0.28` | [0.01, 1] |"), std::string::npos);
}

TEST(Scenario, BuiltinsAndExamplesAreValid) {
  EXPECT_NO_THROW(app::load_scenario("builtin:settle"));
  EXPECT_NO_THROW(app::load_scenario("builtin:bench_bed"));
  EXPECT_NO_THROW(app::load_scenario(DIBBLE_SOURCE_DIR "/examples/settle.toml"));
  EXPECT_NO_THROW(app::load_scenario(DIBBLE_SOURCE_DIR "/examples/bonded_cut.toml"));
  for (const char* ex : {"bench_bed_mesh", "bench_dense", "blade_draft", "funnel_discharge"})
    EXPECT_NO_THROW(app::load_scenario(std::string(DIBBLE_SOURCE_DIR "/examples/") + ex + ".toml")) << ex;
}

namespace {
const char* kBody = R"([[bodies]]
name = "blade"
material = "steel"
[[meshes]]
body = "blade"
type = "plate"
size = [0.01, 0.01, 0.0]
)";
}  // namespace

TEST(Scenario, MeshBodiesAreValidated) {
  const std::string base = std::string(kBase) + kBody;
  EXPECT_EQ(error_of(base), "");
  // A mesh naming a body that does not exist, and a file that does not exist.
  std::string e = error_of(base + "[[meshes]]\nbody = \"blades\"\ntype = \"box\"\n");
  EXPECT_NE(e.find("meshes.body = \"blades\" is not a [[bodies]] entry (bodies: blade) (did you mean 'blade'?)"),
            std::string::npos) << e;
  e = error_of(base + "[[meshes]]\nname = \"cad\"\nbody = \"blade\"\ntype = \"file\"\nfile = \"nope.stl\"\n");
  EXPECT_NE(e.find("case.toml:30:8: mesh 'cad': ./nope.stl: mesh file not found"), std::string::npos) << e;
  // A key of another shape, motion keys that do not apply, malformed table rows.
  e = error_of(base + "[[meshes]]\nbody = \"blade\"\ntype = \"box\"\nradius = 0.1\n");
  EXPECT_NE(e.find("meshes[1].radius does not apply to meshes of type 'box' (it applies to: cylinder, funnel)"),
            std::string::npos) << e;
  e = error_of(base, {"bodies.blade.velocity=[1.0, 0.0, 0.0]"});
  EXPECT_NE(e.find("bodies.velocity applies only to motion = \"constant\" (body 'blade' has motion = \"fixed\")"),
            std::string::npos) << e;
  e = error_of(base, {"bodies.blade.motion=table", "bodies.blade.table=[[0.0, 0.0, 0.0, 0.0], [1.0, 2.0]]"});
  EXPECT_NE(e.find("bodies.table row 1 has 2 values; give [t, x, y, z] or [t, x, y, z, rx, ry, rz]"), std::string::npos)
      << e;
  e = error_of(base, {"bodies.blade.motion=table", "bodies.blade.table=[[1.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0]]"});
  EXPECT_NE(e.find("bodies.table times must increase (row 1: t = 0.5 s after 1 s)"), std::string::npos) << e;
  e = error_of(std::string(kBase) + "[[bodies]]\nname = \"lonely\"\nmaterial = \"steel\"\n");
  EXPECT_NE(e.find("body 'lonely' has no [[meshes]]"), std::string::npos) << e;
  e = error_of(base + "[[sensors]]\nname = \"draft\"\ntype = \"body_load\"\nbody = \"blad\"\n");
  EXPECT_NE(e.find("sensors.body = \"blad\" is not a mesh body (bodies: blade) (did you mean 'blade'?)"),
            std::string::npos) << e;
  e = error_of(base, {"meshes.0.type=sphere"});
  EXPECT_NE(e.find("is not allowed: choose one of file, box, cylinder, funnel, jaw, plate"), std::string::npos) << e;
}

TEST(Scenario, MechanismSectionIsValidated) {
  const std::string base = "[mechanism]\nlambda = 1.068\nomega = 1.57\nradius = 0.3\n";
  EXPECT_EQ(error_of(base), "");  // no [domain] needed without particles
  auto sc = app::load_scenario_text(base, "case.toml");
  ASSERT_TRUE(sc.mechanism.has_value());
  EXPECT_NEAR(sc.mechanism->planter.drive.speed, 0.3 * 1.57 / 1.068, 1e-12);
  EXPECT_NEAR(sc.mechanism->end_time, 2 * M_PI / 1.57, 1e-12);  // one revolution by default
  std::string e = error_of(base, {"mechanism.speed=0.5"});
  EXPECT_NE(e.find("mechanism: drive: inconsistent input: lambda = 1.068 but R omega / v gives 0.942"), std::string::npos) << e;
  e = error_of("[mechanism]\nomega = 1.57\n");
  EXPECT_NE(e.find("give two of radius R, omega, speed v and lambda"), std::string::npos) << e;
  e = error_of(base + "hinge_friction = 0.1\n");
  EXPECT_NE(e.find("mechanism.hinge_friction is a parameter of the effect 'jaw_hinge_friction', which is not switched on"),
            std::string::npos) << e;
  e = error_of(base + "effects = [\"spindle_frction\"]\n");
  EXPECT_NE(e.find("'spindle_frction' is not allowed: choose from spindle_friction, jaw_hinge_friction (did you mean "
                   "'spindle_friction'?)"), std::string::npos) << e;
  e = error_of(base + "cam = [[0.0, 0.0], [10.0]]\n");
  EXPECT_NE(e.find("mechanism.cam rows are [phase_deg, opening_deg], not 1 values"), std::string::npos) << e;
  e = error_of(base + "cam = [[10.0, 0.0], [5.0, 20.0]]\n");
  EXPECT_NE(e.find("cam table: disc angles must increase (row 1)"), std::string::npos) << e;
  e = error_of(base + "jaw_mesh = \"missing.stl\"\n");
  EXPECT_NE(e.find("mechanism.jaw_mesh: ./missing.stl: mesh file not found"), std::string::npos) << e;
  EXPECT_NO_THROW(app::load_scenario("builtin:planter"));
}

TEST(Scenario, CouplingNeedsAMechanismAndAMaterial) {
  std::string e = error_of(std::string(kBase) + "[coupling]\nsubsteps = 5\n");
  EXPECT_NE(e.find("[coupling] needs a [mechanism] section to couple"), std::string::npos) << e;
  e = error_of(std::string(kBase) + "[mechanism]\nlambda = 1.068\nomega = 1.57\nradius = 0.3\n[coupling]\nmaterial = \"stel\"\n");
  EXPECT_NE(e.find("coupling.material = \"stel\" is not a material"), std::string::npos) << e;
  EXPECT_NO_THROW(app::load_scenario(DIBBLE_SOURCE_DIR "/examples/planting.toml"));
  EXPECT_NO_THROW(app::load_scenario("builtin:planting"));
}

// Issue #16: inputs that were accepted silently.
TEST(Scenario, DuplicatesAndAFactoryOutsideTheDomainAreRefused) {
  std::string e = error_of(std::string(kBase) + "[[walls]]\nname = \"floor\"\npoint = [0.0, 0.0, 0.01]\nnormal = [0.0, 0.0, -1.0]\nmaterial = \"steel\"\n");
  EXPECT_NE(e.find("case.toml:20:8: wall name 'floor' is used twice"), std::string::npos) << e;
  e = error_of(std::string(kBase) + "[[factories]]\nname = \"f\"\ntype = \"fill\"\nmaterial = \"soil\"\nregion_min = [-0.005, -0.005, 0.011]\n"
               "region_max = [0.005, 0.005, 0.015]\nradius = 0.001\ncount = 10\n");
  EXPECT_NE(e.find("factory name 'f' is used twice"), std::string::npos) << e;
  e = error_of(std::string(kBase) + "[[pairs]]\nmaterials = [\"soil\", \"steel\"]\n[[pairs]]\nmaterials = [\"steel\", \"soil\"]\n");
  EXPECT_NE(e.find("the pair steel-soil is defined twice"), std::string::npos) << e;
  std::string far = kBase;
  far.replace(far.find("region_min = [-0.005, -0.005, 0.001]"), 36, "region_min = [-0.005, -0.005, 0.031]");
  far.replace(far.find("region_max = [0.005, 0.005, 0.01]"), 33, "region_max = [0.005, 0.005, 0.04]");
  e = error_of(far);
  EXPECT_NE(e.find("factory 'f' region [-0.005, -0.005, 0.031] - [0.005, 0.005, 0.04] lies outside the domain"), std::string::npos) << e;
}

// Issue #16: inputs that passed `check` and then allocated without bound.
TEST(Scenario, SizesThatWouldExhaustMemoryAreRefusedBeforeAnyAllocation) {
  const std::string lonely = std::string(kBase) + "[[bodies]]\nname = \"tool\"\nmaterial = \"steel\"\n";
  std::string e = error_of(lonely + "[[meshes]]\nname = \"p\"\nbody = \"tool\"\ntype = \"plate\"\nsize = [0.1, 0.1, 0.0]\nedge = 1e-6\n");
  EXPECT_NE(e.find("case.toml:27:8: mesh 'p' (plate) would have 2e+10 triangles, more than the 2e6 a procedural mesh may have: a "
                   "coarser mesh (a larger edge"),
            std::string::npos) << e;
  EXPECT_EQ(e.find("has no [[meshes]]"), std::string::npos) << e;  // one error, not a second about the body
  e = error_of(lonely + "[[meshes]]\nname = \"c\"\nbody = \"tool\"\ntype = \"cylinder\"\nsegments = 100000\n");
  EXPECT_NE(e.find("mesh 'c' (cylinder) would have 6.37e+09 triangles"), std::string::npos) << e;
  // The documented default resolutions stay allowed.
  EXPECT_EQ(error_of(lonely + "[[meshes]]\nname = \"c\"\nbody = \"tool\"\ntype = \"cylinder\"\n"), "");
  // Particles: a fill of 1e9 (3 TB at 3 KB each) is more than any machine this runs on has.
  e = error_of(kBase, {"factories.f.count=1000000000"});
  EXPECT_NE(e.find("the factories would make about 1e+09 particles (factory 'f': 1e+09), about 3e+03 GB at 3 KB each; this "
                   "machine has"),
            std::string::npos) << e;
  e = error_of(kBase, {"run.output=\"\""});
  EXPECT_NE(e.find("run.output = \"\" must name a file"), std::string::npos) << e;
  e = error_of(std::string(kBase) + "[run]\nend_time = 1.0\ncheckpoint_interval = 1e-9\n");
  EXPECT_NE(e.find("run.checkpoint_interval = 1e-09 s would write 1e+09 checkpoints before run.end_time = 1 s; at most 1000"),
            std::string::npos) << e;
}
