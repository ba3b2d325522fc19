// Campaigns and signals (issue #16): a stopped campaign ends even when a case ignores SIGINT,
// launches nothing more, and a campaign killed with SIGKILL leaves no case running.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <thread>

#include "campaign.h"
#include "cli_helpers.h"

using namespace dibble::calibration;

namespace {

// A case is /bin/sh running `script` (the campaign adds --out DIR ...: $0 is "--out", $1 the case folder).
CampaignSpec shell_campaign(const std::string& dir, const std::string& script, int cases) {
  CampaignSpec s;
  s.dir = dir, s.program = "/bin/sh", s.command = {"-c", script};
  for (int k = 0; k < cases; ++k) s.cases.push_back({"00" + std::to_string(k), {}});
  s.progress_interval = 0;
  s.stop_grace = 1;
  return s;
}

// Gone, or a zombie nobody reaped yet: no longer running.
bool running(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(f, line)) return false;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] != 'Z';
}

pid_t read_pid(const std::string& file) {
  for (int i = 0; i < 200; ++i) {
    std::ifstream f(file);
    pid_t p = 0;
    if (f >> p && p > 0) return p;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

}  // namespace

TEST(CampaignSignals, AStoppedCampaignEndsAndLaunchesNothingMore) {
  const std::string dir = fresh_dir("dibble_campaign_stop");
  // The case ignores SIGINT (as a case busy writing would, for a while): SIGTERM must end it.
  CampaignSpec s = shell_campaign(dir + "/c", "trap '' INT; echo $$ > \"$1/pid\"; sleep 60 & wait", 3);
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    read_pid(dir + "/c/cases/000/pid");
    stop = true;
  });
  std::ostringstream log;
  const auto res = run_campaign(s, log, &stop);  // before the fix: waited for cases it never launched
  stopper.join();
  ASSERT_EQ(res.size(), 3u);
  EXPECT_EQ(res[0].state, CaseResult::State::Interrupted) << log.str();
  EXPECT_EQ(res[1].state, CaseResult::State::NotRun);
  EXPECT_EQ(res[2].state, CaseResult::State::NotRun);
  EXPECT_NE(log.str().find("sending SIGTERM"), std::string::npos) << log.str();
  const pid_t sh = read_pid(dir + "/c/cases/000/pid");
  EXPECT_FALSE(running(sh));
}

TEST(CampaignSignals, AKilledCampaignLeavesNoCaseRunning) {
  const std::string dir = fresh_dir("dibble_campaign_kill");
  const CampaignSpec s = shell_campaign(dir + "/c", "echo $$ > \"$1/pid\"; exec sleep 60", 1);
  const pid_t campaign = fork();
  ASSERT_GE(campaign, 0);
  if (campaign == 0) {
    std::ostringstream log;
    run_campaign(s, log);
    _exit(0);
  }
  const pid_t c = read_pid(dir + "/c/cases/000/pid");
  ASSERT_GT(c, 0);
  EXPECT_TRUE(running(c));
  kill(campaign, SIGKILL);
  waitpid(campaign, nullptr, 0);
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {  // the case gets SIGTERM when its parent dies
    gone = !running(c);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(gone) << "case " << c << " outlived its campaign";
  if (!gone) kill(c, SIGKILL);
}

TEST(CampaignSignals, WithoutAStopFlagASignalStopsItAndThrows) {
  const std::string dir = fresh_dir("dibble_campaign_sigterm");
  const CampaignSpec s = shell_campaign(dir + "/c", "echo $$ > \"$1/pid\"; sleep 60 & wait", 2);
  std::thread killer([&] {
    read_pid(dir + "/c/cases/000/pid");
    kill(getpid(), SIGTERM);  // caught by the campaign while it runs, not the end of this process
  });
  std::ostringstream log;
  try {
    run_campaign(s, log);
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("stopped by a signal; the finished cases are kept"), std::string::npos) << e.what();
  }
  killer.join();
  EXPECT_FALSE(running(read_pid(dir + "/c/cases/000/pid")));
}

// A `done` marker is trusted only with the content hash of the case's files (issue #16): a case
// rewritten after it finished (an orphan of a killed campaign did so 13 s after a rerun's marker)
// or a marker without a hash runs again; an untouched case does not.
TEST(CampaignMarkers, ADoneCaseWhoseFilesChangedRunsAgain) {
  const std::string dir = fresh_dir("dibble_campaign_marker");
  const CampaignSpec s = shell_campaign(dir + "/c", "echo result-$RANDOM > \"$1/result.txt\"; echo ran >> \"$1/../../runs.txt\"", 2);
  std::ostringstream log1;
  run_campaign(s, log1);
  EXPECT_TRUE(case_done(dir + "/c/cases/000"));
  EXPECT_TRUE(case_done(dir + "/c/cases/001"));
  EXPECT_EQ(case_content_hash(dir + "/c/cases/000").size(), 16u);
  // The same file contents give the same hash, another byte another.
  const std::string before = case_content_hash(dir + "/c/cases/001");
  EXPECT_EQ(case_content_hash(dir + "/c/cases/001"), before);
  std::ofstream(dir + "/c/cases/001/result.txt", std::ios::app) << "x";
  EXPECT_NE(case_content_hash(dir + "/c/cases/001"), before);
  EXPECT_FALSE(case_done(dir + "/c/cases/001"));
  std::ofstream(dir + "/c/cases/000/done") << "0.5\n";  // a marker as written before the hash
  EXPECT_FALSE(case_done(dir + "/c/cases/000"));
  std::ostringstream log2;
  const auto res = run_campaign(s, log2);
  EXPECT_NE(log2.str().find("2 cases, 0 done before, 2 to run"), std::string::npos) << log2.str();
  EXPECT_NE(log2.str().find("case 001: its files differ from those its done marker records"), std::string::npos) << log2.str();
  std::ostringstream log3;
  run_campaign(s, log3);
  EXPECT_NE(log3.str().find("2 cases, 2 done before, 0 to run"), std::string::npos) << log3.str();
  int runs = 0;
  std::ifstream f(dir + "/c/runs.txt");
  for (std::string l; std::getline(f, l);) ++runs;
  EXPECT_EQ(runs, 4);
}

// A case's notes (what made it that its command line does not say: the loop writes its type's
// results version there) go to notes.txt beside command.txt before it runs; a case without notes
// gets no file, and the notes count among the files its done marker records.
TEST(CampaignMarkers, ACasesNotesAreWrittenBesideItsCommand) {
  const std::string dir = fresh_dir("dibble_campaign_notes");
  CampaignSpec s = shell_campaign(dir + "/c", "cat \"$1/notes.txt\" > \"$1/seen.txt\" 2>/dev/null; true", 2);
  s.cases[0].notes = {"results-version=3", "second line"};
  std::ostringstream log;
  run_campaign(s, log);
  ASSERT_TRUE(case_done(dir + "/c/cases/000")) << log.str();
  EXPECT_EQ(read_text(dir + "/c/cases/000/notes.txt"), "results-version=3\nsecond line\n");
  EXPECT_EQ(read_text(dir + "/c/cases/000/seen.txt"), "results-version=3\nsecond line\n") << "written after the case started";
  EXPECT_FALSE(std::filesystem::exists(dir + "/c/cases/001/notes.txt"));
  std::ofstream(dir + "/c/cases/000/notes.txt", std::ios::app) << "edited\n";
  EXPECT_FALSE(case_done(dir + "/c/cases/000"));
}
