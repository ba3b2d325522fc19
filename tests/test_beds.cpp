// The loop's settled beds (OUT/beds, or --beds FOLDER). A folder gathers the beds of every call: a
// compare of one bed experiment, then of another in the same --out, adds the second's (it was
// refused as "another campaign"), and a bed once settled stays its model's, whatever a later call
// brings. `--from-beds` (compare, diagnose, recalibrate) continues the variants from the model's own
// settled beds. A beds folder is settled by the first model that needs it; a later model version
// given --from-beds there would continue from another soil (its baseline a hybrid: its parameters
// on that soil from the checkpoint on, unlike any of its runs from t = 0), so that is refused
// before any run, naming the experiment, the folder and the way out (--beds FOLDER). With beds of
// its own the diagnosis' probes continue from them. On the declared punch test of
// examples/custom_experiment (one experiment, a bed made by a factory; a few seconds a run).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <sstream>
#include <vector>

#include "cli_helpers.h"

namespace {

const std::string kDir = std::string(DIBBLE_SOURCE_DIR) + "/examples/custom_experiment";


// Two bed experiments of the punch type (the same test under two names: two beds); punch-b with
// the given conditions ("" for none).
void write_two_punches(const std::string& path, const std::string& b_conditions) {
  const std::string scalar = "[[experiments.scalars]]\nchannel = \"peak_force\"\nvalue = 0.0\nuncertainty = 0.02\nunit = \"N\"\n";
  std::ofstream(path) << "types_from = \"" << kDir << "/template.toml\"\n"
                      << "[[experiments]]\nname = \"punch-a\"\ntype = \"punch\"\n" << scalar
                      << "[[experiments]]\nname = \"punch-b\"\ntype = \"punch\"\n"
                      << (b_conditions.empty() ? "" : "conditions = { " + b_conditions + " }\n") << scalar;
}

}  // namespace

TEST(FromBeds, AnotherModelsBedIsRefusedAndTheModelsOwnBedsAreUsed) {
  const std::string dir = fresh_dir("dibble_from_beds");
  const std::string m = kDir + "/template.toml", common = " --out " + dir + "/loop --jobs 2 --no-scatter";
  // The beds settled by the model with cohesion (the folder's first model).
  ASSERT_EQ(run_cli(dir, "compare " + m + common + " --model " + kDir + "/with_cohesion.toml"), 0) << read_text(dir + "/log.txt");
  ASSERT_TRUE(std::filesystem::exists(dir + "/loop/beds/cases/punch-a/done"));
  const size_t pooled = entries(dir + "/loop/runs/cases");

  // The baseline (no cohesion) from those beds: refused, nothing run.
  const int rc = run_cli(dir, "diagnose " + m + common + " --from-beds --candidates soil-steel.friction");
  const std::string log = read_text(dir + "/log.txt");
  EXPECT_TRUE(rc > 0 && rc < 128) << "exit code " << rc << " (an error, not a signal)\n" << log;
  EXPECT_NE(log.find("--from-beds: the bed of experiment 'punch-a' in " + dir + "/loop/beds was settled by another model version"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("--beds FOLDER"), std::string::npos) << log;
  EXPECT_EQ(entries(dir + "/loop/runs/cases"), pooled) << "runs were made before the refusal";

  // With beds of its own: settled there, its baseline the bed run, its probes continuing from it.
  ASSERT_EQ(run_cli(dir, "diagnose " + m + common + " --from-beds --beds " + dir + "/own --candidates soil-steel.friction"), 0)
      << read_text(dir + "/log.txt");
  ASSERT_TRUE(std::filesystem::exists(dir + "/own/cases/punch-a/done"));
  size_t probes = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir + "/loop/runs/cases")) {
    const std::string name = f.path().filename().string();
    if (name.find("soil-steel.friction") == std::string::npos) continue;
    ++probes;
    const std::string cmd = read_text(f.path().string() + "/command.txt");
    EXPECT_NE(cmd.find("--from " + dir + "/own/cases/punch-a/"), std::string::npos) << name << ": " << cmd;
  }
  EXPECT_GE(probes, 2u);
}

