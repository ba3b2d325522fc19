// An experiment type declared only in TOML (examples/custom_experiment/: a 4 mm cylinder punch at
// 0.08 m/s into a polydisperse bed, its force from a body_load sensor, phases from its own peak)
// goes through measurements, compare, diagnose, recalibrate and history, and gives the same numbers
// as the same test run as the built-in penetration type; bad declarations are refused before any run.
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <regex>

#include "cli_helpers.h"

namespace {

const std::string kDir = std::string(DIBBLE_SOURCE_DIR) + "/examples/custom_experiment";

std::string replace_all(std::string s, const std::string& a, const std::string& b) {
  for (size_t p = 0; (p = s.find(a, p)) != std::string::npos; p += b.size()) s.replace(p, a.size(), b);
  return s;
}

// The chi2 of "model NAME: chi2 = X over ..." in a compare.txt.
double chi2_of(const std::string& compare_txt) {
  std::smatch m;
  const std::string t = read_text(compare_txt);
  if (!std::regex_search(t, m, std::regex("chi2 = ([0-9.eE+-]+) over"))) return NAN;
  return std::stod(m[1]);
}

}  // namespace

TEST(CustomExperiment, DeclaredPunchGivesTheBuiltInNumbersThroughTheWholeLoop) {
  const std::string dir = fresh_dir("dibble_custom_punch");
  // Twin data: the truth (hidden cohesion) on the declared template.
  ASSERT_EQ(run_cli(dir, "synthesize " + kDir + "/template.toml --model " + kDir + "/truth_cohesion.toml --write " + dir +
                             "/custom.toml --out " + dir + "/truth --jobs 2"),
            0)
      << read_text(dir + "/log.txt");
  const std::string custom = read_text(dir + "/custom.toml");
  ASSERT_NE(custom.find("types_from = \"" + kDir + "/template.toml\""), std::string::npos) << custom;
  // The same measurements as a built-in penetration test on the same scenario.
  std::string builtin = replace_all(custom, "type = \"punch\"", "type = \"penetration\"");
  builtin = builtin.substr(0, builtin.find("types_from")) + builtin.substr(builtin.find('\n', builtin.find("types_from")) + 1);
  std::ofstream(dir + "/builtin.toml") << builtin;
  for (const std::string v : {"custom", "builtin"}) {
    const std::string m = dir + "/" + v + ".toml", out = dir + "/" + v, common = " --out " + out + " --jobs 2";
    ASSERT_EQ(run_cli(dir, "measurements " + m), 0) << read_text(dir + "/log.txt");
    ASSERT_EQ(run_cli(dir, "compare " + m + common + " --ledger " + out + "/ledger"), 0) << read_text(dir + "/log.txt");
    // The effects only (6 candidates of 13): the same code path for both, at half the runs.
    ASSERT_EQ(run_cli(dir, "diagnose " + m + common + " --candidates effects"), 0) << read_text(dir + "/log.txt");
    ASSERT_EQ(run_cli(dir, "recalibrate " + m + common + " --model " + kDir + "/with_cohesion.toml --ledger " + out +
                               "/ledger --fit pairs.soil-soil.cohesion_energy_density=1e4:4e4"),
              0)
        << read_text(dir + "/log.txt");
    ASSERT_EQ(run_cli(dir, "history " + out + "/ledger"), 0) << read_text(dir + "/log.txt");
    std::filesystem::copy_file(dir + "/log.txt", out + "/history.txt");
  }
  // The same numbers, file for file: errors per channel and phase, the diagnosis, the fit.
  for (const std::string f : {"compare-baseline/compare.csv", "compare-baseline/overlay.csv", "diagnose-baseline/diagnosis.csv",
                              "diagnose-baseline/signatures.csv", "recalibrate-with-cohesion-recal/model.toml",
                              "recalibrate-with-cohesion-recal/compare.csv", "history.txt"}) {
    const std::string a = read_text(dir + "/custom/" + f), b = read_text(dir + "/builtin/" + f);
    ASSERT_FALSE(a.empty()) << f;
    EXPECT_EQ(replace_all(a, dir + "/custom", "OUT"), replace_all(b, dir + "/builtin", "OUT")) << f;
  }
  // The diagnosis checked its verdict by runs of the model it proposes, as compare runs a model:
  // a compare of that model then makes no run of its own and gives the check's chi2.
  const std::string dia = dir + "/custom/diagnose-baseline";
  ASSERT_TRUE(std::filesystem::exists(dia + "/next_model.toml")) << read_text(dia + "/diagnosis.txt");
  const std::string verdict = read_text(dia + "/diagnosis.txt");
  EXPECT_TRUE(verdict.find(". Checked by runs of the proposed model: chi2 = ") != std::string::npos ||
              verdict.find("\nNOT CONFIRMED: ") != std::string::npos)
      << verdict;
  EXPECT_EQ(verdict.find("being checked by runs"), std::string::npos) << "the provisional text was not replaced\n" << verdict;
  const size_t runs = entries(dir + "/custom/runs/cases");
  ASSERT_EQ(run_cli(dir, "compare " + dir + "/custom.toml --out " + dir + "/custom --jobs 2 --model " + dia + "/next_model.toml"), 0)
      << read_text(dir + "/log.txt");
  EXPECT_EQ(entries(dir + "/custom/runs/cases"), runs) << "the compare made runs the check had not";
  std::string proposed;
  for (const auto& f : std::filesystem::directory_iterator(dir + "/custom"))
    if (f.path().filename().string().rfind("compare-baseline+", 0) == 0) proposed = f.path().string();
  ASSERT_FALSE(proposed.empty());
  EXPECT_EQ(chi2_of(dia + "/check.txt"), chi2_of(proposed + "/compare.txt"));
  // Phases of the declared type, from its own peak: loading, withdrawal.
  const std::string table = read_text(dir + "/custom/compare-baseline/compare.csv");
  EXPECT_NE(table.find("punch-a,force,loading,N"), std::string::npos) << table;
  EXPECT_NE(table.find("punch-a,force,withdrawal,N"), std::string::npos) << table;
  // The hidden cohesion is what recalibration fits: its model explains the data better than the
  // baseline that lacks it.
  const double before = chi2_of(dir + "/custom/compare-baseline/compare.txt");
  const double after = chi2_of(dir + "/custom/recalibrate-with-cohesion-recal/compare.txt");
  EXPECT_LT(after, before) << "baseline chi2 " << before << ", recalibrated " << after;
}

