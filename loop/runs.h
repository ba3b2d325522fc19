#pragma once
// Running a model on every experiment of a measurement file: each experiment continuing from its
// settled bed (made once per model), variants of the model (perturbations, fits, replicate
// packings) as one resumable campaign in a content-keyed run pool (OUT/runs: a run another
// command already made is reused), the model's own scatter over packings, and the ensemble mean.
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "campaign.h"
#include "misfit_table.h"
#include "model_version.h"

namespace dibble::loop {

struct LoopOptions {
  std::string out = "loop";  // working folder
  std::string beds;          // settled beds (default OUT/beds): made once by the first model run on it
  int jobs = 2, threads = 1;
  calibration::ExecutorSpec executor;
  bool scatter = true;       // estimate the model's own scatter from a replicate packing
  // Variants continue from the beds settled by the first model (fast: only the test itself runs).
  // Off by default: a soil effect acts while the soil settles too (cohesion leaves a looser bed),
  // so every variant runs from t = 0 with the same packing seed (common random numbers).
  bool from_beds = false;
  // With from_beds: the model whose beds these are, when it is not the one run. A diagnosis' check
  // (loop/verbs.cpp) runs its proposed model from the diagnosed model's beds, as its probes ran
  // (the proposal is the diagnosed model with the probed parameters at their fitted values); any
  // other model version given another model's beds is refused (run_variants).
  const ModelVersion* beds_settled_by = nullptr;
};

// A variation of the model: extra overrides on top of the model version's.
struct Variant {
  std::string id;
  std::vector<std::string> sets;
  std::vector<std::string> only_types = {};  // when set: other experiment types take the model's own run
  std::map<std::string, std::vector<std::string>> by_experiment = {};  // further overrides per experiment name
  // Continue from the settled beds even without --from-beds: the variant does not change how the
  // soil settles (a mechanism effect acts from the planter's start, after the bed's checkpoint).
  bool from_bed = false;
  bool fresh_packing = false;  // never from a bed (a replicate packing)
};


// The run pool's id of a run of experiment `e` with these arguments and overrides: their content,
// and the type's results version when it is past 1 (experiment_type.h: runs made by a dibble that
// computed the type otherwise get other ids, and are not reused).
std::string pool_run_id(const std::string& prefix, const Experiment& e, std::vector<std::string> args,
                        const std::vector<std::string>& overrides);

// Runs every variant on every experiment (variant "base" = the model itself: the bed run when the
// bed is this model's), as one
// resumable campaign of parallel processes under OUT/runs/BATCH; returns one response per variant.
std::vector<Response> run_variants(const std::vector<Experiment>& ex, const ModelVersion& m, const std::vector<Variant>& v,
                                   const LoopOptions& o, const std::string& batch, std::ostream& log);

// The model's own scatter, per channel and sample: the standard deviation of the model over its
// own packing and five replicate packings (other factory seeds), its variance averaged over +-8
// samples. Local, because the noise is not stationary (none before the tool meets the soil). Combined with the
// stated uncertainty in quadrature. Empty when o.scatter is off.
using Scatter = std::vector<std::vector<double>>;
inline constexpr int kScatterReplicates = 5;  // the replicate packings model_scatter runs (ids rep1 ... rep5)
Scatter model_scatter(const std::vector<Experiment>& ex, const ModelVersion& m, const Response& base, const LoopOptions& o,
                      std::ostream& log);
void add_scatter(Response& r, const Scatter& scatter);
// The degrees of freedom of model_scatter's variance per sample (noise_model.h: estimated
// variances), for samples at t whose packing noise has correlation time tau.
std::vector<double> scatter_dof(const std::vector<double>& t, double tau);
// ... of any such local spread: `runs` realisations, variance averaged over +-window samples.
std::vector<double> spread_dof(const std::vector<double>& t, double tau, int runs, int window);

// The model as the mean over its own packing and `replicates` others (factory seeds + 1000 k):
// what a model predicts for a test, without one packing's particle-scale noise. Each sample's
// uncertainty becomes sqrt(stated^2 + s^2 / n), s the realisations' local standard deviation
// pooled with the kept model scatter (model_scatter, made when missing), weighted by their
// degrees of freedom.
// With replicates = 0 (or o.scatter off) the single run with the scatter of model_scatter.
Response ensemble_response(const std::vector<Experiment>& ex, const ModelVersion& m, const std::vector<std::string>& extra_sets,
                           const LoopOptions& o, const std::string& batch, std::ostream& log, int replicates = 2);
// The packing scatter of design points that are each the mean of n packings (recalibrate
// --replicates n): per sample the pooled within-point variance
//   s^2 = sum_p sum_k (y_pk - mean_p)^2 / sum_p (n_p - 1)     (one-way ANOVA's error mean square)
// over the points p and their packings k (runs[v] is packing of point point_of[v]; non-finite
// values left out), returned as s / sqrt(n_p) of the first point, the standard deviation of one
// point's mean: what a fit to the means must allow for. dof (when given) gets sum_p (n_p - 1) per
// sample. Empty when no point has two packings.
Scatter point_mean_scatter(const std::vector<Response>& runs, const std::vector<size_t>& point_of, size_t points,
                           Scatter* dof = nullptr);
// The model with extra_sets on `replicates` other packings (ids rep1, rep2, ...): replicate r
// has every factory's seed + 1000 r (experiments with a bed) or the lab test's own packing seed
// (ExperimentType::packing_sets). Empty when no experiment can be packed again.
std::vector<Variant> replicate_variants(const std::vector<Experiment>& ex, const ModelVersion& m,
                                        const std::vector<std::string>& extra_sets, int replicates);
// The first replicate packing's response (the runs model_scatter and ensemble_response make too):
// the correlation time of the model's packing noise in a diagnosis. Experiments without a bed
// (repose, shear) take the model's own run; empty when no experiment has a bed.
Response replicate_response(const std::vector<Experiment>& ex, const ModelVersion& m, const LoopOptions& o, std::ostream& log);

}  // namespace dibble::loop
