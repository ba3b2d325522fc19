#pragma once
// The check of a NOTHING MISSING by the model's own packings. A diagnosis judges the misfit of
// one run (the model's own packing) against the stated uncertainty plus one run's packing scatter.
// Where that scatter is large (an extreme over a few hundred particles scatters by a third of its
// value), one run cannot show a bias that the mean of the packings the scatter was made with
// shows at once; the mean of N packings has the packing noise of one run / sqrt(N). So before a
// NOTHING MISSING stands, the mean of those N packings (runs that exist already: the scatter's)
// is tested against the measurements under the diagnosis' own noise model with the model's part
// scaled by 1/sqrt(N):
//   chi2 = |L^-1 (d - mean)|^2,      C = C_meas + C_model / N          (noise_model.h)
// its p by simulation of the same statistic under the model, each draw's true standard deviations
// drawn from their posterior given the estimates (one factor per experiment/channel/phase, the
// diagnosis' own segments and draw: inference::sd_factors; Gelman et al., Bayesian
// Data Analysis, 3rd ed., 3.2), as the diagnosis' null does. (The mean and the spread of the same
// Gaussian runs are independent, so the scatter may come from the runs that are averaged.)
// A rejection withdraws the NOTHING MISSING: the model misses beyond noise, and the candidates,
// probed on one packing each, did not say by what.
#include <string>
#include <vector>

#include "inference.h"
#include "noise_model.h"

namespace dibble::loop {

struct EnsembleCheck {
  int packings = 0;
  size_t n = 0;  // samples with a finite residual
  double chi2 = 0, p = 1;
  bool rejected = false;
  std::vector<inference::GroupMisfit> groups;  // per experiment/channel/phase, chi2 of the mean (p: chi2(n))
  std::string numbers;  // "chi2 = ... over n samples (chi2/n = ...), p = ... (simulated, ...)"
};

// d: measured, mean: the model's mean over `packings` runs (sample order of `noise`), where: each
// sample's experiment/channel/phase.
EnsembleCheck ensemble_check(const Vec& d, const Vec& mean, const std::vector<std::string>& where, const NoiseModel& noise,
                             int packings, double alpha, int draws, uint64_t seed);
// The verdict after the check: a rejected NOTHING MISSING becomes NOT CONFIRMED (the diagnosis'
// words quoted); otherwise the check's numbers are appended.
std::string packings_verdict(const std::string& verdict, const EnsembleCheck& c, double alpha);
std::string ensemble_check_text(const EnsembleCheck& c);

}  // namespace dibble::loop
