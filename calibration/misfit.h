#pragma once
// How far a model is from a measurement (issue #8): the per-channel statistics of `dibble
// compare`, and the small fits of `dibble diagnose` (a strength fitted to a residual).
#include <functional>
#include <string>
#include <vector>

namespace dibble::calibration {

// The model series averaged over each measured sample's interval (half-way to the neighbouring
// samples): a DEM force chatters at the particle scale, a measured sample is an average too.
// Model times outside the model's span give NaN.
std::vector<double> resample(const std::vector<double>& model_t, const std::vector<double>& model_v,
                             const std::vector<double>& t);

struct Misfit {
  size_t n = 0;           // samples compared
  double rmse = 0;        // sqrt(mean (model - measured)^2)
  double nrmse = 0;       // rmse / (max - min of the measured values); a scalar: rmse / |measured|
  double bias = 0;        // mean (model - measured)
  double chi2 = 0;        // sum ((model - measured) / sigma)^2
  double peak_error = 0;  // max(model) - max(measured)
  double lag = 0;         // [s] the shift of the model that best matches the measurement (+: model late)
};

// Over the samples with a finite model value; sigma per sample (the stated uncertainty combined
// with the model's own scatter). t is used for the lag only (cross-correlation over +-20 % of the span).
Misfit misfit(const std::vector<double>& t, const std::vector<double>& measured, const std::vector<double>& model,
              const std::vector<double>& sigma);

// Upper-tail probability of a chi-square value with dof degrees of freedom (Boost.Math).
double chi2_p_value(double chi2, double dof);

// The minimum of f on [lo, hi]: a grid of `n` points, then golden-section refinement around the best.
double minimise_1d(const std::function<double(double)>& f, double lo, double hi, int n = 201);

}  // namespace dibble::calibration
