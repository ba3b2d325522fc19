// Checkpoints: a run continued from a checkpoint repeats the uninterrupted run bit for bit, and
// what-if runs start from the settled soil.
#include <gtest/gtest.h>

#include "cli_helpers.h"
#include "small_planting.h"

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
    const auto x = file_dataset(a, key), y = file_dataset(b, key);
    ASSERT_FALSE(x.empty()) << key;
    EXPECT_EQ(x, y) << key;  // bit for bit
  }
  // The test means something: the pour was still pouring, bonds had formed, the soil pushed the jaws.
  EXPECT_GT(file_dataset(a, "run/factories/rain/sums")[0], file_dataset(dir + "/a/checkpoint_0.05.h5", "run/factories/rain/sums")[0]);
  hid_t f = H5Fopen(a.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  std::vector<int64_t> bonds(5);
  hid_t ds = H5Dopen2(f, "dem/bonds/counts", H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, bonds.data());
  H5Dclose(ds);
  H5Fclose(f);
  EXPECT_GT(bonds[1], 100);  // formed
  const auto imp = file_dataset(a, "hooks/coupling/dem_impulse");
  double sum = 0;
  for (double v : imp) sum += std::abs(v);
  EXPECT_GT(sum, 1e-4);  // N s: the jaws are in the soil
  // The continued run's mechanism series equals the uninterrupted one's rows after 0.05 s.
  const auto ra = file_dataset(dir + "/a/results.h5", "series/mechanism/data");
  const auto rb = file_dataset(dir + "/b/results.h5", "series/mechanism/data");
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
  const auto rows = file_dataset(dir + "/w/results.h5", "series/mechanism/data");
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
  const auto x0 = file_dataset(dir + "/soil/checkpoint.h5", "dem/particles/x"), x1 = file_dataset(dir + "/same/checkpoint.h5", "dem/particles/x"),
             x2 = file_dataset(dir + "/p/checkpoint.h5", "dem/particles/x");
  ASSERT_FALSE(x0.empty());
  EXPECT_EQ(x0, x1);
  EXPECT_NE(x0, x2);
  EXPECT_NE(run_cli(dir, "run " + dir + "/case.toml" + from + " --set pairs.soil-soil.rolling=epsd --out " + dir + "/r"), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("pair history 'soil-soil: mindlin:3 cdt:4' became 'soil-soil: mindlin:3 epsd:3'"),
            std::string::npos)
      << read_text(dir + "/log.txt");
}

namespace {

// Damage a checkpoint as a disk fault or an edit would: rewrite dataset `name` with `values`
// (another length when asked), and drop the checksum when asked (an edit that forged it, or a
// checkpoint from before checksums).
void damage(const std::string& file, const std::string& name, const std::vector<int32_t>& ints, const std::vector<double>& reals,
            bool drop_checksum) {
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0) << file;
  if (!name.empty()) {
    H5Ldelete(f, name.c_str(), H5P_DEFAULT);
    const hsize_t n = ints.empty() ? reals.size() : ints.size();
    hid_t sp = H5Screate_simple(1, &n, nullptr);
    hid_t ds = H5Dcreate2(f, name.c_str(), ints.empty() ? H5T_IEEE_F64LE : H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (ints.empty()) H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, reals.data());
    else H5Dwrite(ds, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, ints.data());
    H5Dclose(ds);
    H5Sclose(sp);
  }
  if (drop_checksum) H5Ldelete(f, "checksum", H5P_DEFAULT);
  H5Fclose(f);
}

}  // namespace

