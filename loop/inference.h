#pragma once
// The statistics of a diagnosis, on any model that can be probed (a DEM run per probe in
// `dibble diagnose`; an analytic one in the unit tests): which candidates (missing effects,
// mis-calibrated parameters) explain the misfit, with a false-alarm rate that is stated and true,
// their strengths with intervals, and the misfit that remains.
//
// Model. Per candidate k at a value x = base + z, the model is y0 + q_k(z): the quadratic through
// the baseline (z = 0) and two probe runs (z1, z2) per sample (Lagrange), their differences from
// the baseline smoothed (a probe run differs from the baseline by the effect plus a new realisation
// of the particle-scale noise; the effect is smooth in time). Several candidates add. Fits
// minimise chi2 = |L^-1 (d - y0 - sum q_k)|^2 under the correlated-noise model (noise_model.h).
//
// 1. Calibrated null (parametric bootstrap; Davison & Hinkley 1997, ch. 4): the statistic of a step
//    of forward selection is the largest chi2 any remaining candidate removes when it joins the
//    selected ones (joint refit). Its distribution when nothing more is missing is simulated: data
//    = the selected model + the measurement's noise - the baseline's packing noise; every probe's
//    signature re-drawn with its own packing noise and the baseline's (shared with the residual:
//    the correlation that lets a fit follow noise). The maximum over candidates makes the test
//    account for their number (look-elsewhere). p = (1 + #{T* >= T}) / (1 + B).
// 2. Intervals by test inversion (Neyman construction) on the same simulation: the truth values
//    whose estimator distribution puts the observed estimate inside its central `level` range,
//    with the signature runs' noise in every draw; for an effect not detected, the one-sided
//    upper limit.
// 3. Range edges: an optimum at the edge of the searched range (with chi2 still falling) widens
//    the range geometrically up to the parameter's limit, with new probes, before any verdict.
// 4. What remains: the whitened residual of the final model per experiment/channel/phase with
//    its chi2/n and p-value, one test over the groups and the total (min-p, adjusted for their
//    number); the fraction of the excess misfit explained.
// 5. Confounding: the correlation of two candidates' whitened signatures; cross-experiment
//    consistency: a selected candidate that makes one experiment significantly worse.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "noise_model.h"

