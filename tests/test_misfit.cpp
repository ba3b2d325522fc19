// The arithmetic of the model-vs-measurement loop (issue #8) on hand-computed cases: resampling a
// model series on measured samples, the misfit statistics, the lag of a shifted sine, chi-square
// tail probabilities (tables: chi2 = 3.841 is the 5 % point of 1 dof), the 1-D minimiser, content
// ids of pooled runs, the measurement file written back, and the ledger.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "campaign.h"
#include "experiment_type.h"
#include "runs.h"
#include "cli_helpers.h"
#include "ledger.h"
#include "measurements.h"
#include "misfit.h"

using namespace dibble;

TEST(Misfit, ResampleAveragesTheModelOverEachMeasuredInterval) {
  std::vector<double> mt, mv;
  for (int k = 0; k <= 10; ++k) mt.push_back(0.1 * k), mv.push_back(0.1 * k);
  const auto y = calibration::resample(mt, mv, {0.2, 0.5, 0.8});
  EXPECT_NEAR(y[0], 0.2, 1e-12);  // mean of 0.1, 0.2, 0.3 (half-way to the neighbours: 0.05 to 0.35)
  EXPECT_NEAR(y[1], 0.5, 1e-12);  // 0.4, 0.5, 0.6
  EXPECT_NEAR(y[2], 0.8, 1e-12);
  const auto z = calibration::resample(mt, mv, {0.5, 1.5});
  EXPECT_NEAR(z[0], 0.5, 1e-12);  // 0.0 ... 1.0: from 0.5 - 0.5 to half-way to 1.5
  EXPECT_TRUE(std::isnan(z[1]));  // outside the model's span
}

TEST(Misfit, StatisticsOfAHandCase) {
  // errors +0.5, +0.5, -0.5, +0.5 against sigma 0.5
  const auto m = calibration::misfit({0, 1, 2, 3}, {1, 2, 3, 4}, {1.5, 2.5, 2.5, 4.5}, {0.5, 0.5, 0.5, 0.5});
  EXPECT_EQ(m.n, 4u);
  EXPECT_NEAR(m.rmse, 0.5, 1e-12);
  EXPECT_NEAR(m.bias, 0.25, 1e-12);
  EXPECT_NEAR(m.chi2, 4.0, 1e-12);
  EXPECT_NEAR(m.nrmse, 0.5 / 3, 1e-12);  // rmse / measured range
  EXPECT_NEAR(m.peak_error, 0.5, 1e-12);
}

TEST(Misfit, LagOfAShiftedSine) {
  std::vector<double> t, d, y, s;
  for (int k = 0; k <= 200; ++k) {
    t.push_back(0.01 * k);
    d.push_back(std::sin(2 * M_PI * t.back()));
    y.push_back(std::sin(2 * M_PI * (t.back() - 0.05)));  // the model is 0.05 s late
    s.push_back(1.0);
  }
  EXPECT_NEAR(calibration::misfit(t, d, y, s).lag, 0.05, 2e-3);
}

TEST(Misfit, ChiSquareTailAndMinimiser) {
  EXPECT_NEAR(calibration::chi2_p_value(3.841459, 1), 0.05, 1e-6);
  EXPECT_NEAR(calibration::chi2_p_value(10.82757, 1), 0.001, 1e-7);
  EXPECT_NEAR(calibration::chi2_p_value(18.307038, 10), 0.05, 1e-6);
  EXPECT_NEAR(calibration::minimise_1d([](double x) { return (x - 0.3) * (x - 0.3) + 1; }, 0, 1), 0.3, 1e-6);
  EXPECT_NEAR(calibration::minimise_1d([](double x) { return x; }, 0.2, 1), 0.2, 1e-12);  // at the bound
}

TEST(Misfit, ContentIdsNameTheirContent) {
  const auto a = calibration::content_id("blade.base", {"run", "builtin:blade"}, {"x.y=1"});
  EXPECT_EQ(a, calibration::content_id("blade.base", {"run", "builtin:blade"}, {"x.y=1"}));
  EXPECT_NE(a, calibration::content_id("blade.base", {"run", "builtin:blade"}, {"x.y=2"}));
  EXPECT_NE(a, calibration::content_id("blade.base", {"run", "builtin:blade", "x.y=1"}, {}));  // arguments vs overrides
  EXPECT_EQ(a.size(), std::string("blade.base-").size() + 8);
}

// A type whose runs a change of dibble made compute otherwise (planting: results version 3, the idle
// planter without contacts, then the tip's exit only while it rises) gets other pool ids for the same content; a type never changed keeps its.
TEST(Misfit, PoolIdsCarryTheTypesResultsVersion) {
  auto experiment = [](const char* type) {
    experiments::Experiment e;
    e.name = "x", e.type = type, e.scenario = "s.toml";
    e.kind = experiments::experiment_types().at(type);
    return e;
  };
  const std::vector<std::string> args{"run", "s.toml"}, over{"x.y=1"};
  const auto planting = experiment("planting"), punch = experiment("penetration");
  ASSERT_EQ(planting.type_of().results_version(), 3);
  ASSERT_EQ(punch.type_of().results_version(), 1);
  EXPECT_NE(loop::pool_run_id("x.base", planting, args, over), calibration::content_id("x.base", args, over));
  EXPECT_EQ(loop::pool_run_id("x.base", planting, args, over),
            calibration::content_id("x.base", {"run", "s.toml", "results-version=3"}, over));
  EXPECT_EQ(loop::pool_run_id("x.base", punch, args, over), calibration::content_id("x.base", args, over));
}