// A damaged checkpoint is refused with a message that names what is wrong; never a crash, never a
// run that goes on with particles lost (issue #16).
TEST(Checkpoint, DamagedCheckpointsAreRefused) {
  const std::string dir = fresh_dir("dibble_checkpoint_damaged");
  std::ofstream(dir + "/case.toml") << kSmallPlanting;
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --set run.end_time=0.02 --out " + dir + "/a"), 0) << read_text(dir + "/log.txt");
  const std::string good = dir + "/a/checkpoint.h5";
  const auto x = file_dataset(good, "dem/particles/x");
  const size_t n = x.size() / 3;
  ASSERT_GT(n, 10u);
  struct Case {
    std::string what, dataset;
    std::vector<int32_t> ints;
    std::vector<double> reals;
    bool drop_checksum;
    std::string message;
  };
  std::vector<double> v = file_dataset(good, "dem/particles/v");
  v[7] += 1e-3;
  const std::vector<Case> cases = {
      {"one velocity changed", "dem/particles/v", {}, v, false, "damaged: its checksum is"},
      {"positions cut to 10 values", "dem/particles/x", {}, std::vector<double>(x.begin(), x.begin() + 10), true,
       "damaged: 'dem/particles/x' holds 10 values where its index says " + std::to_string(3 * n)},
      {"a material index out of range", "dem/particles/mat", std::vector<int32_t>(n, 7), {}, true,
       "damaged: particle 0 has material 7, the scenario"},
  };
  for (const auto& c : cases) {
    const std::string bad = dir + "/bad.h5";
    std::filesystem::copy_file(good, bad, std::filesystem::copy_options::overwrite_existing);
    damage(bad, c.dataset, c.ints, c.reals, c.drop_checksum);
    const int code = run_cli(dir, "run " + dir + "/case.toml --set run.end_time=0.03 --from " + bad + " --out " + dir + "/b");
    const std::string log = read_text(dir + "/log.txt");
    EXPECT_EQ(code, 1) << c.what << "\n" << log;  // an error exit, not a signal
    EXPECT_NE(log.find(c.message), std::string::npos) << c.what << "\n" << log;
    EXPECT_NE(log.find(bad), std::string::npos) << c.what << "\n" << log;  // names the file
  }
  // Another scenario's soil (another domain: its particles would be dropped) is refused too.
  EXPECT_EQ(run_cli(dir, "run " + dir + "/case.toml --set run.end_time=0.03 --set \"domain.max=[0.03, 0.031, 0.4]\" --from " + good +
                             " --out " + dir + "/d"),
            1);
  const std::string other = read_text(dir + "/log.txt");
  EXPECT_NE(other.find("holds soil settled in another container"), std::string::npos) << other;
  EXPECT_NE(other.find("domain.max: [0.051, 0.031, 0.4] -> [0.03, 0.031, 0.4]"), std::string::npos) << other;
  // A results file that cannot be created (here a folder of that name; a read-only folder or a
  // file held open alike): one message naming it, no HDF5 stack dump.
  std::filesystem::create_directories(dir + "/e/results.h5");
  EXPECT_EQ(run_cli(dir, "run " + dir + "/case.toml --set run.end_time=0.03 --from " + good + " --out " + dir + "/e"), 1);
  const std::string held = read_text(dir + "/log.txt");
  EXPECT_NE(held.find("cannot create results file " + dir + "/e/results.h5 (does its folder exist and is it writable?"), std::string::npos)
      << held;
  EXPECT_EQ(held.find("HDF5-DIAG"), std::string::npos) << held;
  // The undamaged one continues.
  EXPECT_EQ(run_cli(dir, "run " + dir + "/case.toml --set run.end_time=0.03 --from " + good + " --out " + dir + "/c"), 0)
      << read_text(dir + "/log.txt");
}

// A full disk (here a file-size limit: writes fail with EFBIG as with ENOSPC) while frames or the
// checkpoint are written: one clear message and exit 1, never a signal; the results file stays
// readable with every frame written before, and the XDMF is never left empty (issue #16).
TEST(Checkpoint, AFullDiskGivesOneMessageAndAReadableFile) {
  const std::string dir = fresh_dir("dibble_full_disk");
  std::ofstream(dir + "/case.toml") << kSmallPlanting;
  const char* other = std::getenv("DIBBLE_TEST_CLI");
  for (const char* limit : {"1500", "300"}) {  // blocks of 1 KB: a frame fails; the checkpoint fails
    const std::string out = dir + "/out" + limit;
    const std::string cmd = "bash -c \"trap '' XFSZ; ulimit -f " + std::string(limit) + "; exec " + (other ? other : DIBBLE_CLI) + " run " +
                            dir + "/case.toml --set run.frame_interval=0.002 --out " + out + "\" > " + dir + "/log.txt 2>&1";
    const int status = std::system(cmd.c_str());
    const std::string log = read_text(dir + "/log.txt");
    ASSERT_TRUE(WIFEXITED(status)) << limit << "\n" << log;
    EXPECT_EQ(WEXITSTATUS(status), 1) << limit << "\n" << log;
    EXPECT_NE(log.find("(disk full?)"), std::string::npos) << limit << "\n" << log;
    EXPECT_EQ(log.find("HDF5-DIAG"), std::string::npos) << log;
    hid_t f = H5Fopen((out + "/results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0) << limit << ": results.h5 unreadable";
    hid_t g = H5Gopen2(f, "frames", H5P_DEFAULT);
    hsize_t frames = 0;
    if (g >= 0) H5Gget_num_objs(g, &frames), H5Gclose(g);
    H5Fclose(f);
    EXPECT_GE(frames, 1u) << limit;
    EXPECT_GT(std::filesystem::file_size(out + "/results.xdmf"), 100u) << limit;
  }
}
