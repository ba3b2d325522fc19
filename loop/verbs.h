#pragma once
// The loop's verbs as library calls (the CLI's compare, diagnose, recalibrate, synthesize, history
// are these and nothing more): a user's measurements, a model version, and where to work.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "campaign.h"

namespace dibble::loop {

struct Request {
  std::string measurements;  // measurement file (measurements.h)
  std::string model;         // model version file (model_version.h); "" = the scenarios as they are
  std::string out = "loop";  // working folder: runs pool, reports
  std::string beds;          // settled beds shared by model versions (default OUT/beds)
  std::string ledger;        // model ledger folder ("" = none)
  std::string name;          // name of the model a verb writes
  std::vector<std::string> sets;    // extra --set for every experiment
  std::vector<std::string> ranges;  // diagnose: NAME=LO:HI (an effect, mechanism effect or parameter)
  std::vector<std::string> candidates;  // diagnose: effects, mechanism, parameters or names (default: all)
  double alpha = 0.05;              // diagnose: false-alarm rate of each selection step
  int max_effects = 3;              // diagnose: forward selection stops there
  std::vector<std::string> fits;    // recalibrate: KEY=LOW:HIGH
  int replicates = 1;               // recalibrate: packings per design point (their mean is fitted)
  int correct = 0;                  // recalibrate: corrections of the surfaces by a run at the optimum
  std::vector<std::string> only;    // the measurement file's experiments to use, by name (default: all)
  int jobs = 2, threads = 1;
  calibration::ExecutorSpec executor;  // where the runs go (local, or a Slurm cluster)
  bool no_scatter = false, from_beds = false;
  bool no_check = false;  // diagnose: do not run the proposed model to check the verdict
};

// What the request's models are fitted to and judged by, for the ledger: the measurement file,
// with the experiments named when --only picked some.
std::string data_label(const Request& r);
// The end of a verb's report folder (compare-MODEL..., diagnose-MODEL...): "" for the whole file,
// "-" and the --only names joined by "+" otherwise, so that one model judged on two subsets keeps
// both reports.
std::string folder_suffix(const Request& r);

int compare(const Request& r, std::ostream& log);
int diagnose(const Request& r, std::ostream& log);
// Fits the --fit keys (any number) on a 3-level full factorial design (calibration/design.h),
// one quadratic surface per measured sample (calibration/response_surface.h), chi-square
// minimised over the box (calibration/optimise.h), then a verification ensemble run.
int recalibrate(const Request& r, std::ostream& log);
// Measurements made by a model (a twin experiment): the template's experiments, channels, sample
// times and uncertainties; values = the model + Gaussian noise of the stated uncertainty.
int synthesize(const Request& r, const std::string& file, uint64_t noise_seed, std::ostream& log);
int history(const std::string& ledger, std::ostream& log);

}  // namespace dibble::loop
