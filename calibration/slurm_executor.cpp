#include "slurm_executor.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "atomic_file.h"
#include "duration.h"

namespace dibble::calibration {
namespace fs = std::filesystem;
namespace {

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

bool on_path(const std::string& tool) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  for (std::string d; std::getline(ss, d, ':');)
    if (!d.empty() && access((d + "/" + tool).c_str(), X_OK) == 0) return true;
  return false;
}

struct ToolResult {
  int status = -1;
  std::string out, err;
};

// Runs a Slurm command (no shell): its exit status, standard output and standard error.
ToolResult run_tool(const std::vector<std::string>& argv) {
  int out_pipe[2], err_pipe[2];
  if (pipe(out_pipe) != 0 || pipe(err_pipe) != 0) throw std::runtime_error("campaign: cannot create a pipe for " + argv[0]);
  // Built before fork: the child may only make async-signal-safe calls until exec (an allocation
  // there deadlocks if another thread held the allocator's lock at the fork).
  std::vector<char*> a;
  for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
  a.push_back(nullptr);
  const std::string exec_failed = "campaign: cannot run " + argv[0] + " (exec failed)\n";
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("campaign: cannot start " + argv[0] + " (fork failed)");
  if (pid == 0) {
    dup2(out_pipe[1], 1), dup2(err_pipe[1], 2);
    close(out_pipe[0]), close(err_pipe[0]), close(out_pipe[1]), close(err_pipe[1]);
    execvp(a[0], a.data());
    [[maybe_unused]] const ssize_t w = write(2, exec_failed.data(), exec_failed.size());
    _exit(127);
  }
  close(out_pipe[1]), close(err_pipe[1]);
  ToolResult r;
  // Slurm's tools print little; reading stdout to its end and then stderr cannot deadlock below
  // the pipe's 64 KB.
  auto drain = [](int fd, std::string& to) {
    char b[4096];
    for (ssize_t n; (n = read(fd, b, sizeof b)) > 0;) to.append(b, static_cast<size_t>(n));
    close(fd);
  };
  drain(out_pipe[0], r.out);
  drain(err_pipe[0], r.err);
  int st = 0;
  waitpid(pid, &st, 0);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  while (!r.err.empty() && (r.err.back() == '\n' || r.err.back() == ' ')) r.err.pop_back();
  return r;
}

// Task states in which a task will still run (or runs): adopted by a rerun, not submitted again.
const std::set<std::string> kWaiting = {"PENDING", "RUNNING", "CONFIGURING", "SUSPENDED", "REQUEUED", "RESIZING", "REQUEUE_HOLD"};

struct Task {
  std::string job, index;  // Slurm's array job id and task index
};

// jobs.tsv: every task ever submitted for this campaign folder, the newest last.
std::map<std::string, Task> read_jobs(const std::string& file) {
  std::map<std::string, Task> by_case;
  std::ifstream in(file);
  for (std::string job, index, id; in >> job >> index >> id;) by_case[id] = {job, index};
  return by_case;
}

// The tasks of our jobs that Slurm still has (pending, running, completing...): "JOB_TASK" -> state.
std::map<std::string, std::string> queued_tasks(const std::set<std::string>& jobs) {
  std::map<std::string, std::string> states;
  if (jobs.empty()) return states;
  std::string list;
  for (const auto& j : jobs) list += (list.empty() ? "" : ",") + j;
  // -r: one line per array task, pending ones too. A job Slurm has forgotten is no error here
  // as long as another is known; when none is, squeue says "Invalid job id".
  const ToolResult r = run_tool({"squeue", "-h", "-r", "-j", list, "-o", "%F_%K %T"});
  if (r.status != 0) {
    if (r.err.find("Invalid job id") != std::string::npos) return states;
    throw std::runtime_error("campaign: squeue failed (exit " + std::to_string(r.status) + "): " + r.err);
  }
  std::istringstream ss(r.out);
  for (std::string task, state; ss >> task >> state;) states[task] = state;
  return states;
}

// What Slurm's accounting says of a task that left the queue without a result, when it keeps
// accounts (sacct fails without slurmdbd: then nothing).
std::string accounted_state(const Task& t) {
  if (!on_path("sacct")) return "";
  const ToolResult r = run_tool({"sacct", "-n", "-P", "-X", "-j", t.job + "_" + t.index, "-o", "State,ExitCode"});
  if (r.status != 0 || r.out.empty()) return "";
  std::string line = r.out.substr(0, r.out.find('\n'));
  for (auto& c : line)
    if (c == '|') c = ' ';
  return line;
}

struct Exit {
  bool ended = false;
  int code = 0;
  double wall = 0;
};

// DIR/cases/ID/slurm_exit: "EXIT_CODE START END" (seconds since the epoch), by the task.
Exit read_exit(const std::string& dir) {
  std::ifstream in(dir + "/slurm_exit");
  Exit e;
  double start = 0, end = 0;
  if (in >> e.code >> start >> end) e.ended = true, e.wall = end - start;
  return e;
}

std::string batch_script(const std::string& dir, const std::string& list) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# A job array of dibble campaign " << dir << " (written by dibble; task k runs line k + 1 of the list).\n"
    << "id=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " << shell_quoted(list) << ")\n"
    << "case_dir=" << shell_quoted(dir + "/cases") << "/$id\n"
    << "if [ -z \"$id\" ] || [ ! -f \"$case_dir/task.sh\" ]; then\n"
    << "  echo \"dibble: node $(hostname) does not see case '$id' of the campaign folder " << dir
    << " (it must be on a filesystem shared by the submitting machine and the nodes, at the same path)\" >&2\n"
    << "  exit 3\n"
    << "fi\n"
    << "start=$(date +%s.%N)\n"
    << "bash \"$case_dir/task.sh\"\n"
    << "rc=$?\n"
    << "echo \"$rc $start $(date +%s.%N)\" > \"$case_dir/slurm_exit.partial\" && mv \"$case_dir/slurm_exit.partial\" \"$case_dir/slurm_exit\"\n"
    << "exit $rc\n";
  return s.str();
}

}  // namespace

