#pragma once
// Which effect is missing, or which parameter is off? The candidates:
//   - every extra of the library with a strength parameter that the model lacks or has at zero, on
//     every soil pair of a kind it declares meaningful (EffectInfo::diagnosis_pairs: cohesion,
//     adhesion and plasticity on soil-soil and soil-steel); an effect a user adds to
//     models/effects/ with a strength is a candidate with no other change;
//   - the planter's mechanism effects (spindle bearing friction, jaw hinge friction), where an
//     experiment has a mechanism;
//   - the model's own parameters: friction, rolling friction and restitution of every soil pair,
//     the bonds' normal and shear strength of a pair whose bonds form in a run, and the soil's shear
//     modulus, each either side of its value: a mis-calibrated parameter competes with a missing
//     effect.
// Two probe runs per candidate (an effect at half and full strength of its range; a parameter at
// either end of its range) share the baseline's packing seed. The statistics are
// inference.h's: forward selection with a null calibrated by simulation (a stated false-alarm
// rate), intervals, range widening, the misfit that remains, confounded candidates.
#include <iosfwd>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "inference.h"
#include "model_info.h"
#include "noise_model.h"
#include "runs.h"

namespace dibble::loop {

struct Candidate {
  enum class Kind { Effect, Mechanism, Parameter };
  Kind kind = Kind::Effect;
  std::string effect;  // the effect's registry name ("" for a parameter)
  std::string pair;    // "soil-soil", "mechanism", or for a material's parameter the material
  std::string param, unit;
  std::string key;     // a parameter's scenario key ("pairs.soil-soil.friction")
  double base = 0, lo = 0, hi = 0;  // the model's value and the searched range
  double limit_lo = 0, limit_hi = 0;  // what the range may be widened to
  std::vector<std::string> existing;  // the pair's extras (or mechanism effects) already there
  std::vector<std::string> sets(double value) const;
  std::string label() const;          // "sjkr on soil-soil", "friction of soil-steel", "spindle_friction (mechanism)"
  bool mechanism() const { return kind == Kind::Mechanism; }
  bool parameter() const { return kind == Kind::Parameter; }
};

struct DiagnoseOptions {
  // --range NAME=LO:HI: NAME an effect ("sjkr", "sjkr.cohesion_energy_density"), a mechanism effect,
  // or a parameter ("soil-soil.friction", "soil.shear_modulus").
  std::map<std::string, std::pair<double, double>> ranges;
  std::vector<std::string> only;  // --candidates: effects, mechanism, parameters, or names; empty = all
  double alpha = 0.05;
  int max_selected = 3;
  int null_draws = 1000;
  uint64_t seed = 1;
};

std::vector<Candidate> find_candidates(const std::vector<PairInfo>& pairs, const std::vector<std::pair<std::string, double>>& moduli,
                                       const MechanismInfo& mech, const DiagnoseOptions& o);

struct Diagnosis {
  std::vector<Candidate> candidates;  // after widening (their ranges)
  inference::Result r;
  double alpha = 0.05;
  int null_draws = 1000;
  inference::Samples samples;  // what was judged: measured, the baseline run, where
  NoiseModel noise;            // and the noise it was judged under
  std::vector<size_t> order() const;  // the selected first (in the order found), then by chi2 removed
};

Diagnosis diagnose(const std::vector<Experiment>& ex, const ModelVersion& m, const LoopOptions& o, const DiagnoseOptions& d,
                   std::ostream& log, Response* base_out = nullptr);

std::string diagnosis_text(const Diagnosis& d);
std::string diagnosis_csv(const Diagnosis& d);
std::string remaining_csv(const Diagnosis& d);
std::string signatures_csv(const Diagnosis& d, const Response& base);
// The check of a verdict by runs of the proposed model (dibble diagnose runs it as dibble compare
// does): their chi2 over n samples, k values fitted to those samples, tested on n - k degrees of
// freedom at alpha. checked_verdict withdraws an EXPLAINED the runs reject (NOT CONFIRMED, with
// the prediction quoted) and appends the runs' numbers to any other verdict.
struct RunCheck {
  double chi2 = 0, dof = 1, p = 1;
  size_t n = 0, k = 0;
  bool rejected = false;
  std::string numbers;  // "chi2 = ... over n samples (chi2/n = ...), p = ... on ... degrees of freedom (...)"
};
RunCheck run_check(double chi2, size_t n, size_t k, double alpha);
std::string checked_verdict(const std::string& verdict, const RunCheck& c, double alpha);
// The model with every selected candidate at its fitted value (mechanism effects by type).
ModelVersion next_model(const Diagnosis& d, const ModelVersion& m, const std::vector<Experiment>& ex);

// The experiment types of `ex` that have a planter mechanism (where a mechanism effect acts).
std::vector<std::string> mechanism_types(const std::vector<Experiment>& ex);

}  // namespace dibble::loop
