// `dibble recalibrate --replicates K` (issue #19): each design point runs on K packings and the
// surfaces are fitted to their mean, as the seed ran each of its design points 3 times. On the
// declared punch test of examples/custom_experiment (a bed made by a factory: packing k is the
// factory seed + 1000 k): design.csv holds every packing and the mean fitted; the mean is the
// packings' mean at every sample, the packings are distinct soils, packing 0 is the run a plain
// recalibration makes, the verification reuses the correction runs at the optimum and is judged
// as the check judged them (the mean, with the design's point-mean noise), and a count below 1 is
// refused before anything runs.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cli_helpers.h"
#include "noise_model.h"
#include "rng.h"
#include "runs.h"

namespace {

const std::string kDir = std::string(DIBBLE_SOURCE_DIR) + "/examples/custom_experiment";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> c;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
  return c;
}

// design.csv as (point, packing, experiment, channel, sample) -> value.
using Key = std::tuple<std::string, std::string, std::string, std::string, std::string>;
std::map<Key, double> design_values(const std::string& file) {
  std::stringstream in(read_text(file));
  std::string line;
  std::getline(in, line);
  const auto head = split(line);
  EXPECT_EQ(head.front(), "point");
  std::map<Key, double> v;
  while (std::getline(in, line)) {
    const auto c = split(line);
    const size_t n = c.size();
    v[{c[0], c[1], c[n - 4], c[n - 3], c[n - 2]}] = std::stod(c[n - 1]);
  }
  return v;
}

// overlay.csv as (experiment, channel, sample index) -> (model, sigma).
std::map<std::tuple<std::string, std::string, std::string>, std::pair<double, double>> overlay_rows(const std::string& file) {
  std::stringstream in(read_text(file));
  std::string line;
  std::getline(in, line);
  std::map<std::tuple<std::string, std::string, std::string>, std::pair<double, double>> v;
  std::map<std::pair<std::string, std::string>, int> index;
  while (std::getline(in, line)) {
    const auto c = split(line);  // experiment,channel,unit,phase,t,measured,model,sigma
    const int i = index[{c[0], c[1]}]++;
    v[{c[0], c[1], std::to_string(i)}] = {std::stod(c[6]), std::stod(c[7])};
  }
  return v;
}

}  // namespace

TEST(RecalibrateReplicates, DesignPointsAreTheMeanOfTheirPackings) {
  const std::string dir = fresh_dir("dibble_recal_replicates");
  const std::string common = " --out " + dir + "/loop --jobs 2 --no-scatter --model " + kDir +
                             "/with_cohesion.toml --fit pairs.soil-soil.cohesion_energy_density=1e4:4e4";
  const std::string m = kDir + "/template.toml";
  ASSERT_EQ(run_cli(dir, "recalibrate " + m + common + " --replicates 2 --correct 1 --name two"), 0) << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("3 points per experiment, each the mean of 2 packings"), std::string::npos)
      << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("the recalibrated model: the mean of its 2 packings"), std::string::npos);
  ASSERT_EQ(run_cli(dir, "recalibrate " + m + common + " --name one"), 0) << read_text(dir + "/log.txt");
  const auto two = design_values(dir + "/loop/recalibrate-two/design.csv");
  const auto one = design_values(dir + "/loop/recalibrate-one/design.csv");
  size_t samples = 0, differ = 0;
  for (const auto& [k, mean] : two) {
    const auto& [point, packing, e, ch, i] = k;
    if (packing != "mean") continue;
    ++samples;
    const double a = two.at({point, "0", e, ch, i}), b = two.at({point, "1", e, ch, i});
    ASSERT_FALSE(two.count({point, "2", e, ch, i})) << "a third packing of point " << point;
    if (std::isfinite(a) && std::isfinite(b)) {
      EXPECT_NEAR(mean, 0.5 * (a + b), 1e-9 * (1 + std::fabs(mean))) << point << " " << e << "/" << ch << "[" << i << "]";
      if (std::fabs(a - b) > 1e-6 * (1 + std::fabs(a))) ++differ;
    }
    // Packing 0 is the plain recalibration's run (the same soil, the same pool entry).
    EXPECT_EQ(one.at({point, "0", e, ch, i}), a) << point << " " << e << "/" << ch << "[" << i << "]";
    EXPECT_EQ(one.at({point, "mean", e, ch, i}), a);
  }
  EXPECT_GT(samples, 30u);
  EXPECT_GT(differ, samples / 4) << "the second packing gives the same soil as the first";
  EXPECT_NE(read_text(dir + "/loop/recalibrate-two/model.toml").find("design points the mean of 2 packings"), std::string::npos);
  // The correction runs at the optimum (2 packings each) and the verification there are runs the
  // pool already holds (here the optimum is a design point: the measurements are zeros, the
  // cohesion at its lower end): found under their other variant names, none made twice.
  const std::string corrections = read_text(dir + "/loop/recalibrate-two/corrections.csv");
  EXPECT_NE(corrections.find("\n0,"), std::string::npos) << corrections;
  std::map<std::string, std::vector<std::string>> by_content;  // the id's hash -> folders
  for (const auto& f : std::filesystem::directory_iterator(dir + "/loop/runs/cases")) {
    const std::string n = f.path().filename().string();
    by_content[n.substr(n.rfind('-') + 1)].push_back(n);
  }
  EXPECT_GE(by_content.size(), 6u);  // the design's 3 points x 2 packings at least
  for (const auto& [hash, folders] : by_content)
    EXPECT_EQ(folders.size(), 1u) << "the same run made twice: " << folders.front() << " and " << folders.back();
  // The closing table (and the ledger) judge what the check judged: the model at the optimum as the
  // mean of its 2 packings (the correction runs there: none made twice, above), each sample's sigma
  // the stated one (the plain recalibration's, which under --no-scatter adds nothing) and the noise
  // of a 2-packing mean, recomputed here from design.csv: the pooled within-point variance (each
  // point's pair: (a - b)^2 / 2, 1 degree of freedom) over 2.
  const auto fitted = overlay_rows(dir + "/loop/recalibrate-two/overlay.csv");
  const auto stated = overlay_rows(dir + "/loop/recalibrate-one/overlay.csv");
  ASSERT_EQ(fitted.size(), stated.size());
  size_t checked = 0, widened = 0;
  for (const auto& [where, row] : fitted) {
    const auto& [e, ch, i] = where;
    double ss = 0;
    int points = 0;
    for (const std::string p : {"0", "1", "2"}) {
      const double a = two.at({p, "0", e, ch, i}), b = two.at({p, "1", e, ch, i});
      if (std::isfinite(a) && std::isfinite(b)) ss += 0.5 * (a - b) * (a - b), ++points;
    }
    if (points < 3) continue;
    ++checked;
    const double s_stated = stated.at(where).second, of_mean2 = ss / points / 2;
    EXPECT_NEAR(row.second, std::sqrt(s_stated * s_stated + of_mean2), 1e-6 * row.second) << e << "/" << ch << "[" << i << "]";
    widened += of_mean2 > 0.01 * s_stated * s_stated;
  }
  EXPECT_GT(checked, 15u);  // the samples where every point's packings are finite
  EXPECT_GT(widened, checked / 4) << "the packings' noise adds nothing to the stated sigma: the check above tells nothing";
}