void run_on_slurm(const CampaignSpec& spec, std::vector<CaseResult>& res, const std::vector<size_t>& todo, std::ostream& log,
                  const std::atomic<bool>& stop) {
  using clock = std::chrono::steady_clock;
  const ExecutorSpec& ex = spec.executor;
  for (const char* tool : {"sbatch", "squeue", "scancel"})
    if (!on_path(tool))
      throw std::runtime_error(std::string("--executor slurm: ") + tool + " is not on PATH (install slurm-client, or load the "
                               "cluster's Slurm module)");
  // The nodes find everything by absolute path: the folder must be shared at the same path.
  const std::string dir = fs::absolute(spec.dir).lexically_normal().string();
  const std::string sdir = dir + "/slurm";
  fs::create_directories(sdir);
  const std::string jobs_file = sdir + "/jobs.tsv";

  // 1. Tasks of an earlier submission of this folder: adopt those Slurm still has, take the
  //    results of those that finished meanwhile; the rest is submitted again.
  std::map<size_t, Task> outstanding;  // case index -> its task
  const auto earlier = read_jobs(jobs_file);
  std::set<std::string> earlier_jobs;
  for (const auto& [id, t] : earlier) earlier_jobs.insert(t.job);
  const auto queued_before = queued_tasks(earlier_jobs);
  std::vector<size_t> submit;
  size_t adopted = 0;
  for (size_t k : todo) {
    auto it = earlier.find(res[k].id);
    const auto q = it == earlier.end() ? queued_before.end() : queued_before.find(it->second.job + "_" + it->second.index);
    if (q != queued_before.end() && kWaiting.count(q->second)) {
      outstanding[k] = it->second;
      ++adopted;
      continue;
    }
    const Exit e = read_exit(res[k].dir);
    if (it != earlier.end() && e.ended && e.code == 0 && fs::exists(res[k].dir + "/task.sh")) {
      mark_case_done(res[k].dir, e.wall);  // finished while no submitter watched
      res[k].state = CaseResult::State::Done, res[k].wall_time = e.wall;
      continue;
    }
    submit.push_back(k);
  }
  if (adopted) log << "campaign: " << adopted << " case(s) still queued or running on Slurm from an earlier submission: waiting for them" << std::endl;

  // 2. Submit the rest as job arrays of at most array_batch tasks.
  size_t batch_no = 0;
  while (fs::exists(sdir + "/batch-" + std::to_string(batch_no) + ".sh")) ++batch_no;
  std::set<std::string> our_jobs;
  for (const auto& [k, t] : outstanding) our_jobs.insert(t.job);
  for (size_t from = 0; from < submit.size() && !stop.load(); from += static_cast<size_t>(ex.array_batch)) {
    const size_t to = std::min(submit.size(), from + static_cast<size_t>(ex.array_batch));
    std::string list_text;
    for (size_t i = from; i < to; ++i) {
      CaseResult& c = res[submit[i]];
      fs::remove_all(c.dir);  // a case without `done` starts over, as with the local executor
      fs::create_directories(c.dir);
      const auto argv = case_command(spec, spec.cases[submit[i]], c.dir);
      // From the submitting command's folder, as the local executor runs it: relative paths in
      // the command line (the scenario, --out) mean the same on the node.
      std::string line = "cd " + shell_quoted(fs::current_path().string()) + " &&";
      if (spec.threads > 1) line += " OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}";
      line += " exec";
      for (const auto& a : argv) line += " " + shell_quoted(a);
      write_file_atomically(c.dir + "/task.sh", "# case " + c.id + " of campaign " + dir + "\n" + line + " > " +
                                                    shell_quoted(fs::absolute(c.dir).string() + "/log.txt") + " 2>&1\n");
      list_text += c.id + "\n";
    }
    const std::string base = sdir + "/batch-" + std::to_string(batch_no++);
    write_file_atomically(base + ".txt", list_text);
    write_file_atomically(base + ".sh", batch_script(dir, base + ".txt"));
    std::vector<std::string> argv{"sbatch", "--parsable", "--job-name=dibble-" + fs::path(dir).filename().string(),
                                  "--array=0-" + std::to_string(to - from - 1) + "%" + std::to_string(spec.jobs),  // --jobs at once
                                  "--output=" + sdir + "/%A_%a.out", "--cpus-per-task=" + std::to_string(spec.threads)};
    if (!ex.partition.empty()) argv.push_back("--partition=" + ex.partition);
    if (!ex.time_limit.empty()) argv.push_back("--time=" + ex.time_limit);
    if (!ex.memory.empty()) argv.push_back("--mem=" + ex.memory);
    if (!ex.account.empty()) argv.push_back("--account=" + ex.account);
    argv.insert(argv.end(), ex.sbatch_options.begin(), ex.sbatch_options.end());
    argv.push_back(base + ".sh");
    const ToolResult r = run_tool(argv);
    const std::string job = r.out.substr(0, r.out.find_first_of(";\n"));
    if (r.status != 0 || job.empty() || job.find_first_not_of("0123456789") != std::string::npos) {
      std::string cmd;
      for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
      throw std::runtime_error("campaign: Slurm refused the submission (sbatch exit " + std::to_string(r.status) + "): " +
                               (r.err.empty() ? r.out : r.err) + "\n  the command: " + cmd);
    }
    std::string rows;
    for (size_t i = from; i < to; ++i) {
      outstanding[submit[i]] = {job, std::to_string(i - from)};
      rows += job + "\t" + std::to_string(i - from) + "\t" + res[submit[i]].id + "\n";
    }
    std::ofstream(jobs_file, std::ios::app) << rows;  // appended whole lines: a torn last line is skipped by read_jobs
    our_jobs.insert(job);
    log << "campaign: submitted " << to - from << " case(s) as Slurm job array " << job << " (" << base << ".sh)" << std::endl;
  }

  // 3. Watch: a case ends when its task wrote slurm_exit, or left the queue without it.
  const auto t0 = clock::now();
  auto last_print = t0;
  size_t finished = 0, failed = 0;
  double wall_sum = 0;
  const size_t total = outstanding.size();
  std::map<size_t, int> missing_polls;  // tasks neither queued nor ended: a node's file system may lag
  while (!outstanding.empty() && !stop.load()) {
    const auto queued = queued_tasks(our_jobs);
    size_t running = 0, pending = 0;
    for (auto it = outstanding.begin(); it != outstanding.end();) {
      const size_t k = it->first;
      const Task& t = it->second;
      CaseResult& c = res[k];
      const Exit e = read_exit(c.dir);
      const auto q = queued.find(t.job + "_" + t.index);
      if (!e.ended && q != queued.end()) {
        (q->second == "PENDING" ? pending : running) += 1;
        ++it;
        continue;
      }
      if (!e.ended && ++missing_polls[k] < 3) {
        ++it;
        continue;
      }
      const std::string slurm_log = sdir + "/" + t.job + "_" + t.index + ".out";
      if (e.ended && e.code == 0) {
        mark_case_done(c.dir, e.wall);
        c.state = CaseResult::State::Done, c.wall_time = e.wall, c.exit_code = 0;
        ++finished, wall_sum += e.wall;
        log << "case " << c.id << " done in " << format_duration(e.wall) << " (Slurm " << t.job << "_" << t.index << ")";
      } else {
        c.state = CaseResult::State::Failed;
        c.exit_code = e.ended ? e.code : -1;
        ++failed;
        const std::string acct = e.ended ? "" : accounted_state(t);
        log << "case " << c.id << " FAILED on Slurm " << t.job << "_" << t.index << " ("
            << (e.ended ? "exit " + std::to_string(e.code) + ", see " + c.dir + "/log.txt"
                        : "ended without a result" + (acct.empty() ? std::string() : ": " + acct) +
                              "; cancelled, past its time limit, or a node that cannot see the folder?")
            << "; Slurm's log " << slurm_log << ")";
      }
      const size_t ended = finished + failed, left = total - ended;
      log << "; " << ended << "/" << total << " ended";
      if (finished && left) log << ", ETA " << format_duration(std::chrono::duration<double>(clock::now() - t0).count() / ended * left);
      log << std::endl;
      it = outstanding.erase(it);
    }
    if (outstanding.empty()) break;
    if (spec.progress_interval > 0 && std::chrono::duration<double>(clock::now() - last_print).count() >= spec.progress_interval) {
      last_print = clock::now();
      log << "campaign: " << finished << " finished, " << running << " running, " << pending << " pending, " << failed
          << " failed on Slurm (" << format_duration(std::chrono::duration<double>(clock::now() - t0).count()) << " so far)" << std::endl;
    }
    // Sleep in short steps: a stop must not wait for the next poll.
    const auto until = clock::now() + std::chrono::duration<double>(ex.poll_interval);
    while (clock::now() < until && !stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  // 4. Stopped: cancel our jobs (their tasks end as the local executor's interrupted cases).
  if (stop.load() && !outstanding.empty()) {
    std::vector<std::string> argv{"scancel"};
    std::set<std::string> jobs;
    for (const auto& [k, t] : outstanding) jobs.insert(t.job);
    argv.insert(argv.end(), jobs.begin(), jobs.end());
    const ToolResult r = run_tool(argv);
    std::string list;
    for (const auto& j : jobs) list += " " + j;
    log << "campaign: stopping: scancel" << list << (r.status == 0 ? "" : " failed: " + r.err) << " (" << outstanding.size()
        << " case(s) interrupted; rerun to resume)" << std::endl;
    for (const auto& [k, t] : outstanding) res[k].state = CaseResult::State::Interrupted;
  }
}

}  // namespace dibble::calibration