// A bed whose record names another results version of its type (experiment_type.h: made by a dibble
// that computed the type otherwise) is nobody's bed: the next call settles it again, says so, and
// records it as the model's; --from-beds is not refused over it.
TEST(BedsFolder, ABedOfAnotherResultsVersionIsSettledAgain) {
  const std::string dir = fresh_dir("dibble_beds_stale");
  const std::string m = kDir + "/template.toml", common = " --out " + dir + "/loop --jobs 2 --no-scatter";
  const std::string beds = dir + "/loop/beds";
  ASSERT_EQ(run_cli(dir, "compare " + m + common), 0) << read_text(dir + "/log.txt");
  const std::string key = read_text(beds + "/models/punch-a.txt");
  ASSERT_FALSE(key.empty());
  std::ofstream(beds + "/models/punch-a.txt") << key << "results-version=9\n";  // as an earlier dibble's record
  const auto settled = std::filesystem::last_write_time(beds + "/cases/punch-a/done");
  // A model scatter kept with the beds: punch-a's is made of the earlier bed's kin, another's stays.
  std::ofstream(beds + "/scatter-6runs.csv") << "experiment,channel,sample,scatter\npunch-a,peak_force,0,0.5\n"
                                                "repose-x,repose_angle,0,1.25\n";
  ASSERT_EQ(run_cli(dir, "compare " + m + common + " --from-beds"), 0) << read_text(dir + "/log.txt");
  const std::string log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("the bed of experiment 'punch-a' in " + beds + "/cases/punch-a was settled by a dibble that computed type "
                     "'punch' otherwise (now results version 1"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("settling the beds"), std::string::npos) << log;
  ASSERT_TRUE(std::filesystem::exists(beds + "/cases/punch-a/done"));
  EXPECT_NE(std::filesystem::last_write_time(beds + "/cases/punch-a/done"), settled) << "the earlier bed was kept";
  EXPECT_EQ(read_text(beds + "/models/punch-a.txt"), key);
  EXPECT_EQ(read_text(beds + "/scatter-6runs.csv"), "experiment,channel,sample,scatter\nrepose-x,repose_angle,0,1.25\n");
}

TEST(BedsFolder, EachCallAddsTheBedsItLacksAndASettledBedStaysItsModels) {
  const std::string dir = fresh_dir("dibble_beds_folder");
  const std::string two = dir + "/two.toml";
  write_two_punches(two, "");
  const std::string common = " --out " + dir + "/loop --jobs 2 --no-scatter";
  const std::string beds = dir + "/loop/beds";
  ASSERT_EQ(run_cli(dir, "compare " + two + common + " --only punch-a"), 0) << read_text(dir + "/log.txt");
  ASSERT_TRUE(std::filesystem::exists(beds + "/cases/punch-a/done"));
  const std::string a_key = read_text(beds + "/models/punch-a.txt");
  // Another model, both experiments: punch-b's bed is settled (by this model), punch-a's kept.
  ASSERT_EQ(run_cli(dir, "compare " + two + common + " --model " + kDir + "/with_cohesion.toml"), 0) << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("settling the beds (model with-cohesion)"), std::string::npos) << read_text(dir + "/log.txt");
  ASSERT_TRUE(std::filesystem::exists(beds + "/cases/punch-b/done"));
  EXPECT_EQ(read_text(beds + "/models/punch-a.txt"), a_key) << "punch-a's bed is the baseline's: its record was overwritten";
  EXPECT_NE(read_text(beds + "/models/punch-b.txt").find("sjkr"), std::string::npos) << read_text(beds + "/models/punch-b.txt");
  const std::string listed = read_text(beds + "/cases.csv");
  EXPECT_NE(listed.find("\npunch-a,"), std::string::npos) << listed;
  EXPECT_NE(listed.find("\npunch-b,"), std::string::npos) << listed;
  // punch-b alone again: nothing to settle; the baseline's run there is its own, from t = 0 (the
  // bed is with-cohesion's), and punch-a's its bed run.
  ASSERT_EQ(run_cli(dir, "compare " + two + common), 0) << read_text(dir + "/log.txt");
  EXPECT_EQ(read_text(dir + "/log.txt").find("settling the beds"), std::string::npos) << read_text(dir + "/log.txt");
  size_t own_b = 0, own_a = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir + "/loop/runs/cases")) {
    const std::string name = f.path().filename().string(), cmd = read_text(f.path().string() + "/command.txt");
    if (cmd.find("sjkr") != std::string::npos) continue;  // with-cohesion's runs
    own_b += name.rfind("punch-b.base-", 0) == 0, own_a += name.rfind("punch-a.base-", 0) == 0;
  }
  EXPECT_EQ(own_b, 1u) << "the baseline's punch-b should run from t = 0 in the pool";
  EXPECT_EQ(own_a, 0u) << "the baseline's punch-a is its bed run";
}