TEST(Measurements, WrittenBackTheyReadTheSame) {
  const std::string dir = fresh_dir("dibble_meas_roundtrip");
  loop::Experiment e;
  e.name = "pen", e.type = "penetration", e.scenario = "builtin:penetration";
  e.conditions = {"pairs.soil-soil.friction=0.45"};
  e.series.push_back({"force", "N", 0.05, {0.2, 0.25, 0.3}, {0.0, 1.25, 2.5}});
  e.series[0].repeatability = 0.02, e.series[0].repeatability_dof = 3.5, e.series[0].correlation_time = 0.04;
  e.scalars.push_back({"peak_force", "N", 2.5, 0.1});
  std::ofstream(dir + "/m.toml") << loop::measurements_toml({e}, "a test\nof two lines");
  const auto back = loop::load_measurements(dir + "/m.toml");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].conditions, e.conditions);
  EXPECT_EQ(back[0].series[0].t, e.series[0].t);
  EXPECT_EQ(back[0].series[0].values, e.series[0].values);
  EXPECT_EQ(back[0].series[0].repeatability, 0.02);
  EXPECT_EQ(back[0].series[0].repeatability_dof, 3.5);
  EXPECT_EQ(back[0].series[0].correlation_time, 0.04);
  EXPECT_EQ(back[0].scalars[0].value, 2.5);
  EXPECT_EQ(back[0].scalars[0].uncertainty, 0.1);
}

// A measured 0 (a single value: no span) has no NRMSE, nor has a channel a version was not
// compared on: the history shows "-" and says why, not "nan".
TEST(Ledger, AnUndefinedNrmseIsADashWithItsReason) {
  const std::string dir = fresh_dir("dibble_ledger_nan");
  loop::ModelVersion a, b;
  a.name = "baseline", b.name = "v2", b.parent = "baseline";
  const std::vector<double> t{0.0};
  const calibration::Misfit zero = calibration::misfit(t, {0.0}, {0.004}, {0.005});  // measured 0
  ASSERT_TRUE(std::isnan(zero.nrmse));
  calibration::Misfit m;
  m.n = 1, m.nrmse = 0.5, m.chi2 = 1;
  loop::ledger_add(dir, a, "meas.toml", {{"plant", "flow", "all", "kg/s", zero}, {"plant", "speed", "all", "m/s", m}}, 1.64, 2, "");
  loop::ledger_add(dir, b, "meas.toml", {{"plant", "speed", "all", "m/s", m}}, 1, 1, "");
  const std::string h = loop::history_text(dir);
  EXPECT_EQ(h.find("nan"), std::string::npos) << h;
  EXPECT_NE(h.find("(-: no NRMSE"), std::string::npos) << h;
  std::istringstream rows(h);
  std::string header, first, second;
  std::getline(rows, header), std::getline(rows, first), std::getline(rows, second);
  EXPECT_NE(first.find(" -             0.5000"), std::string::npos) << h;  // baseline: flow undefined, speed 0.5
  EXPECT_NE(second.find(" -             0.5000"), std::string::npos) << h;  // v2: flow not compared
  EXPECT_NE(h.find("0.5000"), std::string::npos) << h;
}

TEST(Ledger, VersionsInOrderAndARecomparedVersionReplacesItsRows) {
  const std::string dir = fresh_dir("dibble_ledger");
  loop::ModelVersion a, b;
  a.name = "baseline", b.name = "v2", b.parent = "baseline", b.sets = {"pairs.soil-soil.extras=[\"sjkr\"]"};
  calibration::Misfit m;
  m.n = 10, m.nrmse = 0.25, m.chi2 = 30;
  loop::ledger_add(dir, a, "meas.toml", {{"pen", "force", "all", "N", m}}, 30, 10, "soil-soil: hertz\nsoil-steel: hertz\n");
  m.nrmse = 0.125;
  loop::ledger_add(dir, b, "meas.toml", {{"pen", "force", "all", "N", m}}, 12, 10, "soil-soil: hertz + sjkr");
  m.nrmse = 0.1;
  loop::ledger_add(dir, b, "meas.toml", {{"pen", "force", "all", "N", m}}, 11, 10, "soil-soil: hertz + sjkr");  // again
  const std::string h = loop::history_text(dir);
  EXPECT_NE(h.find("1   baseline"), std::string::npos) << h;
  EXPECT_NE(h.find("2   v2                     baseline                    1.1"), std::string::npos) << h;
  EXPECT_NE(h.find("0.1000"), std::string::npos) << h;
  EXPECT_EQ(h.find("0.1250"), std::string::npos) << h;  // the older comparison of v2 is replaced
  EXPECT_EQ(std::count(h.begin(), h.end(), '\n'), 3);  // header and two versions
  std::ofstream(dir + "/models.csv", std::ios::app) << "x,y\n";  // a damaged ledger: the error says where
  try {
    loop::history_text(dir);
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("models.csv:4: 2 cells"), std::string::npos) << e.what();
  }
}
