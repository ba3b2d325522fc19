#include "campaign.h"
#include "atomic_file.h"

#include "duration.h"
#include "slurm_executor.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fcntl.h>

#include <cstdlib>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <mutex>
#include <set>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace dibble::calibration {
namespace fs = std::filesystem;
namespace {

std::string csv_line(const CampaignCase& c) {
  std::string s = c.id;
  for (const auto& a : c.args) s += ",<" + a + ">";
  for (const auto& o : c.overrides) s += ",\"" + o + "\"";
  return s;
}

// The campaign's definition, written once; an existing folder must hold the same one.
void check_definition(const CampaignSpec& spec) {
  const std::string path = spec.dir + "/cases.csv";
  std::ostringstream def;
  def << "# dibble campaign: " << spec.program;
  for (const auto& a : spec.command) def << " " << a;
  def << "\nid,overrides...\n";
  for (const auto& c : spec.cases) def << csv_line(c) << "\n";
  if (fs::exists(path) && spec.keyed_by_content) {  // a pool: add the cases it does not list yet
    std::ifstream f(path);
    std::set<std::string> have;
    std::string text;
    for (std::string line; std::getline(f, line);) have.insert(line), text += line + "\n";
    bool added = false;
    for (const auto& c : spec.cases)
      if (have.insert(csv_line(c)).second) text += csv_line(c) + "\n", added = true;
    if (added) write_file_atomically(path, text);  // whole, never a half-appended line
    return;
  }
  if (fs::exists(path)) {
    std::ifstream f(path);
    std::string line;
    std::vector<std::string> old;
    while (std::getline(f, line)) old.push_back(line);
    std::istringstream now(def.str());
    size_t k = 0;
    // The first line names the program: the same campaign resumed by a dibble installed elsewhere
    // (a rebuild, another copy) is still the same campaign; its command and cases must match.
    auto command_of = [](const std::string& l) {
      const size_t at = l.find(' ', std::string("# dibble campaign: ").size());
      return at == std::string::npos ? std::string() : l.substr(at);
    };
    while (std::getline(now, line)) {
      if (k >= old.size() || (k == 0 ? command_of(old[k]) != command_of(line) : old[k] != line))
        throw std::runtime_error("campaign folder " + spec.dir + " holds another campaign (" + path + ", line " +
                                 std::to_string(k + 1) + ": '" + (k < old.size() ? old[k] : "") + "' vs '" + line +
                                 "'); use another output folder or remove it");
      ++k;
    }
    if (k != old.size()) throw std::runtime_error("campaign folder " + spec.dir + " holds a campaign with more cases (" + path + ")");
    return;
  }
  fs::create_directories(spec.dir);
  write_file_atomically(path, def.str());
}

pid_t launch(const CampaignSpec& spec, const CampaignCase& c, const std::string& dir) {
  // Everything the child needs is built here, before fork: between fork and exec the child may
  // only make async-signal-safe calls. One that allocates (a string, a vector, setenv) deadlocks
  // when another thread of the campaign held the allocator's lock at the fork; a case then hung
  // before exec until the stop killed it (seen under ASan, issue #17's CI).
  std::vector<std::string> args = case_command(spec, c, dir);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // More threads than cores: OpenMP threads that spin at barriers (libgomp's default) steal the
  // cores the other cases need, measured 5x slower with two cores loaded; sleeping waits cost
  // little. The user's own OMP_WAIT_POLICY wins.
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) env_strings.emplace_back(*e);
  if (static_cast<unsigned>(spec.jobs * spec.threads) > std::thread::hardware_concurrency() && !std::getenv("OMP_WAIT_POLICY"))
    env_strings.emplace_back("OMP_WAIT_POLICY=PASSIVE");
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  const std::string log_path = dir + "/log.txt";
  const std::string exec_failed = "campaign: cannot run " + spec.program + " (exec failed)\n";
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("campaign: cannot start a process (fork failed)");
  if (pid == 0) {
    // A case dies with its campaign, however the campaign ends (kill -9 included: no orphan that
    // rewrites its folder after a rerun), and is a process group of its own, so that the
    // campaign's signal reaches everything the case started.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);  // the campaign died before the line above
    setpgid(0, 0);
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) dup2(fd, 1), dup2(fd, 2), close(fd);
    signal(SIGINT, SIG_DFL);
    execve(spec.program.c_str(), argv.data(), envp.data());
    [[maybe_unused]] const ssize_t w = write(2, exec_failed.data(), exec_failed.size());
    _exit(127);
  }
  return pid;
}


}  // namespace

