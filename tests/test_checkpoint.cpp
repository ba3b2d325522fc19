// Checkpoints: a run continued from a checkpoint repeats the uninterrupted run bit for bit, and
// what-if runs start from the settled soil.
#include <gtest/gtest.h>

#include "cli_helpers.h"
#include "small_planting.h"

namespace {


std::vector<double> dataset(const std::string& file, const std::string& name) {
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  std::vector<double> v;
  if (f < 0) return v;
  hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(ds, 0) << file << ": " << name;
  if (ds >= 0) {
    hid_t sp = H5Dget_space(ds);
    v.resize(H5Sget_simple_extent_npoints(sp));
    H5Sclose(sp);
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
  }
  H5Fclose(f);
  return v;
}

}  // namespace

// Uninterrupted 0 -> 0.08 s (writing a checkpoint at 0.05 s, after the planter started and while
// the pour still runs) vs continued from that checkpoint: the final states are identical.
TEST(Checkpoint, ContinuationRepeatsTheUninterruptedRunBitwise) {
  const std::string dir = fresh_dir("dibble_checkpoint");
  std::ofstream(dir + "/case.toml") << kSmallPlanting;
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --threads 2 --set run.checkpoint_at=0.05 --out " + dir + "/a"), 0)
      << read_text(dir + "/log.txt");
  ASSERT_TRUE(std::filesystem::exists(dir + "/a/checkpoint_0.05.h5"));
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --threads 2 --set run.checkpoint_at=0.05 --from " + dir +
                             "/a/checkpoint_0.05.h5 --out " + dir + "/b"),
            0)
      << read_text(dir + "/log.txt");
  const std::string log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("same scenario"), std::string::npos) << log;
  const std::string a = dir + "/a/checkpoint.h5", b = dir + "/b/checkpoint.h5";
  for (const char* key : {"dem/particles/x", "dem/particles/v", "dem/particles/w", "dem/particles/mesh_hist",
                          "dem/neighbors/hist", "dem/bonds/state", "dem/clock", "hooks/coupling/mechanism",
                          "hooks/coupling/dem_impulse", "run/sensors/flow/last", "run/factories/rain/sums"}) {
    const auto x = dataset(a, key), y = dataset(b, key);
    ASSERT_FALSE(x.empty()) << key;
    EXPECT_EQ(x, y) << key;  // bit for bit
  }
  // The test means something: the pour was still pouring, bonds had formed, the soil pushed the jaws.
  EXPECT_GT(dataset(a, "run/factories/rain/sums")[0], dataset(dir + "/a/checkpoint_0.05.h5", "run/factories/rain/sums")[0]);
  hid_t f = H5Fopen(a.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  std::vector<int64_t> bonds(5);
  hid_t ds = H5Dopen2(f, "dem/bonds/counts", H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, bonds.data());
  H5Dclose(ds);
  H5Fclose(f);
  EXPECT_GT(bonds[1], 100);  // formed
  const auto imp = dataset(a, "hooks/coupling/dem_impulse");
  double sum = 0;
  for (double v : imp) sum += std::abs(v);
  EXPECT_GT(sum, 1e-4);  // N s: the jaws are in the soil
  // The continued run's mechanism series equals the uninterrupted one's rows after 0.05 s.
  const auto ra = dataset(dir + "/a/results.h5", "series/mechanism/data");
  const auto rb = dataset(dir + "/b/results.h5", "series/mechanism/data");
  ASSERT_FALSE(rb.empty());
  ASSERT_LE(rb.size(), ra.size());
  EXPECT_TRUE(std::equal(rb.begin(), rb.end(), ra.end() - rb.size()));
}