// A settle that fails after one bed is done (the other bed's run refused: an unsafe time.dt, found
// only when that run starts) leaves the done bed with its model's record, so the same model's next
// call continues from it under --from-beds instead of refusing it as another model's.
TEST(BedsFolder, ABedDoneBeforeTheSettleFailedStaysItsModels) {
  const std::string dir = fresh_dir("dibble_beds_failed");
  const std::string two = dir + "/two.toml";
  write_two_punches(two, "\"time.dt\" = 1e-3");
  const std::string common = " --out " + dir + "/loop --jobs 2 --no-scatter";
  const int rc = run_cli(dir, "compare " + two + common);
  const std::string log = read_text(dir + "/log.txt");
  ASSERT_TRUE(rc > 0 && rc < 128) << "exit code " << rc << "\n" << log;
  ASSERT_NE(log.find("run punch-b did not finish"), std::string::npos) << log;
  ASSERT_TRUE(std::filesystem::exists(dir + "/loop/beds/cases/punch-a/done"));
  ASSERT_FALSE(std::filesystem::exists(dir + "/loop/beds/cases/punch-b/done"));
  ASSERT_EQ(run_cli(dir, "compare " + two + common + " --only punch-a --from-beds"), 0) << read_text(dir + "/log.txt");
  EXPECT_EQ(read_text(dir + "/log.txt").find("settling the beds"), std::string::npos) << read_text(dir + "/log.txt");
}