std::vector<std::string> case_command(const CampaignSpec& spec, const CampaignCase& c, const std::string& dir) {
  std::vector<std::string> args{spec.program};
  args.insert(args.end(), spec.command.begin(), spec.command.end());
  args.insert(args.end(), c.args.begin(), c.args.end());
  args.insert(args.end(), {"--out", dir, "--threads", std::to_string(spec.threads)});
  for (const auto& o : c.overrides) args.insert(args.end(), {"--set", o});
  write_file_atomically(dir + "/command.txt", [&] {
    std::string s;
    for (const auto& a : args) s += a + " ";
    return s + "\n";
  }());
  if (!c.notes.empty())
    write_file_atomically(dir + "/notes.txt", [&] {
      std::string s;
      for (const auto& n : c.notes) s += n + "\n";
      return s;
    }());
  return args;
}

static std::string& program_override() {
  static std::string p;
  return p;
}
void set_program(const std::string& path) { program_override() = path; }

std::string this_program() {
  if (!program_override().empty()) return program_override();
  char b[4096];
  const ssize_t n = readlink("/proc/self/exe", b, sizeof b - 1);
  if (n <= 0) throw std::runtime_error("campaign: cannot find the dibble program (/proc/self/exe)");
  return std::string(b, n);
}

std::string content_id(const std::string& prefix, const std::vector<std::string>& args, const std::vector<std::string>& overrides) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bit
  auto add = [&](const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;  // separator
  };
  for (const auto& a : args) add(a);
  add("--");
  for (const auto& o : overrides) add(o);
  char b[20];
  std::snprintf(b, sizeof b, "%08llx", static_cast<unsigned long long>(h >> 32));
  return prefix + "-" + b;
}

std::string case_dir(const CampaignSpec& spec, const std::string& id) { return spec.dir + "/cases/" + id; }
namespace {

// The files of a case folder in a fixed order, with what identifies their state cheaply.
struct FileState {
  std::string rel;
  uintmax_t size;
  fs::file_time_type mtime;
  bool operator==(const FileState&) const = default;
};

std::vector<FileState> case_files(const std::string& dir) {
  std::vector<FileState> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string rel = fs::relative(it->path(), dir, ec).string();
    if (rel == "done" || rel == "done.partial") continue;
    files.push_back({rel, it->file_size(ec), it->last_write_time(ec)});
  }
  std::sort(files.begin(), files.end(), [](const FileState& a, const FileState& b) { return a.rel < b.rel; });
  return files;
}

std::string hash_files(const std::string& dir, const std::vector<FileState>& files) {
  uint64_t h = 1469598103934665603ull;
  auto add = [&](const char* p, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(p[i])) * 1099511628211ull;
  };
  std::vector<char> buf(1 << 20);
  for (const auto& f : files) {
    add(f.rel.c_str(), f.rel.size() + 1);
    const std::string size = std::to_string(f.size);
    add(size.c_str(), size.size() + 1);
    std::ifstream in(dir + "/" + f.rel, std::ios::binary);
    while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0) add(buf.data(), static_cast<size_t>(in.gcount()));
  }
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

// Folders whose hash was checked in this process, with their files' sizes and times then: the
// loop asks about the same beds many times, and rereading megabytes each time is waste.
std::mutex g_verified_mutex;
std::map<std::string, std::vector<FileState>> g_verified;

}  // namespace

