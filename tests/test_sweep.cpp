// Designs of experiments and the campaign machinery behind `dibble sweep`.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "cli_helpers.h"
#include "design.h"
#include "small_planting.h"

using namespace dibble;

TEST(Design, BoxBehnkenRunCountsAndStructure) {
  // Box & Behnken (1960): 12, 24, 40 edge points for 3, 4, 5 factors; the seed's design has 29 runs.
  for (auto [k, edges] : {std::pair{3, 12}, {4, 24}, {5, 40}}) {
    std::vector<calibration::Factor> f(k);
    for (int i = 0; i < k; ++i) f[i] = {"f" + std::to_string(i), 0.0, 1.0};
    const auto d = calibration::box_behnken(f, 5);
    EXPECT_EQ(d.runs(), size_t(edges + 5)) << k;
    std::set<std::vector<double>> distinct;
    for (size_t r = 0; r < d.runs(); ++r) {
      int nonzero = 0;
      for (double x : d.coded[r]) {
        EXPECT_TRUE(x == 0 || x == 1 || x == -1);
        nonzero += x != 0;
      }
      EXPECT_EQ(nonzero, d.point[r] == "centre" ? 0 : 2);
      if (d.point[r] != "centre") distinct.insert(d.coded[r]);
    }
    EXPECT_EQ(distinct.size(), size_t(edges));  // no repeated edge point
    // Every column is balanced (sums to 0) and every pair of columns is orthogonal.
    for (int i = 0; i < k; ++i)
      for (int j = i; j < k; ++j) {
        double s = 0, si = 0;
        for (size_t r = 0; r < d.runs(); ++r) s += d.coded[r][i] * d.coded[r][j], si += d.coded[r][i];
        EXPECT_EQ(si, 0.0);
        if (i != j) EXPECT_EQ(s, 0.0);
        else EXPECT_EQ(s, 2.0 * (k - 1) * 2);  // each factor is +-1 in 4 (k - 1) runs
      }
  }
  EXPECT_EQ(calibration::box_behnken({{"a", 0, 1}, {"b", 0, 1}, {"c", 0, 1}, {"d", 0, 1}}, 5).runs(), 29u);
}

TEST(Design, CentralCompositeFactorialAndLatinHypercube) {
  const std::vector<calibration::Factor> f{{"a", 10, 20}, {"b", -1, 1}, {"c", 0, 4}};
  const auto ccd = calibration::central_composite(f, 6);
  EXPECT_EQ(ccd.runs(), 8u + 6 + 6);
  EXPECT_NEAR(ccd.coded[8][0], -std::pow(8.0, 0.25), 1e-15);  // rotatable alpha = (2^k)^(1/4)
  EXPECT_EQ(calibration::central_composite(f, 1, true).coded[8][0], -1.0);
  const auto ff = calibration::full_factorial(f, 3);
  EXPECT_EQ(ff.runs(), 27u);
  EXPECT_EQ(ff.actual(0), (std::vector<double>{10, -1, 0}));
  EXPECT_EQ(ff.actual(26), (std::vector<double>{20, 1, 4}));
  EXPECT_EQ(ff.overrides(13), (std::vector<std::string>{"a=15", "b=0", "c=2"}));  // the centre
  const auto lhs = calibration::latin_hypercube(f, 10, 42);
  for (size_t i = 0; i < f.size(); ++i) {  // each of the 10 strata of every factor used once
    std::set<int> strata;
    for (size_t r = 0; r < lhs.runs(); ++r) strata.insert(int(std::floor((lhs.coded[r][i] + 1) / 2 * 10)));
    EXPECT_EQ(strata.size(), 10u);
  }
  EXPECT_EQ(calibration::latin_hypercube(f, 10, 42).coded, lhs.coded);  // seeded
}

TEST(Design, SweepValuesAndGrid) {
  EXPECT_EQ(calibration::parse_values("1.0, 1.034,1.068"), (std::vector<std::string>{"1.0", "1.034", "1.068"}));
  EXPECT_EQ(calibration::parse_values("0.1:0.3:3"), (std::vector<std::string>{"0.1", "0.2", "0.3"}));
  EXPECT_THROW(calibration::parse_values("1:2"), std::invalid_argument);
  EXPECT_THROW(calibration::parse_values("1,,2"), std::invalid_argument);
  calibration::ValueGrid g{{"a", "b"}, {{"1", "2"}, {"x", "y", "z"}}};
  const auto c = g.combinations();
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[0], (std::vector<std::string>{"1", "x"}));
  EXPECT_EQ(c[5], (std::vector<std::string>{"2", "z"}));
  // A range that would list a billion runs is refused before it is listed (issue #16).
  try {
    calibration::parse_values("1:2:1000000000");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("asks for 1000000000 values; at most 10000 per key"), std::string::npos) << e.what();
  }
  calibration::ValueGrid big{{"a", "b"}, {calibration::parse_values("0:1:1000"), calibration::parse_values("0:1:400")}};
  EXPECT_THROW(big.combinations(), std::invalid_argument);
}