TEST(CustomExperiment, BadDeclarationsAreRefusedBeforeAnyRunNamingFileAndLine) {
  const std::string dir = fresh_dir("dibble_custom_bad");
  const std::string good = read_text(kDir + "/template.toml");
  const std::string scen = "scenario = \"punch.toml\"";
  ASSERT_NE(good.find(scen), std::string::npos);
  auto refused = [&](const std::string& text, const std::string& expect) {
    const std::string f = dir + "/bad.toml";
    std::ofstream(f) << replace_all(text, scen, "scenario = \"" + kDir + "/punch.toml\"");
    std::filesystem::remove_all(dir + "/o");
    const int rc = run_cli(dir, "compare " + f + " --out " + dir + "/o");
    const std::string log = read_text(dir + "/log.txt");
    EXPECT_TRUE(rc == 1 || rc == 2) << "exit code " << rc << ": " << log;  // an error, not a signal
    EXPECT_NE(log.find(expect), std::string::npos) << "expected: " << expect << "\ngot:\n" << log;
    EXPECT_FALSE(std::filesystem::exists(dir + "/o/runs")) << "ran before refusing: " << log;
    EXPECT_FALSE(std::filesystem::exists(dir + "/o/beds")) << "settled a bed before refusing: " << log;
  };
  refused(replace_all(good, "sensor = \"plate\"", "sensor = \"plat\""),
          "bad.toml:16: channel 'force': experiment 'punch-a' (type punch, scenario " + kDir +
              "/punch.toml) has no sensor 'plat' (known: plate) (did you mean 'plate'?)");
  refused(replace_all(good, "column = \"fz_mean\"", "column = \"fz_maen\""),
          "bad.toml:17: channel 'force': sensor 'plate' (body_load) has no column 'fz_maen' (known: fx, fy, fz, tx, ty, tz, "
          "fx_mean, fy_mean, fz_mean, tx_mean, ty_mean, tz_mean) (did you mean 'fz_mean'?)");
  refused(replace_all(good, "unit = \"N\"", "unit = \"kN\""),  // the declaration and the measurements in kN
          "bad.toml:14: channel 'force' has unit \"kN\"; sensor 'plate' column 'fz_mean' is in \"N\"");
  refused(replace_all(good, "until = { max = \"force\" }", "until = { crossing = \"force\", level = 5.0 }"),
          "bad.toml:36: phase 'loading' ends at { crossing = \"force\", level = 5 }, which never happens in the measured 'force' "
          "of experiment 'punch-a'");
  refused(replace_all(good, "until = { max = \"force\" }", "until = { event = \"entry\" }"),
          "bad.toml:36: event \"entry\": experiment 'punch-a' (type punch, scenario " + kDir +
              "/punch.toml) is not a coupled run: it records no events");
  refused(replace_all(good, "until = { max = \"force\" }", "until = { time = 0.5 }"),
          "bad.toml:36: phase 'loading' ends at { time = 0.5 }, which never happens in the measured data of experiment 'punch-a'");
  refused(replace_all(good, "type = \"punch\"\n", "type = \"punch\"\nconditions = { \"run.checkpoint_at\" = 0.0 }\n"),
          "experiment 'punch-a' (type punch) continues from a settled bed, but its scenario " + kDir +
              "/punch.toml writes no checkpoint: set run.checkpoint_at to the end of settling (or bed = false in its type)");
  refused(replace_all(good, "type = \"punch\"", "type = \"pnuch\""),
          "experiments.type = \"pnuch\" is not one of blade, penetration, planting, repose, shear, punch (did you mean 'punch'?)");
}