std::string case_content_hash(const std::string& dir) { return hash_files(dir, case_files(dir)); }

bool case_done(const std::string& dir) {
  std::ifstream in(dir + "/done");
  if (!in) return false;
  double wall = 0;
  std::string word, hash;
  if (!(in >> wall >> word >> hash) || word != "content") return false;  // no hash (before issue #16): not trusted
  const auto files = case_files(dir);
  {
    std::lock_guard<std::mutex> lock(g_verified_mutex);
    auto it = g_verified.find(dir);
    if (it != g_verified.end() && it->second == files) return true;
  }
  if (hash_files(dir, files) != hash) return false;
  std::lock_guard<std::mutex> lock(g_verified_mutex);
  g_verified[dir] = files;
  return true;
}

void mark_case_done(const std::string& dir, double wall_time) {
  const std::string hash = case_content_hash(dir);
  {
    std::ofstream out(dir + "/done.partial");
    out << wall_time << "\ncontent " << hash << "\n";
    if (!out.flush()) throw std::runtime_error(dir + "/done.partial: cannot write the case's done marker (disk full?)");
  }
  fs::rename(dir + "/done.partial", dir + "/done");
}

double case_wall_time(const std::string& dir) {
  double wall = 0;
  std::ifstream(dir + "/done") >> wall;
  return wall;
}

