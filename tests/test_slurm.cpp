// Campaigns on a real Slurm (issue #18): each test starts a single-node cluster of Debian's
// slurmctld + slurmd (tests/slurm/slurm_up.sh, its own folder and ports) and stops it after.
// Asserted: the Slurm executor's tables equal the local executor's (a sweep and a calibration
// design); a submitter killed mid-way and rerun repeats nothing and loses nothing; Ctrl-C
// cancels the job array (scancel); a case that fails on the cluster is reported with its logs,
// including a node that cannot see the campaign folder; clear errors for a bad partition and for
// no sbatch on PATH.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "cli_helpers.h"
#include "small_planting.h"

namespace {

namespace fs = std::filesystem;
const std::string kScripts = std::string(DIBBLE_SOURCE_DIR) + "/tests/slurm";

class Slurm : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cluster_ = fresh_dir("dibble_slurm_" + std::to_string(::getpid()));
    const std::string cmd = "bash " + kScripts + "/slurm_up.sh " + cluster_ + " > " + cluster_ + "/up.txt 2>&1";
    up_ = std::system(cmd.c_str()) == 0;
    if (up_) setenv("SLURM_CONF", (cluster_ + "/slurm.conf").c_str(), 1);
  }
  static void TearDownTestSuite() {
    std::system(("bash " + kScripts + "/slurm_down.sh " + cluster_).c_str());
    fs::remove_all(cluster_);
  }
  void SetUp() override {
    ASSERT_TRUE(up_) << "the test cluster did not start:\n" << read_text(cluster_ + "/up.txt");
    dir_ = fresh_dir("dibble_slurm_case_" + std::to_string(::getpid()));
    std::ofstream(dir_ + "/case.toml") << kSmallPlanting;
    // Poll often: the test's cases take seconds, not hours.
    std::ofstream(dir_ + "/cluster.toml") << "[executor]\nkind = \"slurm\"\npoll_interval = 0.3\n";
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);  // kept when a test failed, to look at
  }
  std::string sweep(const std::string& out, const std::string& extra = "", int jobs = 2) const {
    return "sweep " + dir_ + "/case.toml --vary mechanism.lambda=1.0,1.1,1.2 --jobs " + std::to_string(jobs) +
           " --set run.end_time=0.06 --out " + dir_ + "/" + out + " " + extra;
  }
  static std::string queue() {
    const std::string f = cluster_ + "/squeue.txt";
    std::system(("squeue -h -o '%i %T' > " + f + " 2>&1").c_str());
    return read_text(f);
  }
  static std::string cluster_;
  static bool up_;
  std::string dir_;
};
std::string Slurm::cluster_;
bool Slurm::up_ = false;

