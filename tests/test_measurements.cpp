// Measurement files (issue #8's input): what a good file holds, and that every kind of mistake is
// reported with its file, line and what is allowed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "cli_helpers.h"
#include "measurements.h"
#include "scenario.h"

using namespace dibble::app;
using namespace dibble::loop;

namespace {
std::string errors_of(const std::string& dir, const std::string& text) {
  const std::string p = dir + "/m.toml";
  std::ofstream(p) << text;
  try {
    load_measurements(p);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Measurements, ShippedSeedFileAndSeriesFromACsv) {
  const auto exps = load_measurements(std::string(DIBBLE_SOURCE_DIR) + "/examples/measurements_seed.toml");
  ASSERT_EQ(exps.size(), 2u);
  EXPECT_EQ(exps[0].scalars[0].channel, "repose_angle");
  EXPECT_EQ(exps[0].scalars[0].value, 36.23);
  EXPECT_EQ(exps[1].scalars[0].value, 20.46e3);
  const std::string dir = fresh_dir("dibble_measurements");
  std::ofstream(dir + "/torque.csv") << "# t [s], torque [N m]\n5.0,0.0\n5.1,1.5\n5.2,3.0\n";
  std::ofstream(dir + "/m.toml") << R"([[experiments]]
name = "plant-a"
type = "planting"
scenario = "builtin:planting"
conditions = { "mechanism.lambda" = 1.1 }
[[experiments.series]]
channel = "drive_torque"
unit = "N m"
uncertainty = 0.2
file = "torque.csv"
[[experiments.scalars]]
channel = "hole_depth"
value = 0.08
uncertainty = 0.005
unit = "m"
)";
  const auto p = load_measurements(dir + "/m.toml");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].conditions, (std::vector<std::string>{"mechanism.lambda=1.1"}));
  EXPECT_EQ(p[0].series[0].t, (std::vector<double>{5.0, 5.1, 5.2}));
  EXPECT_EQ(p[0].series[0].values, (std::vector<double>{0.0, 1.5, 3.0}));
  ASSERT_EQ(run_cli(dir, "measurements " + dir + "/m.toml"), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("drive_torque: 3 points"), std::string::npos);
}

TEST(Measurements, MistakesNameFileLineAndWhatIsAllowed) {
  const std::string dir = fresh_dir("dibble_measurements_bad");
  std::string e = errors_of(dir, "[[experiments]]\nname = \"a\"\ntype = \"repose\"\nscenaro = \"x\"\n"
                                 "[[experiments.scalars]]\nchannel = \"repose_angle\"\nvalue = 36.0\nuncertainty = 0.5\nunit = \"deg\"\n");
  EXPECT_NE(e.find("m.toml:4: unknown key 'scenaro' in [[experiments]] (did you mean 'scenario'?)"), std::string::npos) << e;
  e = errors_of(dir, "[[experiments]]\nname = \"a\"\ntype = \"repose\"\n[[experiments.scalars]]\nchannel = \"repose_angle\"\n"
                     "value = 36.0\nuncertainty = 0.5\nunit = \"rad\"\n");
  EXPECT_NE(e.find("channel 'repose_angle' has unit \"rad\"; it is measured in \"deg\""), std::string::npos) << e;
  e = errors_of(dir, "[[experiments]]\nname = \"a\"\ntype = \"repos\"\n");
  EXPECT_NE(e.find("experiments.type = \"repos\" is not one of"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'repose'"), std::string::npos) << e;
  e = errors_of(dir, "[[experiments]]\nname = \"a\"\ntype = \"shear\"\n[[experiments.scalars]]\nchannel = \"cohesoin\"\n"
                     "value = 1.0\nunit = \"Pa\"\n");
  EXPECT_NE(e.find("channel 'cohesoin' is not one of the shear experiment's"), std::string::npos) << e;
  e = errors_of(dir, "[[experiments]]\nname = \"a\"\ntype = \"shear\"\n[[experiments.scalars]]\nchannel = \"cohesion\"\n"
                     "value = 1.0\nunit = \"Pa\"\n");
  EXPECT_NE(e.find("uncertainty must be a finite number > 0"), std::string::npos) << e;
  e = errors_of(dir, "[[experiments]]\nname = \"a\"\ntype = \"planting\"\nscenario = \"s.toml\"\n[[experiments.series]]\n"
                     "channel = \"draft\"\nunit = \"N\"\nuncertainty = 1.0\nt = [0.0, 0.2, 0.1]\nvalues = [1.0, 2.0, 3.0]\n");
  EXPECT_NE(e.find("series 'draft': times must increase"), std::string::npos) << e;
  e = errors_of(dir, "[[experiments]]\nname = \"a\"\ntype = \"planting\"\n[[experiments.scalars]]\nchannel = \"draft\"\n"
                     "value = 1.0\nuncertainty = 1.0\nunit = \"N\"\n");
  EXPECT_NE(e.find("channel 'draft' is a time series"), std::string::npos) << e;
  const std::string series = "[[experiments]]\nname = \"a\"\ntype = \"planting\"\nscenario = \"s.toml\"\n[[experiments.series]]\n"
                             "channel = \"draft\"\nunit = \"N\"\nuncertainty = 1.0\nt = [0.0, 0.1]\nvalues = [1.0, 2.0]\n";
  e = errors_of(dir, series + "repeatability = 0.5\nrepeatability_dof = 0\n");
  EXPECT_NE(e.find("series 'draft': repeatability_dof must be a number > 0 (the degrees of freedom"), std::string::npos) << e;
  e = errors_of(dir, series + "repeatability_dof = 4\n");
  EXPECT_NE(e.find("repeatability_dof without a repeatability"), std::string::npos) << e;
  e = errors_of(dir, "experiments = [1, 2]\n");  // was "OK, 0 experiments"
  EXPECT_NE(e.find("m.toml:1: experiments must be tables ([[experiments]] with name, type, ...), not integers"), std::string::npos) << e;
  e = errors_of(dir, "[[experiments]]\nname = \"a\"\ntype = \"shear\"\nconditions = 5\n[[experiments.scalars]]\nchannel = \"cohesion\"\n"
                     "value = 1.0\nuncertainty = 1.0\nunit = \"Pa\"\n");  // was dropped silently
  EXPECT_NE(e.find("m.toml:4: experiments.conditions must be a table of overrides"), std::string::npos) << e;
  std::ofstream(dir + "/s.csv") << "t,force\n0.0,1.0\nnan,2.0\n0.3,1.0\n";  // the nan row was skipped as a header
  e = errors_of(dir, "[[experiments]]\nname = \"a\"\ntype = \"penetration\"\n[[experiments.series]]\nchannel = \"force\"\nunit = \"N\"\n"
                     "uncertainty = 1.0\nfile = \"s.csv\"\n");
  EXPECT_NE(e.find("s.csv:3: 'nan,2.0': every time and value must be a finite number"), std::string::npos) << e;
  e = errors_of(dir, "[[experiments]\n");
  EXPECT_NE(e.find("m.toml:1:"), std::string::npos) << e;
}

// A file written back (dibble synthesize) names its scenarios so that it runs from another folder.
TEST(Measurements, WrittenElsewhereTheyNameTheSameScenario) {
  const std::string a = fresh_dir("dibble_measurements_a"), b = fresh_dir("dibble_measurements_b");
  std::ofstream(a + "/m.toml") << "[[experiments]]\nname = \"p\"\ntype = \"penetration\"\nscenario = \"s.toml\"\n"
                                  "[[experiments.scalars]]\nchannel = \"peak_force\"\nvalue = 1.0\nuncertainty = 0.1\nunit = \"N\"\n";
  const auto ex = load_measurements(a + "/m.toml");
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_EQ(ex[0].scenario, a + "/s.toml");
  std::ofstream(b + "/m.toml") << measurements_toml(ex, "moved");
  const auto back = load_measurements(b + "/m.toml");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].scenario, a + "/s.toml");
  EXPECT_EQ(back[0].kind, ex[0].kind);  // the same registered type
}

