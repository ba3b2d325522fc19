#pragma once
// The Slurm executor of campaigns (issue #18; used by run_campaign when executor.kind = "slurm").
//
// Files in the campaign folder DIR (which the nodes must see at the same path):
//   DIR/slurm/batch-N.sh, batch-N.txt   a job array's script and its task -> case list
//   DIR/slurm/jobs.tsv                   every submitted task: job id, task index, case id
//   DIR/slurm/JOB_TASK.out               Slurm's own output of a task (errors before the case ran)
//   DIR/cases/ID/task.sh                 the case's command line, exactly the local executor's
//   DIR/cases/ID/slurm_exit              the case's exit code and wall time, written by the task
// A case is done when its task exited 0; the submitting process then writes the `done` marker
// (content hash included). Killed and rerun, the submitter adopts tasks still queued or running
// (nothing runs twice), marks cases that finished while it was away, and resubmits only cases
// that are unfinished or failed.
#include <atomic>
#include <iosfwd>
#include <vector>

#include "campaign.h"

namespace dibble::calibration {

// Runs the cases res[todo[...]] on Slurm until each has ended or `stop` is set (then the jobs are
// cancelled with scancel); fills in their states as run_campaign does.
void run_on_slurm(const CampaignSpec& spec, std::vector<CaseResult>& res, const std::vector<size_t>& todo, std::ostream& log,
                  const std::atomic<bool>& stop);

}  // namespace dibble::calibration
