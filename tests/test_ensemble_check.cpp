// The check of a NOTHING MISSING by the mean of the model's packings (loop/ensemble_check.h):
// its chi2 under the noise model with the packing scatter over sqrt(N), its simulated p against
// the chi-square distribution's published quantiles, its false-alarm rate on synthetic nulls, and
// a bias that one run's scatter hides found by the mean of six (the seed's planting speeds).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ensemble_check.h"
#include "rng.h"

using namespace dibble;
using namespace dibble::loop;

namespace {

// n white scalar samples in one channel: stated sigma_m, one run's packing scatter sigma_n.
NoiseModel scalars(size_t n, double sm, double sn) {
  Vec t(n);
  for (size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i);
  return NoiseModel(t, Vec(n, sm), Vec(n, sn), {{0, n, 0.0, 0.0}});
}

const std::string kNothing = "NOTHING MISSING: the residual is noise at the stated uncertainty and the model's scatter (chi2/n 3.69, p = 0.149)";

}  // namespace

// One white sample, variances known: chi2 = r^2 / (sm^2 + sn^2 / N). The chi-square distribution's
// upper 5 % point for 1 degree of freedom is 3.841 and its 1 % point 6.635 (Abramowitz & Stegun
// 1964, table 26.8): the simulated p there is 0.05 and 0.01 (20,000 draws: standard error 0.0015).
TEST(EnsembleCheck, OneSamplesChi2AndPAreTheChiSquareDistributions) {
  const NoiseModel nm = scalars(1, 0.3, 0.6);  // with 4 packings: variance 0.09 + 0.36 / 4 = 0.18
  for (auto [q, p] : {std::pair{3.841, 0.05}, {6.635, 0.01}}) {
    const double r = std::sqrt(q * 0.18);
    const auto c = ensemble_check({r}, {0.0}, {"e/c/all"}, nm, 4, 0.05, 20000, 7);
    EXPECT_NEAR(c.chi2, q, 1e-9);
    EXPECT_NEAR(c.p, p, 0.005) << q;
    EXPECT_EQ(c.n, 1u);
  }
}

// Synthetic nulls: measured = the model's truth + the measurement's noise, the model = the mean
// of 6 packings each with one run's scatter, that scatter estimated from the same 6 runs (5
// degrees of freedom, as the loop keeps it). Rejections at alpha = 0.05: 400 cases, expected 20
// (binomial sd 4.4); the estimate taken as exact would reject more (the chi2 of an estimated
// variance has heavier tails), which is why the draws come from its posterior.
TEST(EnsembleCheck, FalseAlarmRateHoldsWithTheScatterEstimatedFromTheSameRuns) {
  const size_t n = 4;
  const double sm = 0.02, sn = 0.3;
  Rng rng(2024);
  int alarms = 0;
  for (int k = 0; k < 400; ++k) {
    Vec d(n), mean(n, 0.0), s(n);
    for (size_t i = 0; i < n; ++i) {
      d[i] = sm * gaussian(rng);
      double sum = 0, sum2 = 0;
      for (int r = 0; r < 6; ++r) {
        const double y = sn * gaussian(rng);
        sum += y, sum2 += y * y;
      }
      mean[i] = sum / 6;
      s[i] = std::sqrt((sum2 - sum * sum / 6) / 5);
    }
    Vec t(n);
    for (size_t i = 0; i < n; ++i) t[i] = double(i);
    // Each sample its own channel (its own estimate), as the planting's scalar readings are.
    std::vector<NoiseBlock> blocks;
    for (size_t i = 0; i < n; ++i) blocks.push_back({i, i + 1, 0.0, 0.0});
    NoiseModel nm(t, Vec(n, sm), s, blocks);
    nm.set_dof({}, Vec(n, 5.0));
    alarms += ensemble_check(d, mean, {"a", "b", "c", "d"}, nm, 6, 0.05, 400, 100 + k).rejected;
  }
  std::printf("false alarms: %d of 400 (expected 20)\n", alarms);
  EXPECT_GE(alarms, 8);
  EXPECT_LE(alarms, 34);
}

// The seed's planting speed at the lowest point: 0.103 +- 0.026 m/s measured, one packing's
// largest speed 0.92 +- 0.31 m/s. One run: chi2 = 0.82^2 / (0.026^2 + 0.31^2) = 6.9 on one sample
// among four, which a diagnosis may call noise; the mean of six: 0.82^2 / (0.026^2 + 0.31^2 / 6)
// = 40, p below 1e-3: NOT CONFIRMED, the diagnosis quoted and the sample named.
TEST(EnsembleCheck, ABiasOneRunsScatterHidesIsFoundByTheMeanOfSix) {
  const NoiseModel nm = scalars(1, 0.026, 0.31);
  const auto c = ensemble_check({0.103}, {0.92}, {"planting-seed/interface_speed_lowest/all"}, nm, 6, 0.05, 2000, 3);
  EXPECT_NEAR(c.chi2, 0.817 * 0.817 / (0.026 * 0.026 + 0.31 * 0.31 / 6), 1e-6);
  EXPECT_TRUE(c.rejected);
  EXPECT_LT(c.p, 2e-3);
  const std::string v = packings_verdict(kNothing, c, 0.05);
  EXPECT_EQ(v.rfind("NOT CONFIRMED: ", 0), 0u) << v;
  EXPECT_NE(v.find("the mean of the model's 6 packings"), std::string::npos) << v;
  EXPECT_NE(v.find("planting-seed/interface_speed_lowest/all"), std::string::npos) << v;
  EXPECT_NE(v.find("The diagnosis said: " + kNothing), std::string::npos) << v;
  // A bias of a third of one run's scatter is within the mean's noise: the verdict stands, with the numbers.
  const auto small = ensemble_check({0.103}, {0.2}, {"planting-seed/interface_speed_lowest/all"}, nm, 6, 0.05, 2000, 3);
  EXPECT_NEAR(small.chi2, 0.097 * 0.097 / (0.026 * 0.026 + 0.31 * 0.31 / 6), 1e-6);
  EXPECT_FALSE(small.rejected) << small.p;
  const std::string kept = packings_verdict(kNothing, small, 0.05);
  EXPECT_EQ(kept.rfind(kNothing + ". Checked by the mean of the model's 6 packings: chi2 = ", 0), 0u) << kept;
  EXPECT_NE(kept.find("what remains is noise"), std::string::npos) << kept;
  // Other verdicts are not this check's.
  EXPECT_EQ(packings_verdict("UNEXPLAINED: no candidate ...", c, 0.05), "UNEXPLAINED: no candidate ...");
}
