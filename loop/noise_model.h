#pragma once
// One correlated-noise model for the measured samples, used by every fit and test of the loop's
// inference (diagnose, recalibrate). A residual (measured - model) has two independent Gaussian
// parts, both correlated in time within a channel and independent between channels:
//   - the measurement's: its stated standard deviation per sample sigma_m,i and a correlation time
//     tau_m (a lab's repeatability is correlated in time: a stiffer sample pushes back all along;
//     0 = white), from the measurement file;
//   - the model's own packing noise: the standard deviation over replicate packings sigma_n,i and
//     its correlation time tau_n, estimated from a replicate run.
// The measurement's part may also hold a white part (an instrument's noise: sigma_w,i), whose
// covariance is diagonal. Treating white noise as correlated is not conservative: whitening
// amplifies its sample-to-sample changes (chi2/n of white noise under an AR(1) of lag-1
// correlation rho is (1 + rho^2) / (1 - rho^2)), so each part keeps its own structure.
// The correlated parts have the exponential (continuous AR(1), Ornstein-Uhlenbeck) kernel
//   C_ij = sigma_i sigma_j exp(-|t_i - t_j| / tau)        (Rasmussen & Williams 2006, eq. 4.15)
// and the residual's covariance is their sum C = C_m + C_n. chi2 = r^T C^-1 r is computed as
// |L^-1 r|^2 with the Cholesky factor L of each channel's block (the whitened residual: under the
// model, independent standard normal components; component i is sample i's innovation given the
// channel's earlier samples, so it belongs to sample i's phase).
//
// Estimated variances. The model's scatter is a standard deviation over a few packings (and a lab's
// repeatability over a few replicate tests): an estimate s^2 of sigma^2 with nu degrees of freedom.
// Taking it as exact understates the tails of every statistic built on it (with 3 packings, half
// the segments get a sigma too small by 20 % or more). A simulation draw therefore first draws the
// true variance from its posterior given the estimate (Jeffreys prior p(sigma^2) ~ 1/sigma^2):
//   sigma^2 = s^2 nu / X,  X ~ chi2(nu)          (Gelman et al., Bayesian Data Analysis, 3rd ed., 3.2)
// one factor per segment (an experiment/channel/phase: an estimate pooled over a window of samples
// is shared by its neighbours), then the noise with it; the fit still whitens with s (the analyst's
// weights). p-values are then posterior-predictive: calibrated for an estimated noise level.
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "rng.h"

namespace dibble::loop {

using Vec = std::vector<double>;

double gaussian(Rng& rng);  // standard normal (Box-Muller on the fixed-algorithm Rng)
double chi_square(Rng& rng, double nu);  // a chi2(nu) draw, nu > 0 (2 Gamma(nu / 2): Marsaglia & Tsang 2000)

struct NoiseBlock {
  size_t begin = 0, end = 0;  // samples [begin, end): one channel
  double tau_meas = 0;        // [s] correlation time of the measurement's correlated part (0: white)
  double tau_model = 0;       // [s] correlation time of the model's packing noise
};

class NoiseModel {
 public:
  NoiseModel() = default;
  // t [s], sigma_meas and sigma_model per sample (sigma_meas > 0; sigma_model >= 0), the channels.
  NoiseModel(Vec t, Vec sigma_meas, Vec sigma_model, std::vector<NoiseBlock> blocks);
  // ... with a white part of the measurement's noise too (sigma_white; sigma_meas >= 0 then, the
  // two not both zero).
  NoiseModel(Vec t, Vec sigma_white, Vec sigma_meas, Vec sigma_model, std::vector<NoiseBlock> blocks);
  size_t size() const { return t_.size(); }
  Vec whiten(const Vec& r) const;      // L^-1 r per block; non-finite entries count as 0
  double chi2(const Vec& r) const;     // |L^-1 r|^2
  Vec draw_meas(Rng& rng) const;       // a draw of the measurement's noise
  Vec draw_model(Rng& rng) const;      // a draw of one run's packing noise
  // ... with the standard deviation of the correlated part (the model's noise) times scale[i].
  Vec draw_meas(Rng& rng, const Vec& scale) const;
  Vec draw_model(Rng& rng, const Vec& scale) const;
  // The degrees of freedom of the estimated variances, per sample (+inf: known exactly; the
  // default): the measurement's correlated part (its repeatability) and the model's scatter.
  void set_dof(Vec dof_meas, Vec dof_model);
  const Vec& dof_meas() const { return dof_m_; }   // empty: known
  const Vec& dof_model() const { return dof_n_; }  // empty: known
  const std::vector<NoiseBlock>& blocks() const { return blocks_; }
  const Vec& sigma_meas() const { return sm_; }   // the measurement's correlated part
  const Vec& sigma_white() const { return sw_; }  // ... and its white part
  // E|L^-1 n|^2 for one run's packing noise n: trace(L^-1 C_n L^-T), the chi2 it adds on average.
  double model_noise_chi2() const;
  // The same model with the model's part scaled: sigma_model x f (f >= 0).
  NoiseModel with_model_scaled(double f) const;
  const Vec& sigma_model() const { return sn_; }

 private:
  Vec t_, sw_, sm_, sn_, dof_m_, dof_n_;
  std::vector<NoiseBlock> blocks_;
  std::vector<Eigen::MatrixXd> l_, lm_, lc_, ln_;  // per block: Cholesky factors of C, C_m, C_m without its white part, C_n
};

// The correlation time [s] of a noise series sampled at t (per block, from lag-1 autocorrelation
// rho of the differences d: tau = -dt / ln rho with dt the mean spacing; 0 when rho <= 0).
double correlation_time(const Vec& t, const Vec& d);

}  // namespace dibble::loop