// A what-if (another lambda) from a checkpoint taken before the planter starts runs and says what
// changed; the same change from a checkpoint after the start is refused, naming the key.
TEST(Checkpoint, WhatIfRunsStartFromTheSettledSoil) {
  const std::string dir = fresh_dir("dibble_checkpoint_whatif");
  std::ofstream(dir + "/case.toml") << kSmallPlanting;
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --set run.end_time=0.05 --set run.checkpoint_at=0.025 --out " + dir + "/soil"), 0)
      << read_text(dir + "/log.txt");
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --set mechanism.lambda=1.2 --from " + dir +
                             "/soil/checkpoint_0.025.h5 --out " + dir + "/w"),
            0)
      << read_text(dir + "/log.txt");
  std::string log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("changed mechanism.lambda: 1.068 -> 1.2"), std::string::npos) << log;
  EXPECT_NE(log.find("the mechanism had not started"), std::string::npos) << log;
  // The frame then moves at the new v = R omega / lambda from t = 0.03 s.
  const auto rows = dataset(dir + "/w/results.h5", "series/mechanism/data");
  const size_t cols = 1 + 8 + 2 * (2 + 2 * 8);
  ASSERT_GE(rows.size(), cols);
  const double* last = rows.data() + rows.size() - cols;
  EXPECT_NEAR(last[1], 0.1 * 1.57 / 1.2 * (last[0] - 0.03), 2e-5);
  EXPECT_NE(run_cli(dir, "run " + dir + "/case.toml --set mechanism.lambda=1.2 --from " + dir + "/soil/checkpoint.h5 --out " +
                             dir + "/x"),
            0);
  log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("after the mechanism started"), std::string::npos) << log;
  EXPECT_NE(log.find("mechanism.lambda: 1.068 -> 1.2"), std::string::npos) << log;
  // Not a checkpoint: the error names the file.
  EXPECT_NE(run_cli(dir, "run " + dir + "/case.toml --from " + dir + "/case.toml --out " + dir + "/y"), 0);
  log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("case.toml"), std::string::npos) << log;
}

// A diagnosis adds an effect to settled soil: extras (their history comes last) may be added when
// continuing from a checkpoint, the existing contacts keep their springs; any other change of the
// effects is refused, naming the pair.
TEST(Checkpoint, ExtrasMayBeAddedToSettledSoil) {
  const std::string dir = fresh_dir("dibble_checkpoint_extras");
  std::ofstream(dir + "/case.toml") << kSmallPlanting;
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --set run.end_time=0.03 --set run.checkpoint_at=0.025 --out " + dir + "/soil"), 0)
      << read_text(dir + "/log.txt");
  const std::string from = " --from " + dir + "/soil/checkpoint_0.025.h5";
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --set run.end_time=0.03" + from +
                             " --set 'pairs.soil-soil.extras=[\"hysteresis\", \"sjkr\"]' --set pairs.soil-soil.plasticity_ratio=0.3"
                             " --set pairs.soil-soil.cohesion_energy_density=1e4 --out " + dir + "/p"),
            0)
      << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("contact history widened from 7 to 8 values"), std::string::npos)
      << read_text(dir + "/log.txt");
  // Without the extras the same continuation is bitwise the uninterrupted run; with them it differs.
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --set run.end_time=0.03" + from + " --out " + dir + "/same"), 0);
  const auto x0 = dataset(dir + "/soil/checkpoint.h5", "dem/particles/x"), x1 = dataset(dir + "/same/checkpoint.h5", "dem/particles/x"),
             x2 = dataset(dir + "/p/checkpoint.h5", "dem/particles/x");
  ASSERT_FALSE(x0.empty());
  EXPECT_EQ(x0, x1);
  EXPECT_NE(x0, x2);
  EXPECT_NE(run_cli(dir, "run " + dir + "/case.toml" + from + " --set pairs.soil-soil.rolling=epsd --out " + dir + "/r"), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("pair history 'soil-soil: mindlin:3 cdt:4' became 'soil-soil: mindlin:3 epsd:3'"),
            std::string::npos)
      << read_text(dir + "/log.txt");
}
