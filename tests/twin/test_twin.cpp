// The twin experiments of the loop, small and honest enough for CI (the battery of many seeds and
// hidden effects is bench/diagnose_battery.sh, its results in docs/loop.md): measurements made
// by the model with a hidden difference (a missing effect, a mechanism effect, a mis-calibrated
// parameter: soil-soil friction 0.51 where the model has 0.4, or none), Gaussian instrument noise, the stated uncertainty adding the soil's own
// test-to-test scatter with its correlation time, and a nuisance: every test's soil another packing,
// with a seed of its own per twin (a systematic nuisance, a wider size distribution, is no null:
// the diagnosis sees it, as soil-soil friction; the battery has it as an effect outside the
// candidates).
// The loop starts from the baseline model, which knows none of it. dibble diagnose (9 of the 15
// candidates, below) must:
//   - on the negative control: select nothing and say the residual is noise ("NOTHING MISSING");
//   - on the jaw hinge friction (a strong signal): select it first, its interval holding the
//     hidden value, and call it EXPLAINED;
//   - on the soil cohesion: select a cohesive effect between the soil's particles first (sjkr or
//     dmt, alike in these tests), never say UNEXPLAINED;
// and the model it proposes, compared again (the mean over 3 packings), must cut chi2/n by 40 %
// (the mechanism's to twice the negative control's level). What the CI twins measured, and the
// DEM battery's weaker cases (a friction change, confusion among similar candidates, false alarms
// with all 15 candidates), are in docs/loop.md. All share one working folder: the baseline's runs
// (beds, replicates, probes) depend only on the model and are made once.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "../cli_helpers.h"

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
  std::string name;
  std::string sets;      // the hidden difference, for every experiment (TOML array items)
  std::string planting;  // ... for the planting experiment only
  std::string kind, effect, pair, param;  // the candidate expected first ("" kind: none)
  double value;
};

// The truth model file: the hidden difference plus the nuisance, another packing (seed `seed`).
std::string truth_file(const std::string& dir, const Twin& t, int seed) {
  const std::string path = dir + "/" + t.name + "_truth.toml", s = "\"factories.soil.seed=" + std::to_string(seed) + "\"";
  std::ofstream(path) << "name = \"truth-" << t.name << "\"\nsets = [" << t.sets << "]\n[by_type]\npenetration = [" << s
                      << "]\nblade = [" << s << "]\nplanting = [" << t.planting << (t.planting.empty() ? "" : ", ") << s << "]\n";
  return path;
}

}  // namespace