namespace {

std::atomic<bool> g_signalled{false};
void on_signal(int) { g_signalled = true; }

// While a campaign runs without a caller's stop flag, SIGINT and SIGTERM stop it (its cases are
// interrupted and it waits for them) instead of killing the campaign alone; the old handlers come
// back when it returns.
class SignalGuard {
 public:
  explicit SignalGuard(bool own) : own_(own) {
    if (!own_) return;
    g_signalled = false;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalGuard() {
    if (!own_) return;
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  bool own_;
  struct sigaction old_int_ {}, old_term_ {};
};

void signal_case(pid_t pid, int sig) {
  if (kill(-pid, sig) != 0) kill(pid, sig);  // its process group; the case alone if it has none yet
}

}  // namespace

std::vector<CaseResult> run_campaign(const CampaignSpec& spec, std::ostream& log, const std::atomic<bool>* stop) {
  using clock = std::chrono::steady_clock;
  const SignalGuard guard(stop == nullptr);
  if (!stop) stop = &g_signalled;
  if (spec.jobs < 1 || spec.threads < 1) throw std::invalid_argument("campaign: jobs and threads must be at least 1");
  check_definition(spec);
  std::vector<CaseResult> res(spec.cases.size());
  std::vector<size_t> todo;
  for (size_t k = 0; k < spec.cases.size(); ++k) {
    res[k].id = spec.cases[k].id;
    res[k].dir = case_dir(spec, res[k].id);
    if (case_done(res[k].dir)) {
      res[k].state = CaseResult::State::AlreadyDone;
      res[k].wall_time = case_wall_time(res[k].dir);
    } else {
      if (fs::exists(res[k].dir + "/done"))
        log << "case " << res[k].id << ": its files differ from those its done marker records (changed after it finished?): it runs again"
            << std::endl;
      todo.push_back(k);
    }
  }
  const bool slurm = spec.executor.kind == "slurm";
  if (!slurm && spec.executor.kind != "local")
    throw std::invalid_argument("campaign: executor '" + spec.executor.kind + "' is not one of local, slurm");
  log << "campaign " << spec.dir << ": " << spec.cases.size() << " cases, " << spec.cases.size() - todo.size()
      << " done before, " << todo.size() << " to run, " << spec.jobs << " at a time x " << spec.threads << " thread(s)"
      << (slurm ? " on Slurm" : "") << std::endl;
  if (slurm) {
    run_on_slurm(spec, res, todo, log, *stop);
    if (stop->load() && stop == &g_signalled)
      throw std::runtime_error("campaign " + spec.dir + ": stopped by a signal (its Slurm jobs cancelled); the finished cases are "
                               "kept: rerun the same command to resume");
    return res;
  }
  struct Running {
    size_t k;
    clock::time_point start;
  };
  std::map<pid_t, Running> running;
  size_t next = 0, finished = 0;
  double wall_sum = 0;
  const auto t0 = clock::now();
  auto last_print = t0;
  bool interrupted = false;
  clock::time_point stopped_at;
  int escalation = 0;  // after the SIGINT: 1 = SIGTERM sent, 2 = SIGKILL sent
  // Until every launched case has ended; when stopped, no more are launched.
  while ((!interrupted && next < todo.size()) || !running.empty()) {
    if (stop->load() && !interrupted) {
      interrupted = true;
      stopped_at = clock::now();
      log << "campaign: stopping (" << running.size() << " running case(s) interrupted; rerun to resume)" << std::endl;
      for (auto& [pid, r] : running) signal_case(pid, SIGINT);
    }
    // A case that does not end on SIGINT (it writes its last frame and checkpoint first) gets
    // SIGTERM after stop_grace and SIGKILL after twice that: a stopped campaign always ends.
    if (interrupted && escalation < 2 && !running.empty()) {
      const double since = std::chrono::duration<double>(clock::now() - stopped_at).count();
      if (since > spec.stop_grace * (escalation + 1)) {
        ++escalation;
        log << "campaign: " << running.size() << " case(s) still running; sending " << (escalation == 1 ? "SIGTERM" : "SIGKILL")
            << std::endl;
        for (auto& [pid, r] : running) signal_case(pid, escalation == 1 ? SIGTERM : SIGKILL);
      }
    }
    while (!interrupted && next < todo.size() && static_cast<int>(running.size()) < spec.jobs) {
      const size_t k = todo[next++];
      const std::string dir = res[k].dir;
      fs::remove_all(dir);  // a case without `done` starts over
      fs::create_directories(dir);
      running[launch(spec, spec.cases[k], dir)] = {k, clock::now()};
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      const Running r = running[pid];
      running.erase(pid);
      CaseResult& c = res[r.k];
      c.wall_time = std::chrono::duration<double>(clock::now() - r.start).count();
      c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (c.exit_code == 0) {
        mark_case_done(c.dir, c.wall_time);
        c.state = CaseResult::State::Done;
        wall_sum += c.wall_time;
        ++finished;
      } else {
        c.state = interrupted || c.exit_code == 130 ? CaseResult::State::Interrupted : CaseResult::State::Failed;
      }
      const double el = std::chrono::duration<double>(clock::now() - t0).count();
      const size_t left = todo.size() - next + running.size();
      log << "case " << c.id << (c.state == CaseResult::State::Done ? " done" : c.state == CaseResult::State::Failed ? " FAILED" : " interrupted")
          << " in " << format_duration(c.wall_time) << (c.exit_code ? " (exit " + std::to_string(c.exit_code) + ", see " + c.dir + "/log.txt)" : "")
          << "; " << finished << "/" << todo.size() << " finished, " << running.size() << " running";
      if (finished && left && !interrupted)
        log << ", ETA " << format_duration(el / finished * left);
      log << std::endl;
      continue;
    }
    if (spec.progress_interval > 0 && std::chrono::duration<double>(clock::now() - last_print).count() >= spec.progress_interval &&
        !running.empty()) {
      last_print = clock::now();
      log << "campaign: " << finished << "/" << todo.size() << " finished, running";
      for (const auto& [p, r] : running) log << " " << res[r.k].id;
      log << " (" << format_duration(std::chrono::duration<double>(clock::now() - t0).count()) << " so far)" << std::endl;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (interrupted && stop == &g_signalled)
    throw std::runtime_error("campaign " + spec.dir + ": stopped by a signal; the finished cases are kept: rerun the same command "
                             "to resume");
  return res;
}

}  // namespace dibble::calibration
