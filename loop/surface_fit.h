#pragma once
// The fit of recalibrate, on calibration/'s machinery: per measured sample a quadratic response
// surface of the model over the design's coded box (least squares), the chi-square of the
// surfaces under the loop's correlated-noise model (noise_model.h: the stated uncertainty and the
// model's packing scatter, each with its correlation time), minimised over the box, and for every
// fitted key its profile-likelihood interval: the values whose chi-square, minimised over the other
// keys, lies within the chi2(1) quantile (3.84 at 95 %) of the best (Wilks 1938; Venzon & Moolgavkar
// 1988). The model's own noise: each run of the design is one packing, and a surface averages it
// over the design; its prediction at u has the variance h(u) sigma_n^2, h(u) = x(u)^T (X^T X)^-1
// x(u) the leverage of the quadratic model at u (Myers & Montgomery, Response Surface Methodology,
// ch. 2). The fit's noise model takes the model's part scaled by sqrt(h) at the optimum. The
// surfaces' noise also biases chi2(u) by h(u) E|L^-1 n|^2 (it adds to every residual, more where the
// design is sparse): a bowl of its own that would pull the optimum to the design's centre and make
// the intervals too narrow. It is subtracted (a bias-corrected chi2, as in errors-in-variables
// least squares; Fuller, Measurement Error Models, 1987, sec. 2.2).
#include <functional>
#include <string>
#include <vector>

#include "design.h"
#include "noise_model.h"
#include "response_surface.h"

namespace dibble::loop {

class SurfaceFit {
 public:
  // runs[p][i]: the model at design point p, measured sample i; d: the measured values.
  // relative: the runs are a reference run plus smoothed differences from it (recalibrate's, as the
  // diagnosis' signatures): the packing noise is then the reference run's alone, the same at every
  // u, and the noise model is used as it is (no leverage scaling, no bias correction).
  SurfaceFit(const calibration::Design& design, const std::vector<Vec>& runs, Vec d, NoiseModel noise, bool relative = false);
  double chi2(const std::vector<double>& coded) const;
  Vec predict(const std::vector<double>& coded) const;  // the surfaces at u, per sample (NaN where a run had none)
  // The coded optimum in [-1, 1]^k; the noise model's model part is then scaled to the surface's
  // prediction variance there (and the optimum searched again with it).
  std::vector<double> fit();
  double leverage(const std::vector<double>& coded) const;
  struct Interval {
    double lo, hi;               // coded
    bool lo_open, hi_open;       // reaches the box's edge: the interval goes on beyond the range
  };
  Interval profile_interval(size_t factor, const std::vector<double>& best, double level = 0.95) const;
  size_t factors() const { return k_; }

 private:
  size_t k_;
  std::vector<calibration::Term> terms_;
  std::vector<std::vector<double>> coef_;  // per sample
  Vec d_;
  NoiseModel given_, noise_;
  double noise_chi2_ = 0;  // E|L^-1 n|^2 of one run's model noise under noise_
  bool relative_ = false;
  Eigen::MatrixXd xtx_inv_;
};

// A surface-predicted optimum checked and corrected by runs of the model there (recalibrate
// --correct): run(u) gives the model's samples at coded u; each step shifts the surfaces by their
// error at the last run point and searches the optimum again (output space mapping, zero-order
// correction: Bandler et al., IEEE Trans. MTT 52 (2004) 337). Stops when a run's chi2 is within
// the chi2(n) 95 % point or after `max_corrections`; the answer is the run point of least chi2.
struct CorrectionStep {
  std::vector<double> u;  // coded
  double surface_chi2, run_chi2;
};
struct CorrectedOptimum {
  std::vector<double> best;  // coded: the run point of least chi2
  Vec target;                // the measurements less the shift whose surfaces gave it
  double accept = 0;         // the chi2(n) 95 % point
  bool accepted = false;     // its run's chi2 <= accept
  std::vector<CorrectionStep> steps;
};
CorrectedOptimum correct_optimum(const calibration::Design& design, const std::vector<Vec>& runs, const Vec& d, const NoiseModel& noise,
                                 const std::vector<double>& u0, int max_corrections,
                                 const std::function<Vec(const std::vector<double>&)>& run);

// The design recalibrate uses for k keys: a 3-level full factorial for one or two (3 or 9 runs),
// Box-Behnken with one centre point for three or more (13, 25, 41 runs instead of 27, 81, 243).
calibration::Design recalibration_design(const std::vector<calibration::Factor>& f);

}  // namespace dibble::loop