TEST(Twin, HiddenDifferencesAreFoundAndTheNegativeControlFlagsNothing) {
  const std::string dir = fresh_dir("dibble_twin"), src = DIBBLE_SOURCE_DIR;
  const Twin twins[] = {
      {"none", "", "", "", "", "", "", 0},  // first: its chi2/n is the noise level
      {"cohesion", "'pairs.soil-soil.extras=[\"sjkr\"]', \"pairs.soil-soil.cohesion_energy_density=3.3e4\"", "", "effect", "sjkr",
       "soil-soil", "cohesion_energy_density", 3.3e4},
      {"hinge", "", "'mechanism.effects=[\"jaw_hinge_friction\"]', \"mechanism.hinge_friction=0.35\"", "mechanism", "jaw_hinge_friction",
       "mechanism", "hinge_friction", 0.35},
  };
  double noise_level = NAN;
  int seed = 91;
  for (const auto& tw : twins) {
    SCOPED_TRACE(tw.name);
    ++seed;  // each twin its own nuisance packing and instrument noise
    const std::string meas = dir + "/" + tw.name + ".toml";
    ASSERT_EQ(run_cli(dir, "synthesize " + src + "/examples/loop/template.toml --model " + truth_file(dir, tw, seed) + " --write " + meas +
                               " --out " + dir + "/truth --jobs 2 --noise-seed " + std::to_string(seed)),
              0)
        << read_text(dir + "/log.txt");
    const std::string out = dir + "/" + tw.name;
    // The candidates of CI: cohesion and adhesion on both pairs, soil plasticity, the mechanism
    // effects, the friction of both pairs (11 of the 15; the battery tries all).
    ASSERT_EQ(run_cli(dir, "diagnose " + meas + " --out " + dir + "/work --jobs 2 --name found --candidates "
                           "'sjkr,dmt,hysteresis on soil-soil,mechanism,friction'"),
              0)
        << read_text(dir + "/log.txt");
    std::filesystem::rename(dir + "/work/diagnose-baseline", out);  // one work folder for all: reports moved aside
    const std::string text = read_text(out + "/diagnosis.txt");
    std::printf("%s\n", text.c_str());
    const std::string verdict = text.substr(text.rfind("\n\n") + 2);
    const auto best = row(read_text(out + "/diagnosis.csv"), 1);
    ASSERT_GE(best.size(), 19u) << text;
    ASSERT_EQ(run_cli(dir, "compare " + meas + " --out " + dir + "/work --jobs 2"), 0) << read_text(dir + "/log.txt");
    const double before = chi2_per_sample(read_text(dir + "/work/compare-baseline/compare.txt"));
    if (tw.kind.empty()) {
      noise_level = before;
      EXPECT_EQ(best[17], "0") << text;
      EXPECT_EQ(verdict.rfind("NOTHING MISSING", 0), 0u) << text;
      // ... and that stands when checked by the mean of the model's 6 packings (the scatter's runs).
      EXPECT_NE(verdict.find(". Checked by the mean of the model's 6 packings: chi2 = "), std::string::npos) << text;
      EXPECT_NE(read_text(out + "/check.txt").find("the model's mean over 6 packings"), std::string::npos);
      EXPECT_FALSE(std::filesystem::exists(out + "/next_model.toml"));
      continue;
    }
    // rank,kind,effect,pair,parameter,unit,base,value,lower,upper,upper_open,range_lo,range_hi,widenings,at_limit,delta_chi2,p_alone,selected,step
    EXPECT_EQ(best[17], "1") << text;
    EXPECT_EQ(best[18], "1") << text;
    EXPECT_EQ(verdict.find("UNEXPLAINED"), std::string::npos) << text;
    if (tw.kind == "mechanism") {  // a strong signal: found, its interval holding the hidden value
      EXPECT_EQ(best[2], tw.effect) << text;
      EXPECT_LE(std::stod(best[8]), tw.value) << text;
      EXPECT_GE(std::stod(best[9]), tw.value) << text;
      EXPECT_EQ(verdict.rfind("EXPLAINED", 0), 0u) << text;
    } else {
      // Soil cohesion: a cohesive effect between the soil's particles (sjkr or dmt: in these
      // tests the two forms look alike, and the data prefer either by a few units of chi2).
      EXPECT_TRUE(best[2] == "sjkr" || best[2] == "dmt") << text;
      EXPECT_EQ(best[3], tw.pair) << text;
    }
    ASSERT_TRUE(std::filesystem::exists(out + "/next_model.toml"));
    ASSERT_EQ(run_cli(dir, "compare " + meas + " --model " + out + "/next_model.toml --out " + dir + "/work --jobs 2"), 0)
        << read_text(dir + "/log.txt");
    const double after = chi2_per_sample(read_text(dir + "/work/compare-found/compare.txt"));
    std::filesystem::rename(dir + "/work/compare-found", out + "/compare-found");
    std::printf("%s: chi2/n %.3g -> %.3g (noise level %.3g)\n", tw.name.c_str(), before, after, noise_level);
    EXPECT_LT(after, 0.6 * before);
    if (tw.kind == "mechanism") {
      EXPECT_LT(after, 2 * noise_level);
    }
    if (tw.name != "cohesion") continue;
    // recalibrate: the cohesion of a model that has the effect, fitted on its 3-level design near
    // the hidden value, and the recalibrated model fitting at the noise level. (Its profile interval
    // does not hold the design runs' own noise, so it is not asserted to cover the truth: docs/loop.md.)
    std::ofstream(dir + "/with_cohesion.toml") << "name = \"with-cohesion\"\nsets = ['pairs.soil-soil.extras=[\"sjkr\"]']\n";
    ASSERT_EQ(run_cli(dir, "recalibrate " + meas + " --model " + dir + "/with_cohesion.toml --out " + dir +
                               "/work --jobs 2 --fit pairs.soil-soil.cohesion_energy_density=1.5e4:5e4"),
              0)
        << read_text(dir + "/log.txt");
    const auto iv = row(read_text(dir + "/work/recalibrate-with-cohesion-recal/intervals.csv"), 1);
    ASSERT_EQ(iv.size(), 6u);
    const double recal = chi2_per_sample(read_text(dir + "/work/recalibrate-with-cohesion-recal/compare.txt"));
    std::printf("recalibrated cohesion %s [%s, %s] (hidden %g), chi2/n %.3g\n", iv[1].c_str(), iv[2].c_str(), iv[3].c_str(), tw.value, recal);
    EXPECT_NEAR(std::stod(iv[1]) / tw.value, 1.0, 0.4);
    EXPECT_LT(recal, 0.8 * before);
  }
}