// A sweep over lambda on the small planting case: the soil is made once, both cases continue from
// it in parallel, the table holds both; a rerun runs nothing; a case that lost its `done` marker
// (as if killed before finishing) is the only one run again.
TEST(Sweep, RunsCasesFromOneSoilCheckpointAndResumes) {
  const std::string dir = fresh_dir("dibble_sweep");
  std::ofstream(dir + "/case.toml") << kSmallPlanting;
  const std::string cmd = "sweep " + dir + "/case.toml --vary mechanism.lambda=1.0,1.2 --jobs 2 --set run.end_time=0.06 --out " + dir + "/s";
  ASSERT_EQ(run_cli(dir, cmd), 0) << read_text(dir + "/log.txt");
  std::string log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("2 cases, 0 done before, 2 to run, 2 at a time"), std::string::npos) << log;
  ASSERT_TRUE(std::filesystem::exists(dir + "/s/base/cases/soil/checkpoint.h5"));
  for (const char* c : {"000", "001"}) {
    const std::string clog = read_text(dir + "/s/cases/" + c + "/log.txt");
    EXPECT_NE(clog.find("continuing from " + dir + "/s/base/cases/soil/checkpoint.h5 at t = 0.029"), std::string::npos) << clog;
  }
  // Each case's frame moved at its own v = R omega / lambda after the start at 0.03 s.
  for (auto [c, lambda] : {std::pair{"000", 1.0}, {"001", 1.2}}) {
    hid_t f = H5Fopen((dir + "/s/cases/" + c + "/results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const auto rows = read_doubles(f, "series/mechanism/data");
    const size_t cols = dims_of(f, "series/mechanism/data").second;
    H5Fclose(f);
    const double* last = rows.data() + rows.size() - cols;
    EXPECT_NEAR(last[1], 0.1 * 1.57 / lambda * (last[0] - 0.03), 2e-5) << c;
  }
  const std::string table = read_text(dir + "/s/sweep.csv");
  EXPECT_NE(table.find("case,mechanism.lambda,drive_torque_peak [N m]"), std::string::npos) << table;
  EXPECT_NE(table.find("\n000,1.0,"), std::string::npos) << table;
  EXPECT_NE(table.find("\n001,1.2,"), std::string::npos) << table;
  // Resume: nothing to do; then only the case without its marker.
  ASSERT_EQ(run_cli(dir, cmd), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("2 cases, 2 done before, 0 to run"), std::string::npos);
  std::filesystem::remove(dir + "/s/cases/001/done");
  ASSERT_EQ(run_cli(dir, cmd), 0);
  log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("2 cases, 1 done before, 1 to run"), std::string::npos) << log;
  EXPECT_NE(log.find("1 cases, 1 done before, 0 to run"), std::string::npos) << log;  // the soil is not made again
  // The same campaign resumed by a dibble installed elsewhere (a copy of the binary) is the same.
  const char* other = std::getenv("DIBBLE_TEST_CLI");
  const std::string copy = dir + "/dibble-copy";
  std::filesystem::copy_file(other ? other : DIBBLE_CLI, copy, std::filesystem::copy_options::overwrite_existing);
  setenv("DIBBLE_TEST_CLI", copy.c_str(), 1);
  const int resumed = run_cli(dir, cmd);
  if (other) setenv("DIBBLE_TEST_CLI", other, 1);
  else unsetenv("DIBBLE_TEST_CLI");
  ASSERT_EQ(resumed, 0) << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("2 cases, 2 done before, 0 to run"), std::string::npos);
  // Another definition in the same folder is refused.
  EXPECT_NE(run_cli(dir, "sweep " + dir + "/case.toml --vary mechanism.lambda=1.1 --out " + dir + "/s"), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("holds another campaign"), std::string::npos);
  // A scenario without a planter has no planting table: refused before any case runs (issue #16).
  EXPECT_EQ(run_cli(dir, "sweep builtin:penetration --vary pairs.soil-soil.friction=0.3,0.4 --out " + dir + "/nocoupling"), 1);
  EXPECT_NE(read_text(dir + "/log.txt").find("has no [coupling] (a planter in the soil)"), std::string::npos) << read_text(dir + "/log.txt");
  EXPECT_FALSE(std::filesystem::exists(dir + "/nocoupling/cases"));
  // A bad key fails before anything runs, naming it.
  EXPECT_NE(run_cli(dir, "sweep " + dir + "/case.toml --vary mechanism.lambdaa=1.1 --out " + dir + "/bad"), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("lambdaa"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad/cases"));
}