// The seed end to end (issue #19): its lab tests at the planting's particle size and its planting
// results in one file; every channel is one its type has, every scenario loads (dibble measurements).
TEST(Measurements, TheSeedsLabAndPlantingResultsInOneFile) {
  const std::string file = std::string(DIBBLE_SOURCE_DIR) + "/examples/seed/measurements.toml";
  const auto ex = load_measurements(file);
  ASSERT_EQ(ex.size(), 6u);
  EXPECT_EQ(ex[0].scalars[0].value, 36.23);
  // The shear test as its four peaks, each on the seed's line C + sigma tan(phi) (C = 20.46 kPa,
  // phi = 15.64 deg) at its normal stress.
  const double stresses[] = {100e3, 200e3, 300e3, 400e3};
  for (size_t k = 1; k <= 4; ++k) {
    ASSERT_EQ(ex[k].scalars.size(), 1u) << ex[k].name;
    EXPECT_EQ(ex[k].scalars[0].channel, "peak_shear_stress");
    EXPECT_NEAR(ex[k].scalars[0].value, 20.46e3 + stresses[k - 1] * std::tan(15.64 * M_PI / 180), 1.0) << ex[k].name;
  }
  EXPECT_EQ(ex[5].scalars[0].channel, "interface_speed_lowest");
  EXPECT_EQ(ex[5].scalars[0].value, 0.10279);
  EXPECT_EQ(ex[5].scalars[1].value, 0.26138);
  EXPECT_EQ(ex[5].scalars[2].value, -0.00187);
  for (const auto& e : ex)
    for (const auto& s : e.scalars) EXPECT_GT(s.uncertainty, 0) << e.name << " " << s.channel;
  // The lab tests run at the planting's 3 mm particles (test parameters through test.NAME).
  for (size_t k = 0; k <= 4; ++k)
    EXPECT_NE(std::find(ex[k].conditions.begin(), ex[k].conditions.end(), "test.radius=0.003"), ex[k].conditions.end()) << ex[k].name;
  const std::string dir = fresh_dir("dibble_measurements_seed");
  ASSERT_EQ(run_cli(dir, "measurements " + file), 0) << read_text(dir + "/log.txt");
}

// --only picks experiments of a file by name; a name the file lacks is refused before any run,
// with the names it has.
TEST(Measurements, OnlyNamesExperimentsTheFileHas) {
  const std::string dir = fresh_dir("dibble_measurements_only");
  const std::string file = std::string(DIBBLE_SOURCE_DIR) + "/examples/seed/measurements.toml";
  EXPECT_NE(run_cli(dir, "compare " + file + " --only direct-shear-100kPa,shear --out " + dir + "/w"), 0);
  const std::string log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("--only shear: "), std::string::npos) << log;
  EXPECT_NE(log.find("(it has: repose-seed, direct-shear-100kPa, direct-shear-200kPa, direct-shear-300kPa, direct-shear-400kPa, planting-seed)"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(dir + "/w/runs"));
}