TEST(RecalibrateReplicates, ACountBelowOneIsRefusedBeforeAnyRun) {
  const std::string dir = fresh_dir("dibble_recal_replicates_bad");
  const int rc = run_cli(dir, "recalibrate " + kDir + "/template.toml --out " + dir + "/loop --model " + kDir +
                                  "/with_cohesion.toml --fit pairs.soil-soil.cohesion_energy_density=1e4:4e4 --replicates 0");
  EXPECT_TRUE(rc > 0 && rc < 128) << "exit code " << rc << " (an error, not a signal)";  // CLI11's validation error: 105
  EXPECT_NE(read_text(dir + "/log.txt").find("--replicates: Value 0 not in range 1 to 100"), std::string::npos) << read_text(dir + "/log.txt");
  EXPECT_FALSE(std::filesystem::exists(dir + "/loop/runs"));
}

// The noise a fit to design points' means allows for (loop/runs.h: point_mean_scatter): the pooled
// within-point spread (one-way ANOVA's error mean square) over sqrt(n). Exact on a small case,
// then on synthetic packings of known noise.
TEST(RecalibrateReplicates, TheNoiseOfAPointsMeanIsThePooledSpreadOverRootN) {
  using dibble::loop::Response;
  auto response = [](double y) {
    dibble::loop::ChannelResult c;
    c.experiment = "e", c.channel = "peak", c.t = {0}, c.measured = {0}, c.sigma = {1}, c.model = {y};
    return Response{c};
  };
  // Point 0: 1, 3 (mean 2); point 1: 10, 14 (mean 12); point 2: one finite value, no spread.
  // ss = 1 + 1 + 4 + 4 = 10 over 2 degrees of freedom: s^2 = 5, a mean of 2: sqrt(5 / 2).
  const std::vector<Response> runs{response(1), response(3), response(10), response(14), response(7), response(NAN)};
  dibble::loop::Scatter dof;
  const auto s = dibble::loop::point_mean_scatter(runs, {0, 0, 1, 1, 2, 2}, 3, &dof);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(s[0][0], std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(dof[0][0], 2.0);
  // One packing per point: no estimate.
  EXPECT_TRUE(dibble::loop::point_mean_scatter({response(1), response(2)}, {0, 1}, 2).empty());
  // 9 points x 3 packings, each point its own level, the packings' noise sigma = 2: the estimate
  // of sigma / sqrt(3) has 18 degrees of freedom (s^2 / sigma^2 ~ chi2(18) / 18: 99.9 % within
  // [0.29, 2.34], so s / sigma within [0.54, 1.53]).
  dibble::Rng rng(11);
  std::vector<Response> syn;
  std::vector<size_t> point_of;
  for (size_t p = 0; p < 9; ++p)
    for (int k = 0; k < 3; ++k) syn.push_back(response(100.0 * p + 2.0 * dibble::loop::gaussian(rng))), point_of.push_back(p);
  const auto e = dibble::loop::point_mean_scatter(syn, point_of, 9, &dof);
  EXPECT_DOUBLE_EQ(dof[0][0], 18.0);
  EXPECT_GT(e[0][0], 0.54 * 2 / std::sqrt(3.0));
  EXPECT_LT(e[0][0], 1.53 * 2 / std::sqrt(3.0));
}
