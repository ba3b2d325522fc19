// The model scatter kept with the beds (loop/runs.h: model_scatter, ensemble_response): a compare
// of one experiment keeps the scatter of the others already kept (a planting diagnosis after the
// lab tests' compare does not make theirs again), a later compare of all of them reads it, and
// compare's mean of 3 packings has the uncertainty
//   sigma^2 = stated^2 + ((n - 1) s_own^2 + 5 s_kept^2) / (n + 4) / n,   n = 3,
// s_own the 3 packings' spread, s_kept the 6 packings'. Checked against the angles each run wrote
// (repose.csv): two small repose tests (0.06 kg of 3 mm soil, about 300 particles).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_helpers.h"

namespace {

const char* kHeaps = R"(
[[experiments]]
name = "heap-a"
type = "repose"
conditions = { "test.radius" = 0.003, "test.diameter" = 0.12, "test.height" = 0.12, "test.outlet" = 0.06, "test.gap" = 0.03, "test.ke_threshold" = 2.7e-9, "test.mass" = 0.06, "test.fill_time" = 0.5, "test.settle_max" = 1.0, "pairs.soil-soil.bond_time" = 1000.0 }
[[experiments.scalars]]
channel = "repose_angle"
value = 30
uncertainty = 0.5
unit = "deg"

[[experiments]]
name = "heap-b"
type = "repose"
conditions = { "test.radius" = 0.003, "test.diameter" = 0.12, "test.height" = 0.12, "test.outlet" = 0.06, "test.gap" = 0.03, "test.ke_threshold" = 2.7e-9, "test.mass" = 0.06, "test.fill_time" = 0.5, "test.settle_max" = 1.0, "test.seed" = 5, "pairs.soil-soil.bond_time" = 1000.0 }
[[experiments.scalars]]
channel = "repose_angle"
value = 30
uncertainty = 0.5
unit = "deg"
)";

// experiment -> (replicate id "base", "rep1", ... -> the angle its run wrote).
std::map<std::string, std::map<std::string, double>> angles(const std::string& cases) {
  std::map<std::string, std::map<std::string, double>> out;
  for (const auto& f : std::filesystem::directory_iterator(cases)) {
    const std::string n = f.path().filename().string();  // heap-a.rep1-HASH
    std::stringstream in(read_text(f.path().string() + "/repose.csv"));
    std::string head, row;
    std::getline(in, head);
    std::getline(in, row);
    const size_t a = row.find(',', row.find(',') + 1);  // replicate,seed,angle,...
    const std::string variant = n.substr(n.find('.') + 1, n.rfind('-') - n.find('.') - 1);
    out[n.substr(0, n.find('.'))][variant] = std::stod(row.substr(a + 1));
  }
  return out;
}

double variance(const std::vector<double>& x) {
  double m = 0, s = 0;
  for (double v : x) m += v / x.size();
  for (double v : x) s += (v - m) * (v - m);
  return s / (x.size() - 1);
}

}  // namespace

TEST(KeptScatter, OtherExperimentsStayAndCompareRefinesItsSpreadWithIt) {
  const std::string dir = fresh_dir("dibble_kept_scatter");
  std::ofstream(dir + "/m.toml") << kHeaps;
  const std::string common = " --model " + std::string(DIBBLE_SOURCE_DIR) + "/examples/seed/bonded_soil.toml --out " + dir +
                             "/w --jobs 2";
  ASSERT_EQ(run_cli(dir, "compare " + dir + "/m.toml --only heap-a" + common), 0) << read_text(dir + "/log.txt");
  ASSERT_EQ(run_cli(dir, "compare " + dir + "/m.toml --only heap-b" + common), 0) << read_text(dir + "/log.txt");
  const std::string kept = read_text(dir + "/w/beds/scatter-6runs.csv");
  EXPECT_NE(kept.find("\nheap-a,repose_angle,0,"), std::string::npos) << kept;
  EXPECT_NE(kept.find("\nheap-b,repose_angle,0,"), std::string::npos) << kept;
  ASSERT_EQ(run_cli(dir, "compare " + dir + "/m.toml" + common), 0) << read_text(dir + "/log.txt");
  const std::string log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("model scatter: from"), std::string::npos) << log;
  EXPECT_EQ(log.find("replicate packings (factory seeds"), std::string::npos) << "the kept scatter was made again:\n" << log;
  // The overlay's sigma from the runs' own angles.
  const auto a = angles(dir + "/w/runs/cases");
  std::stringstream ov(read_text(dir + "/w/compare-seed-bonded-handpicked/overlay.csv"));
  std::string line;
  std::getline(ov, line);
  int rows = 0;
  while (std::getline(ov, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    ASSERT_EQ(c.size(), 8u) << line;
    const auto& r = a.at(c[0]);
    ASSERT_EQ(r.size(), 6u) << c[0];
    const std::vector<double> own{r.at("base"), r.at("rep1"), r.at("rep2")};
    std::vector<double> all;
    for (const auto& [v, x] : r) all.push_back(x);
    const double pooled = (2 * variance(own) + 5 * variance(all)) / 7;
    // (repose.csv holds 6 digits: 2e-4 deg; the 3 packings' spread alone or the kept one alone would
    // move sigma by more than 5e-3 deg where the two variances differ by 0.1 deg^2, checked below)
    EXPECT_NEAR(std::stod(c[6]), (own[0] + own[1] + own[2]) / 3, 2e-4) << line;  // the mean of 3
    EXPECT_NEAR(std::stod(c[7]), std::sqrt(0.25 + pooled / 3), 2e-4) << line;    // its sigma
    EXPECT_GT(std::fabs(variance(own) - variance(all)), 0.1) << "the two spreads coincide: the test cannot tell them apart";
    ++rows;
  }
  EXPECT_EQ(rows, 2);
}
