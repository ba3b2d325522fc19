// `--from-beds` (compare, diagnose, recalibrate) continues the variants from the model's own
// settled beds. A beds folder is settled by the first model that needs it; a later model version
// given --from-beds there would continue from another soil (its baseline a hybrid: its parameters
// on that soil from the checkpoint on, unlike any of its runs from t = 0), so that is refused
// before any run, naming the experiment, the folder and the way out (--beds FOLDER). With beds of
// its own the diagnosis' probes continue from them. On the declared punch test of
// examples/custom_experiment (one experiment, a bed made by a factory; a few seconds a run).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_helpers.h"

namespace {

const std::string kDir = std::string(DIBBLE_SOURCE_DIR) + "/examples/custom_experiment";

size_t entries(const std::string& folder) {
  if (!std::filesystem::exists(folder)) return 0;
  size_t n = 0;
  for ([[maybe_unused]] const auto& f : std::filesystem::directory_iterator(folder)) ++n;
  return n;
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