// A diagnosis under --from-beds that proposes a model checks it by runs (loop/verbs.cpp): the
// proposed model is another model version, whose beds the folder does not hold, so run_variants
// would refuse it; its own packing continues from the diagnosed model's beds instead, as the probes
// did. With --ledger the check's errors are recorded as the proposed model's, the error after
// beside the error before (the diagnosed model's compare). The measurement: the punch's peak force
// 1.3 x what the baseline's bed gives (read from a first compare), 2 % uncertain, which soil-soil
// friction reaches from the same bed (any change during settling would give another packing,
// whose scatter hides the difference: the premise of --from-beds).
TEST(FromBeds, ADiagnosisChecksItsProposalFromTheDiagnosedModelsBedsIntoTheLedger) {
  const std::string dir = fresh_dir("dibble_from_beds_check"), meas = dir + "/meas.toml";
  const std::string common = " --out " + dir + "/loop --jobs 2 --no-scatter";
  // Two samples (one value fitted leaves a degree of freedom to test it): the peak and when the
  // force first reaches 0.1 N, the latter as the baseline gives it (uncertain by one sample interval).
  auto write_meas = [&](double peak, double contact) {
    std::ofstream(meas) << "types_from = \"" << kDir << "/template.toml\"\n[[experiments]]\nname = \"punch-a\"\ntype = \"punch\"\n"
                        << "[[experiments.scalars]]\nchannel = \"peak_force\"\nvalue = " << peak << "\nuncertainty = " << 0.02 * peak
                        << "\nunit = \"N\"\n[[experiments.scalars]]\nchannel = \"contact_time\"\nvalue = " << contact
                        << "\nuncertainty = 0.004\nunit = \"s\"\n";
  };
  write_meas(1.0, 0.2);
  ASSERT_EQ(run_cli(dir, "compare " + meas + common), 0) << read_text(dir + "/log.txt");
  const std::string overlay = read_text(dir + "/loop/compare-baseline/overlay.csv");  // ...,measured,model,sigma
  auto model_value = [&](const std::string& channel) -> double {
    const auto at = overlay.find("\npunch-a," + channel + ",");
    if (at == std::string::npos) return NAN;
    std::stringstream line(overlay.substr(at + 1, overlay.find('\n', at + 1) - at - 1));
    std::vector<std::string> cells;
    for (std::string c; std::getline(line, c, ',');) cells.push_back(c);
    return cells.size() == 8 ? std::stod(cells[6]) : NAN;
  };
  const double base_peak = model_value("peak_force"), base_contact = model_value("contact_time");
  ASSERT_GT(base_peak, 0.0) << overlay;
  ASSERT_GT(base_contact, 0.0) << overlay;
  write_meas(1.3 * base_peak, base_contact);
  const std::string ledger = " --ledger " + dir + "/ledger";
  ASSERT_EQ(run_cli(dir, "compare " + meas + common + ledger), 0) << read_text(dir + "/log.txt");
  ASSERT_EQ(run_cli(dir, "diagnose " + meas + common + ledger + " --from-beds --candidates soil-soil.friction --range soil-soil.friction=0.2:1.0"), 0)
      << read_text(dir + "/log.txt");
  const std::string log = read_text(dir + "/log.txt"), folder = dir + "/loop/diagnose-baseline";
  ASSERT_TRUE(std::filesystem::exists(folder + "/next_model.toml")) << log;
  const std::string check = read_text(folder + "/check.txt");
  ASSERT_NE(check.find("run (the diagnosis' check): chi2 = "), std::string::npos) << check << log;
  EXPECT_NE(log.find("its own packing continues from baseline's beds"), std::string::npos) << log;
  // The check's run: the proposed model's overrides, continued from the diagnosed model's bed.
  size_t checks = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir + "/loop/runs/cases")) {
    const std::string cmd = read_text(f.path().string() + "/command.txt");
    if (f.path().filename().string().rfind("punch-a.base-", 0) != 0 || cmd.find("soil-soil.friction") == std::string::npos) continue;
    ++checks;
    EXPECT_NE(cmd.find("--from " + dir + "/loop/beds/cases/punch-a/"), std::string::npos) << cmd;
  }
  EXPECT_EQ(checks, 1u) << "one run of the proposed model";
  // The ledger: the baseline (compare) and the proposal (the check), the error before and after.
  // Before, by construction: the peak 0.3 / (0.02 x 1.3) standard deviations off, the contact time
  // none: chi2 = (0.3 / 0.026)^2 = 133.14. After: the check's own samples, summed here from its
  // overlay ((model - measured) / sigma)^2, independently of the loop's chi2.
  const std::string models = read_text(dir + "/ledger/models.csv");
  auto ledger_chi2 = [&](const std::string& row_start) -> double {
    const auto at = models.find("\n" + row_start);
    if (at == std::string::npos) return NAN;
    std::stringstream line(models.substr(at + 1, models.find('\n', at + 1) - at - 1));
    std::string c;
    for (int k = 0; k < 6; ++k) std::getline(line, c, ',');  // version,model,parent,fitted_to,compared_with,chi2
    return std::stod(c);
  };
  EXPECT_NEAR(ledger_chi2("1,baseline,"), std::pow(0.3 / 0.026, 2), 1e-3 * 133.14) << models;
  ASSERT_TRUE(std::filesystem::exists(folder + "/check/overlay.csv"));
  double sum = 0;
  int samples = 0;
  std::stringstream ov(read_text(folder + "/check/overlay.csv"));
  std::string row;
  std::getline(ov, row);  // experiment,channel,unit,phase,t [s],measured,model,sigma
  while (std::getline(ov, row)) {
    std::vector<std::string> cells;
    std::stringstream ls(row);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (cells.size() != 8) continue;
    const double z = (std::stod(cells[6]) - std::stod(cells[5])) / std::stod(cells[7]);
    sum += z * z, ++samples;
  }
  EXPECT_EQ(samples, 2);
  EXPECT_NEAR(ledger_chi2("2,baseline+friction,"), sum, 1e-4 * sum + 1e-9) << models;
}
