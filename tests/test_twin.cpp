// The twin-experiment harness of issue #8: measurements made by the model with a hidden effect
// switched on (plus Gaussian instrument noise, the stated uncertainty adding the soil's own
// test-to-test scatter, and a nuisance: every test's soil has a wider particle size distribution,
// +-12 % instead of +-10 %, and another packing), then the loop run from the baseline model that
// does not know which: diagnose must rank the hidden effect first and support it, recover its
// strength (within 3 of its standard errors and 25 %), and the model with it must fit to the noise
// level (dibble compare, the model as the mean over 3 packings: chi2/n below 1.5 x the negative
// control's and below 0.6 x the baseline's); without a hidden effect (the negative control,
// nuisance only) nothing may be flagged. Three experiment types (plate penetration, blade draft,
// planting), three hidden effects (soil cohesion, spindle bearing friction, jaw hinge friction).
// Measured: 2.09e4 +- 3.5e3 for 2.5e4 J/m^3, 0.279 +- 0.035 and 0.313 +- 0.026 for 0.3 N m;
// compare chi2/n 1.47 -> 0.71, 1.07 -> 0.53, 1.59 -> 0.56; negative control 0.54 (below 1: the
// stated uncertainty is one value per channel, the soil's scatter is not, so it is conservative).
// All share one working folder: the baseline's runs (beds, replicates, candidate perturbations)
// depend only on the model, so they are made once and reused from the pool.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cli_helpers.h"

namespace {

std::vector<std::string> row(const std::string& csv, int n) {  // the n-th data row's cells
  std::istringstream is(csv);
  std::string line;
  for (int k = 0; k <= n; ++k) std::getline(is, line);
  std::vector<std::string> cells;
  std::stringstream ls(line);
  for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
  return cells;
}

double chi2_per_sample(const std::string& compare_txt) {
  const auto at = compare_txt.find("chi2/n = ");
  return at == std::string::npos ? NAN : std::stod(compare_txt.substr(at + 9));
}

struct Twin {
  const char* truth;   // examples/loop/truth_*.toml
  const char* effect;  // "" = none (negative control)
  const char* pair;
  double strength, tolerance;  // the hidden strength and the recovery tolerance (relative)
};

}  // namespace

TEST(Twin, HiddenEffectsAreFoundAndTheNegativeControlFlagsNothing) {
  const std::string dir = fresh_dir("dibble_twin"), src = DIBBLE_SOURCE_DIR;
  const Twin twins[] = {{"truth_none", "", "", 0, 0},  // first: its chi2/n is the noise level
                        {"truth_cohesion", "sjkr", "soil-soil", 2.5e4, 0.25},
                        {"truth_spindle", "spindle_friction", "mechanism", 0.3, 0.25},
                        {"truth_hinge", "jaw_hinge_friction", "mechanism", 0.3, 0.25}};
  double noise_level = NAN;
  for (const auto& tw : twins) {
    SCOPED_TRACE(tw.truth);
    const std::string meas = dir + "/" + tw.truth + ".toml";
    ASSERT_EQ(run_cli(dir, "synthesize " + src + "/examples/loop/template.toml --model " + src + "/examples/loop/" + tw.truth +
                               ".toml --write " + meas + " --out " + dir + "/truth --jobs 2"),
              0)
        << read_text(dir + "/log.txt");
    const std::string out = dir + "/" + tw.truth;
    ASSERT_EQ(run_cli(dir, "diagnose " + meas + " --out " + dir + "/work --jobs 2 --name found"), 0) << read_text(dir + "/log.txt");
    // One work folder for all: the reports of each twin are moved aside.
    std::filesystem::rename(dir + "/work/diagnose-baseline", out);
    const std::string text = read_text(out + "/diagnosis.txt");
    std::printf("%s\n", text.c_str());
    const auto best = row(read_text(out + "/diagnosis.csv"), 1);
    ASSERT_GE(best.size(), 13u) << text;
    // The baseline compared (the mean over 3 packings; its runs are the same for every twin).
    ASSERT_EQ(run_cli(dir, "compare " + meas + " --out " + dir + "/work --jobs 2"), 0) << read_text(dir + "/log.txt");
    const double before = chi2_per_sample(read_text(dir + "/work/compare-baseline/compare.txt"));
    if (!*tw.effect) {
      noise_level = before;
      EXPECT_EQ(best[12], "0") << text;
      EXPECT_NE(text.find("no missing effect is supported"), std::string::npos) << text;
      EXPECT_FALSE(std::filesystem::exists(out + "/next_model.toml"));
      continue;
    }
    EXPECT_EQ(best[1], tw.effect) << text;
    EXPECT_EQ(best[2], tw.pair) << text;
    EXPECT_EQ(best[12], "1") << text;
    EXPECT_NEAR(std::stod(best[5]) / tw.strength, 1.0, tw.tolerance) << text;
    EXPECT_LT(std::fabs(std::stod(best[5]) - tw.strength), 3 * std::stod(best[13])) << text;  // 3 standard errors
    // The model with the found effect, compared again: the error falls to the noise level.
    ASSERT_TRUE(std::filesystem::exists(out + "/next_model.toml"));
    ASSERT_EQ(run_cli(dir, "compare " + meas + " --model " + out + "/next_model.toml --out " + dir + "/work --jobs 2"), 0)
        << read_text(dir + "/log.txt");
    const double after = chi2_per_sample(read_text(dir + "/work/compare-found/compare.txt"));
    std::filesystem::rename(dir + "/work/compare-found", out + "/compare-found");
    std::printf("%s: chi2/n %.3g -> %.3g\n", tw.truth, before, after);
    EXPECT_LT(after, 1.5 * noise_level);
    EXPECT_LT(after, 0.6 * before);
  }
}
