#pragma once
// A campaign: many runs of one scenario that differ in a few keys (the cases of a design of
// experiments, or of a what-if sweep), run as parallel processes of the dibble program.
//
// Layout of the campaign folder DIR:
//   DIR/cases.csv            id and overrides of every case (the campaign's definition)
//   DIR/cases/ID/            the case's output (--out), its log.txt, and when it succeeded a
//                            `done` marker (written by rename after the process exited with 0;
//                            it holds the content hash of the case's files, see case_done)
// Resuming: a case with a valid `done` marker is never run again; a case without one (killed, failed,
// or not started) is run from the beginning into a cleaned folder. So killing the campaign at any
// moment loses no finished case and repeats none. The definition may not change under an
// existing folder (refused, naming the first case that differs).
#include <atomic>
#include <iosfwd>
#include <string>
#include <vector>

namespace dibble::calibration {

struct CampaignCase {
  std::string id;                      // folder name, e.g. "003"
  std::vector<std::string> overrides;  // "section.key=value"
  std::vector<std::string> args = {};  // arguments of this case after the campaign's command (its scenario, --from ...)
  // Lines written to the case folder's notes.txt beside command.txt (none: no file): what made the
  // run that its command line does not say (the loop: its experiment type's results version).
  std::vector<std::string> notes = {};
};

// Where a campaign's cases run (issue #18). local: processes of this machine, `jobs` at a time.
// slurm: one job array per batch of unfinished cases, each task the same command line the local
// executor runs, into the same case folder (slurm_executor.cpp); the campaign folder must be on a
// filesystem the nodes share with this machine, and the nodes need the same dibble build.
struct ExecutorSpec {
  std::string kind = "local";               // local | slurm
  std::string partition, time_limit, memory, account;  // sbatch --partition --time --mem --account ("": the cluster's default)
  std::vector<std::string> sbatch_options;  // further sbatch options, passed as given (e.g. "--qos=short")
  int array_batch = 1000;                   // most tasks in one job array (Slurm's MaxArraySize is 1001 by default)
  double poll_interval = 5;                 // [s] between squeue polls
};

// Reads an executor file: a TOML [executor] table (kind, partition, time, memory, account,
// sbatch_options, array_batch, poll_interval); errors name the file, line and key.
ExecutorSpec read_executor_file(const std::string& path);

struct CampaignSpec {
  std::string dir;                     // campaign folder
  std::string program;                 // the dibble executable
  std::vector<std::string> command;    // arguments before the case's own: e.g. {"run", "scenario.toml", "--from", "ck.h5"}
  std::vector<CampaignCase> cases;
  int jobs = 1;                        // processes at a time
  int threads = 1;                     // --threads of each process
  double progress_interval = 10;       // seconds between progress lines (0 = only at case ends)
  // Case ids name their content (a hash of arguments and overrides): the folder is a pool that
  // campaigns add cases to, and a case already done in it is reused by any campaign that needs it.
  bool keyed_by_content = false;
  // Seconds a stopped case has to end on SIGINT before SIGTERM (and as long again before SIGKILL).
  double stop_grace = 15;
  ExecutorSpec executor;
};

// The command line of one case (program, the campaign's command, the case's arguments, --out,
// --threads, its --set overrides): the same whichever executor runs it. Also written to
// DIR/command.txt, for the user.
std::vector<std::string> case_command(const CampaignSpec& spec, const CampaignCase& c, const std::string& dir);

// An id for a case that names its content: PREFIX-xxxxxxxx (FNV-1a of its arguments and overrides).
std::string content_id(const std::string& prefix, const std::vector<std::string>& args, const std::vector<std::string>& overrides);

struct CaseResult {
  std::string id, dir;
  enum class State { Done, AlreadyDone, Failed, Interrupted, NotRun } state = State::NotRun;
  int exit_code = 0;
  double wall_time = 0;  // [s] of this run (AlreadyDone: of the run that finished it)
};

// Runs the cases that are not done yet; returns every case's state. `stop` (e.g. set on Ctrl-C)
// stops launching new cases; running ones receive SIGINT and end as Interrupted (SIGTERM, then
// SIGKILL, when they do not end within stop_grace). Without `stop`, the campaign catches SIGINT and
// SIGTERM itself while it runs, stops so, and then throws (finished cases kept). Every case dies
// with the campaign's process, even when that is killed with SIGKILL.
std::vector<CaseResult> run_campaign(const CampaignSpec& spec, std::ostream& log, const std::atomic<bool>* stop = nullptr);

// The path of the running dibble program (/proc/self/exe): what a campaign launches.
// A process that is not the dibble CLI (the Python module) sets the CLI's path here first.
std::string this_program();
void set_program(const std::string& path);

// The folder of one case.
std::string case_dir(const CampaignSpec& spec, const std::string& id);
// A case is done when its `done` marker exists and holds the content hash of the case's files as
// they were when it finished (a case rewritten later, e.g. by an orphaned process, is not done).
bool case_done(const std::string& case_dir);
// FNV-1a (64 bit, hex) over every file of the folder but the marker: relative path, size, bytes.
std::string case_content_hash(const std::string& case_dir);
// Writes the marker (wall time, content hash) atomically: written beside it, then renamed.
void mark_case_done(const std::string& case_dir, double wall_time);
// The wall time a done case's marker records (0 when there is none).
double case_wall_time(const std::string& case_dir);

}  // namespace dibble::calibration
