// recalibrate's fit (loop/surface_fit.h) on a synthetic model with three keys, no DEM: the
// Box-Behnken design's runs (each with its own model noise), the quadratic surfaces, the optimum
// and the profile-likelihood intervals, whose coverage of the truth is checked over many draws.
#include <gtest/gtest.h>

#include <cmath>

#include "surface_fit.h"

using namespace dibble;
using namespace dibble::loop;

namespace {

constexpr size_t kN = 60;
// The model at keys p (actual values), sample i: quadratic in p, as a response surface can hold.
double model(const std::vector<double>& p, size_t i) {
  const double t = 0.005 * static_cast<double>(i);
  return p[0] * t + 0.3 * p[1] * std::sin(12 * t) + 2 * p[2] * p[0] * t * t + 0.2 * p[2] * p[2];
}

}  // namespace

TEST(SurfaceFit, DesignIsFactorialForTwoKeysAndBoxBehnkenForThree) {
  const std::vector<calibration::Factor> two{{"a", 0, 1}, {"b", 0, 1}}, three{{"a", 0, 1}, {"b", 0, 1}, {"c", 0, 1}};
  EXPECT_EQ(recalibration_design(two).runs(), 9u);
  EXPECT_EQ(recalibration_design(three).runs(), 13u);  // 12 edge midpoints + 1 centre
}

namespace {
// Coverage of the 95 % profile intervals over 60 draws x 3 keys, for runs with model noise sigma_n.
int covered_of_180(double sigma_n, double* mean_error) {
  const std::vector<calibration::Factor> f{{"a", 0.5, 1.5}, {"b", -1, 1}, {"c", 0, 2}};
  const calibration::Design design = recalibration_design(f);
  const Vec sm(kN, 0.05), sn(kN, sigma_n);
  Vec t(kN);
  for (size_t i = 0; i < kN; ++i) t[i] = 0.005 * i;
  const NoiseModel noise(t, sm, sn, {{0, kN, 0.0, 0.0}});
  int covered = 0, cases = 0;
  double err = 0;
  for (uint64_t k = 0; k < 60; ++k) {
    Rng r(11 + k);
    const std::vector<double> truth{0.7 + 0.6 * r.uniform(), -0.6 + 1.2 * r.uniform(), 0.4 + 1.2 * r.uniform()};
    Rng rm(1000 + k);
    const Vec m = noise.draw_meas(rm);
    Vec d(kN);
    for (size_t i = 0; i < kN; ++i) d[i] = model(truth, i) + m[i];
    std::vector<Vec> runs;
    for (size_t p = 0; p < design.runs(); ++p) {
      Rng rn(5000 + 100 * k + p);
      const Vec n = noise.draw_model(rn);
      Vec y(kN);
      for (size_t i = 0; i < kN; ++i) y[i] = model(design.actual(p), i) + n[i];
      runs.push_back(y);
    }
    SurfaceFit sf(design, runs, d, noise);
    const auto best = sf.fit();
    for (size_t j = 0; j < 3; ++j) {
      const auto iv = sf.profile_interval(j, best);
      const double lo = f[j].actual(iv.lo), hi = f[j].actual(iv.hi);
      covered += lo <= truth[j] && truth[j] <= hi, ++cases;
      err += std::fabs(f[j].actual(best[j]) - truth[j]) / (f[j].high - f[j].low);
    }
  }
  *mean_error = err / cases;
  return covered;
}
}  // namespace

TEST(SurfaceFit, ProfileIntervalsCoverTheTruth) {
  // Nominal 95 % of 180: 171 (binomial sd 2.9). Measured: 161 (89 %) with run noise 0.4 x the
  // measurement's and 152 (84 %) with 0.8 x (without the surfaces' bias correction: 132, 73 %):
  // under nominal, the variance of the surfaces' slopes (not corrected) narrowing them; the bounds
  // are what these draws give less about two binomial standard deviations (docs/loop.md says so).
  for (const double sn : {0.02, 0.04}) {
    double err = 0;
    const int covered = covered_of_180(sn, &err);
    std::printf("run noise %.2g: profile intervals (95 %%): %d of 180 cover the truth; mean error %.3g of the range\n", sn, covered, err);
    EXPECT_GE(covered, sn < 0.03 ? 155 : 146);
    EXPECT_LT(err, 0.1);
  }
}

namespace {
// Two keys, two targets, no noise in the runs: a "cohesion" that rises steeply and saturates in a
// (a knee, as the bonds' normal strength gives in the quick shear test) and a "friction angle"
// linear in b. Over a in [1, 4] a quadratic through the 3-level design cannot follow the knee.
Vec knee(const std::vector<double>& p) {
  return {28 * std::tanh(1.2 * (p[0] - 0.8)) + 0.5 * p[1], 10 + 2.5 * p[1] - 0.3 * p[0]};
}
}  // namespace

TEST(SurfaceFit, CorrectionRunsLeadToTheMeasuredPointWhereTheQuadraticCannotFollow) {
  const std::vector<calibration::Factor> f{{"a", 1, 4}, {"b", 2, 8}};
  const calibration::Design design = recalibration_design(f);
  const std::vector<double> truth{1.3, 3.4};
  const Vec d = knee(truth);
  const NoiseModel noise({0.0, 1.0}, {1.0, 0.5}, {0.0, 0.0}, {{0, 2, 0.0, 0.0}});
  std::vector<Vec> runs;
  for (size_t p = 0; p < design.runs(); ++p) runs.push_back(knee(design.actual(p)));
  SurfaceFit sf(design, runs, d, noise, true);
  const auto u0 = sf.fit();
  EXPECT_LT(sf.chi2(u0), 1e-6);  // the surfaces think they fit exactly ...
  int calls = 0;
  auto run = [&](const std::vector<double>& u) {
    ++calls;
    return knee({f[0].actual(u[0]), f[1].actual(u[1])});
  };
  const auto none = correct_optimum(design, runs, d, noise, u0, 0, run);
  ASSERT_EQ(none.steps.size(), 1u);
  EXPECT_GT(none.steps[0].run_chi2, none.accept);  // ... and the model there misses by more than the 95 % point
  EXPECT_FALSE(none.accepted);
  EXPECT_EQ(none.best, u0);
  calls = 0;
  const auto c = correct_optimum(design, runs, d, noise, u0, 8, run);
  EXPECT_TRUE(c.accepted) << "chi2 of the last run " << c.steps.back().run_chi2;
  EXPECT_EQ(static_cast<size_t>(calls), c.steps.size());  // stops at the first accepted run
  EXPECT_LT(c.steps.size(), 9u);
  EXPECT_NEAR(f[0].actual(c.best[0]), truth[0], 0.05);
  EXPECT_NEAR(f[1].actual(c.best[1]), truth[1], 0.2);
  std::printf("knee: uncorrected a = %.3f b = %.3f (run chi2 %.3g); corrected in %zu runs: a = %.3f b = %.3f (chi2 %.3g)\n",
              f[0].actual(u0[0]), f[1].actual(u0[1]), none.steps[0].run_chi2, c.steps.size(), f[0].actual(c.best[0]),
              f[1].actual(c.best[1]), c.steps.back().run_chi2);
}
