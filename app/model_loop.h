#pragma once
// The model-vs-measurement loop (issue #8): model versions, running a model on every experiment of
// a measurement file (each experiment continuing from its settled bed), and the misfit tables.
//
// A model version is a TOML file:
//   name = "v2-cohesion"                       # unique in a ledger
//   parent = "baseline"                        # the version it was derived from (optional)
//   fitted_to = "measurements.toml"            # the data its new values were fitted to (optional)
//   note = "diagnose: sjkr on soil-soil"       # optional
//   sets = ['pairs.soil-soil.extras=["sjkr"]', "pairs.soil-soil.cohesion_energy_density=2.1e4"]
//   [by_type]                                  # optional: per experiment type, after sets
//   penetration = ["factories.soil.radius_min=0.00088"]
// `sets` are --set overrides applied to every experiment's scenario (after its conditions).
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "experiment_channels.h"
#include "measurements.h"
#include "misfit.h"

namespace dibble::app {

struct ModelVersion {
  std::string name = "baseline", parent, fitted_to, note;
  std::vector<std::string> sets;
  // Overrides for one experiment type only, after `sets` ([by_type] penetration = [...]): e.g. the
  // particle sizes of a test's own soil sample.
  std::map<std::string, std::vector<std::string>> by_type;
  // What applies to experiment `e`: its conditions, then sets, then by_type[e.type].
  std::vector<std::string> overrides_for(const Experiment& e) const;
};
ModelVersion load_model(const std::string& path);  // errors name the file and key
void save_model(const ModelVersion& m, const std::string& path);

struct LoopOptions {
  std::string out = "loop";  // working folder
  std::string beds;          // settled beds (default OUT/beds): made once by the first model run on it
  int jobs = 2, threads = 1;
  bool scatter = true;       // estimate the model's own scatter from a replicate packing
  // Variants continue from the beds settled by the first model (fast: only the test itself runs).
  // Off by default: a soil effect acts while the soil settles too (cohesion leaves a looser bed),
  // so every variant runs from t = 0 with the same packing seed (common random numbers).
  bool from_beds = false;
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

using Response = std::vector<ChannelResult>;  // every experiment's every channel, in file order

// Runs every variant on every experiment (variant "base" = the model itself: the bed run when the
// bed is this model's), as one
// resumable campaign of parallel processes under OUT/runs/BATCH; returns one response per variant.
std::vector<Response> run_variants(const std::vector<Experiment>& ex, const ModelVersion& m, const std::vector<Variant>& v,
                                   const LoopOptions& o, const std::string& batch, std::ostream& log);

// The model's own scatter, per channel and sample: the standard deviation of the model over its
// own packing and two replicate packings (other factory seeds), its variance averaged over +-8
// samples. Local, because the noise is not stationary (none before the tool meets the soil). Combined with the
// stated uncertainty in quadrature. Empty when o.scatter is off.
using Scatter = std::vector<std::vector<double>>;
Scatter model_scatter(const std::vector<Experiment>& ex, const ModelVersion& m, const Response& base, const LoopOptions& o,
                      std::ostream& log);
void add_scatter(Response& r, const Scatter& scatter);

// The model as the mean over its own packing and `replicates` others (factory seeds + 1000 k):
// what a model predicts for a test, without one packing's particle-scale noise. Each sample's
// uncertainty becomes sqrt(stated^2 + s^2 / n), s the realisations' local standard deviation.
// With replicates = 0 (or o.scatter off) the single run with the scatter of model_scatter.
Response ensemble_response(const std::vector<Experiment>& ex, const ModelVersion& m, const std::vector<std::string>& extra_sets,
                           const LoopOptions& o, const std::string& batch, std::ostream& log, int replicates = 2);
// The first replicate packing's response (the runs model_scatter and ensemble_response make too):
// the noise reference of a diagnosis. Empty when an experiment has no bed (repose, shear).
Response replicate_response(const std::vector<Experiment>& ex, const ModelVersion& m, const LoopOptions& o, std::ostream& log);

struct MisfitRow {
  std::string experiment, channel, phase, unit;
  calibration::Misfit m;
};
// Per channel (phase "all") and per phase of every series channel.
std::vector<MisfitRow> misfit_table(const Response& r);
double total_chi2(const Response& r, size_t* samples = nullptr);
std::string misfit_csv(const std::vector<MisfitRow>& rows);
std::string misfit_text(const std::vector<MisfitRow>& rows);
// measured, model and sigma per sample, for the overlay plots (OUT/overlay.csv)
std::string overlay_csv(const Response& r);

// The materials used by particles (factories) of the experiment scenarios, and the pairs' effects.
struct PairInfo {
  std::string name;                 // "soil-steel"
  bool particle_particle = false;   // both materials are particles' (else one is a wall's)
  std::vector<std::string> extras;  // the extras it already has
  std::vector<std::pair<std::string, double>> values;  // its parameter values
};
std::vector<PairInfo> soil_pairs(const std::vector<Experiment>& ex, const ModelVersion& m);
// The planter's mechanism effects switched on, with their values, in the first planting experiment
// (none: no planting experiment, so no mechanism candidates).
struct MechanismInfo {
  bool present = false;
  std::vector<std::string> effects;
  std::vector<std::pair<std::string, double>> values;
};
MechanismInfo mechanism_info(const std::vector<Experiment>& ex, const ModelVersion& m);

}  // namespace dibble::app
