#pragma once
// Which effect is missing? For every effect of the library that the model lacks or has
// switched off (an extra with a strength parameter, on the pairs its diagnosis_pairs names: soil-soil
// for cohesion and plasticity, soil-steel for adhesion; effects a user adds in models/effects/ are
// found the same way; and, with a planting experiment, the planter's mechanism effects), two
// perturbation runs at half and full strength of the searched range share the baseline's packing
// seed (from t = 0, or from the settled beds with --from-beds). Per measured sample the model
// is interpolated quadratically in the strength, the strength minimising chi-square is found within
// the range, and the candidate is scored by the chi-square it removes, less a BIC penalty of ln N
// for its one parameter (Schwarz 1978). The best candidate is supported when it removes more than
// the likelihood-ratio test's 10.83 (p = 0.001, 1 dof) plus three times what a replicate packing
// alone removes (DEM packing noise is smooth in time and can mimic a signature); when it is not,
// the residual is reported as what it is (noise at the stated uncertainty, or a misfit no
// candidate explains).
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "model_info.h"
#include "runs.h"

namespace dibble::loop {

struct Candidate {
  std::string effect, pair, param, unit;  // pair "mechanism": a planter effect (planting experiments only)
  double hi = 0;                           // searched range [0, hi]
  std::vector<std::string> existing;       // the pair's extras already there
  std::vector<std::string> sets(double strength) const;
  std::string label() const;               // "sjkr on soil-soil"
  bool mechanism() const { return pair == "mechanism"; }
};

// ranges: "effect.param=0:hi" or "effect=0:hi" overrides of the searched range.
std::vector<Candidate> find_candidates(const std::vector<PairInfo>& pairs, const MechanismInfo& mech,
                                       const std::map<std::string, double>& ranges);

struct CandidateScore {
  Candidate c;
  double strength = 0, strength_error = 0, chi2 = 0, delta_chi2 = 0, score = 0, p_value = 1;
  bool supported = false;
  std::vector<std::pair<std::string, double>> explained;  // "experiment/channel/phase" -> chi2 removed there
  std::vector<double> signature;                          // model change at the fitted strength, per sample
};

struct Diagnosis {
  double chi2_base = 0, p_base = 1;
  double noise_delta = 0;  // chi2 removed by another packing alone (the noise reference)
  double threshold = 0;    // what a candidate must remove to be supported
  double effective_samples = 0;  // samples / noise correlation time, summed over channels
  size_t samples = 0;
  std::vector<CandidateScore> ranked;  // best first
  std::string verdict;
};

Diagnosis diagnose(const std::vector<Experiment>& ex, const ModelVersion& m, const LoopOptions& o,
                   const std::map<std::string, double>& ranges, std::ostream& log, Response* base_out = nullptr);

std::string diagnosis_text(const Diagnosis& d);
std::string diagnosis_csv(const Diagnosis& d);
std::string signatures_csv(const Diagnosis& d, const Response& base);

// The experiment types of `ex` that have a planter mechanism (where a mechanism effect acts).
std::vector<std::string> mechanism_types(const std::vector<Experiment>& ex);

}  // namespace dibble::loop