// The table without its last column (each case's wall time).
std::string without_wall_times(const std::string& csv) {
  std::istringstream in(csv);
  std::string out;
  for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

int lines_of(const std::string& file) {
  std::ifstream f(file);
  int n = 0;
  for (std::string l; std::getline(f, l);) n += !l.empty();
  return n;
}

std::string cli() {
  const char* other = std::getenv("DIBBLE_TEST_CLI");
  return other ? other : DIBBLE_CLI;
}

// Starts `dibble ARGS` in the background (output to LOG); returns its pid.
pid_t start_cli(const std::string& args, const std::string& log) {
  const std::string line = "exec " + cli() + " " + args + " > " + log + " 2>&1";  // no allocation after fork
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

bool wait_for_text(const std::string& file, const std::string& text, double seconds) {
  for (double t = 0; t < seconds; t += 0.1) {
    if (read_text(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

}  // namespace

TEST_F(Slurm, SweepAndDesignGiveTheLocalExecutorsTables) {
  ASSERT_EQ(run_cli(dir_, sweep("local")), 0) << read_text(dir_ + "/log.txt");
  ASSERT_EQ(run_cli(dir_, sweep("cluster", "--executor-file " + dir_ + "/cluster.toml")), 0) << read_text(dir_ + "/log.txt");
  const std::string log = read_text(dir_ + "/log.txt");
  EXPECT_NE(log.find("3 cases, 0 done before, 3 to run, 2 at a time x 1 thread(s) on Slurm"), std::string::npos) << log;
  EXPECT_NE(log.find("as Slurm job array"), std::string::npos) << log;
  const std::string local = read_text(dir_ + "/local/sweep.csv"), cluster = read_text(dir_ + "/cluster/sweep.csv");
  EXPECT_EQ(lines_of(dir_ + "/cluster/sweep.csv"), 4) << cluster;
  EXPECT_EQ(without_wall_times(cluster), without_wall_times(local));
  // The same command line on either executor (the folder aside).
  std::string cmd_local = read_text(dir_ + "/local/cases/001/command.txt"), cmd_cluster = read_text(dir_ + "/cluster/cases/001/command.txt");
  cmd_local.replace(cmd_local.find(dir_ + "/local"), (dir_ + "/local").size(), "X");
  cmd_cluster.replace(cmd_cluster.find(dir_ + "/cluster"), (dir_ + "/cluster").size(), "X");
  EXPECT_EQ(cmd_cluster.substr(0, cmd_cluster.find("--from")), cmd_local.substr(0, cmd_local.find("--from")));
  // Rerun: nothing to do, nothing submitted.
  ASSERT_EQ(run_cli(dir_, sweep("cluster", "--executor slurm")), 0);
  EXPECT_NE(read_text(dir_ + "/log.txt").find("3 cases, 3 done before, 0 to run"), std::string::npos);

  // A calibration design (two repose cases), the same responses on both executors.
  ASSERT_EQ(run_cli(dir_, "calibrate design --type factorial --levels 2 --factor pairs.soil-soil.rolling_friction=0.1:0.5 --out " + dir_), 0);
  const std::string small = " --param diameter=0.03 --param height=0.03 --param outlet=0.01 --param gap=0.01 "
                            "--param fill_time=0.6 --param settle_max=1.5 --set run.progress_interval=0";
  ASSERT_EQ(run_cli(dir_, "calibrate run " + dir_ + "/design.csv --jobs 2" + small + " --out " + dir_ + "/design-local"), 0)
      << read_text(dir_ + "/log.txt");
  ASSERT_EQ(run_cli(dir_, "calibrate run " + dir_ + "/design.csv --jobs 2" + small + " --out " + dir_ + "/design-cluster --executor-file " +
                              dir_ + "/cluster.toml"),
            0)
      << read_text(dir_ + "/log.txt");
  EXPECT_NE(read_text(dir_ + "/log.txt").find("on Slurm"), std::string::npos);
  EXPECT_EQ(lines_of(dir_ + "/design-cluster/responses.csv"), 3);
  EXPECT_EQ(read_text(dir_ + "/design-cluster/responses.csv"), read_text(dir_ + "/design-local/responses.csv"));
}

TEST_F(Slurm, AKilledSubmitterResumesWithoutRepeatsAndCtrlCCancels) {
  ASSERT_EQ(run_cli(dir_, sweep("local")), 0) << read_text(dir_ + "/log.txt");
  // One task at a time, each held back 3 s: the submitter is killed (SIGKILL: no chance to clean
  // up) while the array still has tasks pending; Slurm goes on with them.
  const std::string args = sweep("cluster", "--executor-file " + dir_ + "/cluster.toml --sbatch-option=--begin=now+3", 1);
  const std::string log1 = dir_ + "/first.txt";
  const pid_t first = start_cli(args, log1);
  ASSERT_TRUE(wait_for_text(log1, "campaign: submitted 3 case(s) as Slurm job array", 120)) << read_text(log1);
  kill(-first, SIGKILL);
  waitpid(first, nullptr, 0);
  EXPECT_NE(queue(), "") << "the array should still be queued";
  ASSERT_EQ(run_cli(dir_, args), 0) << read_text(dir_ + "/log.txt");
  const std::string log = read_text(dir_ + "/log.txt");
  EXPECT_NE(log.find("still queued or running on Slurm from an earlier submission: waiting for them"), std::string::npos) << log;
  EXPECT_EQ(log.find("campaign: submitted"), std::string::npos) << "nothing may be submitted twice:\n" << log;
  EXPECT_EQ(lines_of(dir_ + "/cluster/slurm/jobs.tsv"), 3);  // each case submitted once
  EXPECT_EQ(without_wall_times(read_text(dir_ + "/cluster/sweep.csv")), without_wall_times(read_text(dir_ + "/local/sweep.csv")));

  // Ctrl-C while the tasks wait: the array is cancelled and the command ends.
  const std::string log2 = dir_ + "/second.txt";
  const pid_t second = start_cli(sweep("stopped", "--executor-file " + dir_ + "/cluster.toml --sbatch-option=--begin=now+600"), log2);
  ASSERT_TRUE(wait_for_text(log2, "as Slurm job array", 120)) << read_text(log2);  // the settled soil's run, held
  kill(second, SIGINT);
  int status = 0;
  waitpid(second, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(read_text(log2).find("campaign: stopping: scancel"), std::string::npos) << read_text(log2);
  bool gone = false;
  for (int i = 0; i < 50 && !gone; ++i, std::this_thread::sleep_for(std::chrono::milliseconds(100))) gone = queue().empty();
  EXPECT_TRUE(gone) << queue();
}

TEST_F(Slurm, FailedCasesAreReportedWithTheirLogsAndRerunAlone) {
  // The tasks start 3 s after submission; before that, case 001's folder loses its task file, as
  // a node that does not share the campaign's file system would see it.
  const std::string args = sweep("cluster", "--executor-file " + dir_ + "/cluster.toml --sbatch-option=--begin=now+3");
  const std::string log1 = dir_ + "/first.txt";
  const pid_t first = start_cli(args, log1);
  ASSERT_TRUE(wait_for_text(log1, "campaign: submitted 3 case(s)", 120)) << read_text(log1);
  fs::remove(dir_ + "/cluster/cases/001/task.sh");
  int status = 0;
  waitpid(first, &status, 0);
  const std::string log = read_text(log1);
  EXPECT_NE(log.find("case 001 FAILED on Slurm"), std::string::npos) << log;
  EXPECT_NE(log.find("ended without a result"), std::string::npos) << log;
  const size_t at = log.find("Slurm's log ");
  ASSERT_NE(at, std::string::npos) << log;
  const std::string slurm_log = log.substr(at + 12, log.find(')', at) - at - 12);
  EXPECT_NE(read_text(slurm_log).find("does not see case '001' of the campaign folder"), std::string::npos) << slurm_log;
  EXPECT_NE(log.find("2/3 cases finished"), std::string::npos) << log;
  // The rerun submits the failed case alone.
  ASSERT_EQ(run_cli(dir_, sweep("cluster", "--executor-file " + dir_ + "/cluster.toml")), 0) << read_text(dir_ + "/log.txt");
  EXPECT_NE(read_text(dir_ + "/log.txt").find("3 cases, 2 done before, 1 to run"), std::string::npos) << read_text(dir_ + "/log.txt");
  EXPECT_NE(read_text(dir_ + "/log.txt").find("submitted 1 case(s)"), std::string::npos);

  // Clear errors: a partition the cluster does not have (Slurm's own words shown), no sbatch.
  EXPECT_NE(run_cli(dir_, sweep("bad", "--executor slurm --partition nosuch")), 0);
  EXPECT_NE(read_text(dir_ + "/log.txt").find("Slurm refused the submission (sbatch exit 1): sbatch: error: invalid partition specified: nosuch"),
            std::string::npos)
      << read_text(dir_ + "/log.txt");
  const std::string no_path = "env PATH=/nonexistent " + cli() + " " + sweep("nopath", "--executor slurm") + " > " + dir_ + "/np.txt 2>&1";
  EXPECT_NE(std::system(no_path.c_str()), 0);
  EXPECT_NE(read_text(dir_ + "/np.txt").find("--executor slurm: sbatch is not on PATH"), std::string::npos) << read_text(dir_ + "/np.txt");
}