namespace dibble::loop::inference {

struct Samples {
  Vec d, y0;                             // measured; the baseline model
  std::vector<std::string> where;        // "experiment/channel/phase" (smoothing segments, breakdown)
  std::vector<std::string> experiment;   // per sample
};

struct CandidateSpec {
  std::string name;                 // "sjkr on soil-soil", "friction of soil-steel"
  std::string param, unit;          // "cohesion_energy_density", "J/m^3"
  double base = 0;                  // the model's value (an absent effect: 0)
  double lo = 0, hi = 0;            // the searched range of the value; lo <= base <= hi, lo < hi
  double limit_lo = 0, limit_hi = 0;  // what the range may be widened to (the parameter's own range)
  bool effect = true;               // an effect to add (base = lo = 0): upper limits when not found
};

struct Probe {
  size_t candidate;
  double value;
};
// The model's response at each probe (the candidate at `value`, every other at its base), in the
// layout of Samples.
using Oracle = std::function<std::vector<Vec>(const std::vector<Probe>&)>;

struct Options {
  double alpha = 0.05;      // false-alarm rate of a supported candidate (per step)
  double level = 0.95;      // confidence level of the intervals
  int null_draws = 1000;    // simulations of the null, per step
  int interval_draws = 300;
  bool intervals = true;    // off: no intervals (a faster test of detection only)
  int max_selected = 3;     // forward selection stops there at the latest
  int smooth = 3;           // half-width (samples) of the signature smoothing
  double widen = 4;         // geometric factor of a range widening
  int max_widenings = 4;
  double widen_min_delta = 3.84;  // widen only candidates that remove at least this (chi2(1), 95 %)
  double refine_min_delta = 25;   // probe again near the estimate only candidates that remove this much (5 sigma)
  double confounded = 0.9;  // |correlation| of whitened signatures above which two are confounded
  uint64_t seed = 1;
};

struct CandidateResult {
  CandidateSpec spec;           // the range after widening
  int widenings = 0;
  int refinements = 0;          // probed again nearer its estimate
  bool at_limit = false;        // the optimum sits at the parameter's limit: beyond what it allows
  double value = 0;             // fitted jointly with the selected ones (with them when it is not one of them)
  double value_alone = 0;       // fitted alone on the baseline
  double delta_chi2 = 0;        // chi2 it removes alone from the baseline
  double p_local = 1;           // its own false-alarm probability (no look-elsewhere)
  double lower = 0, upper = 0;  // interval at `level`; for an effect not selected: lower = 0, upper = its upper limit
  bool upper_open = false;      // the interval reaches the searched range's top
  Vec signature;                // model change at `value`, per sample
  std::vector<std::pair<std::string, double>> explained;  // chi2 removed per experiment/channel/phase (alone)
};

struct Step {  // one step of forward selection
  size_t candidate = 0;
  double delta_chi2 = 0, threshold = 0, p_value = 1;  // threshold: the null's 1 - alpha quantile
  bool accepted = false;
  bool interval_holds_base = false;  // beyond the null, but its interval holds no effect: not accepted
};

struct GroupMisfit {
  std::string where;
  double chi2 = 0;
  size_t n = 0;
  double p = 1;           // its own (simulated)
  double p_adjusted = 1;  // for the number of groups and the total (min-p: inference.cpp)
  bool flagged = false;   // p_adjusted < alpha
};

struct Result {
  double chi2_base = 0, p_base = 1;        // p by simulation (the measurement's and the baseline's noise)
  size_t n = 0;
  std::vector<CandidateResult> candidates;  // in the order given
  std::vector<size_t> ranking;              // by chi2 removed alone, best first
  std::vector<Step> steps;
  std::vector<size_t> selected;             // in the order found
  Vec selected_change;                      // the model change of the selected ones at their joint values, per sample
  double chi2_final = 0, p_final = 1;      // p of the total alone
  double p_misfit = 1;                      // of "what remains is noise", over the total and every group
  double explained_fraction = 0;            // of the excess misfit chi2_base - n (NaN when there is none)
  std::vector<GroupMisfit> remaining;       // after the selected
  std::vector<GroupMisfit> by_experiment_change;  // per experiment: chi2 removed by the selected (negative: worse)
  std::vector<std::string> warnings;
  bool fully_explained = false;             // the remaining misfit is noise (total and every group)
  bool stopped_by_dof = false;              // forward selection stopped at as many candidates as samples
  bool undetermined = false;                // as many values selected as samples: nothing left to test them
  std::string verdict;
};

Result infer(const Samples& s, const NoiseModel& noise, const std::vector<CandidateSpec>& cands, const Oracle& probe,
             const Options& o, std::ostream& log);

// The signature smoothing (recalibrate smooths its design runs' differences the same way): per
// sample its segment (experiment/channel/phase) and half-width (0 where the model has little
// packing noise).
struct Smoothing {
  std::vector<int> seg, width;
};
Smoothing smoothing(const std::vector<std::string>& where, const NoiseModel& noise, int half_width = 3);
Vec smoothed(const Vec& x, const std::vector<int>& seg, const std::vector<int>& width);

// Per segment, a draw of sigma / s for an estimate s with the segment's degrees of freedom (their
// harmonic mean over the samples with noise): sqrt(nu / X), X ~ chi2(nu); 1 where known (dof
// empty or infinite). With it a simulated null draws the true noise level from its posterior
// given the estimate (noise_model.h); the diagnosis and the packings check (ensemble_check.h) share it.
Vec sd_factors(Rng& r, const Vec& dof, const Vec& sigma, const std::vector<int>& seg);

// The chi2 upper-tail probability of whitened groups (exposed for the tests).
std::vector<GroupMisfit> group_misfit(const Vec& whitened, const std::vector<std::string>& where, double alpha);

}  // namespace dibble::loop::inference
