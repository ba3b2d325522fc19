// The diagnosis' statistics (loop/inference.h) on synthetic signatures with correlated noise, no
// DEM: a model of three channels (two phases of a force, one draft), candidate effects and a
// parameter with known response shapes, the measurement's noise and the model's packing noise
// both correlated in time. Each probe of the model gets its own packing noise, as a DEM run does.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "inference.h"
#include "runs.h"

using namespace dibble;
using namespace dibble::loop;
using namespace dibble::loop::inference;

namespace {

constexpr size_t kN = 120;  // 40 samples per channel segment

struct Synthetic {
  Vec t, mu;                          // sample times, the model without any effect
  std::vector<std::string> where, experiment;
  NoiseModel noise;
  std::vector<std::function<double(size_t, double)>> effect;  // effect k at value x, sample i
  std::vector<CandidateSpec> specs;
};

// Shapes: cohesion-like (grows with depth in the loading phase, pulls in withdrawal), an
// adhesion-like pull in withdrawal, a friction parameter scaling everything, and (not a candidate)
// a bump in the draft that none of them makes.
Synthetic make(double tau_meas = 0.0) {
  Synthetic s;
  Vec sm, sn;
  std::vector<NoiseBlock> blocks;
  const char* names[] = {"pen/force/loading", "pen/force/withdrawal", "blade/draft/all"};
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < 40; ++i) {
      s.t.push_back(0.2 + 0.005 * (40 * (c == 1) + i));
      const double x = i / 39.0;
      s.mu.push_back(c == 0 ? 2.0 * x : c == 1 ? 2.0 * (1 - x) * (1 - x) : 0.5 + 0.05 * std::sin(6 * x));
      s.where.push_back(names[c]);
      s.experiment.push_back(c < 2 ? "pen" : "blade");
      sm.push_back(0.05), sn.push_back(c == 2 ? 0.02 : 0.04 + 0.02 * x);
    }
  }
  // The force's two phases are one channel (one noise block), the draft another.
  blocks.push_back({0, 80, tau_meas, 0.02});
  blocks.push_back({80, 120, tau_meas, 0.015});
  s.noise = NoiseModel(s.t, sm, sn, blocks);
  auto frac = [](size_t i) { return static_cast<double>(i % 40) / 39.0; };
  // 0: cohesion (per unit strength, mildly nonlinear), 1: adhesion, 2: friction (about base 0.5).
  s.effect.push_back([=](size_t i, double x) {
    const double a = x * (1 + 0.2 * x), f = frac(i);
    return i < 40 ? 0.8 * a * f : i < 80 ? -0.3 * a * (1 - f) : 0.1 * a;
  });
  s.effect.push_back([=](size_t i, double x) { return i >= 40 && i < 80 ? -0.6 * x * std::exp(-4 * frac(i)) : 0.0; });
  s.effect.push_back([=](size_t i, double x) {
    const double d = x - 0.5;
    return (i < 80 ? 1.2 : 0.8) * d * (i < 40 ? frac(i) : i < 80 ? 1 - frac(i) : 1.0);
  });
  s.specs = {{"cohesion", "strength", "J/m^3", 0, 0, 1, 0, 20, true},
             {"adhesion", "work", "J/m^2", 0, 0, 1, 0, 20, true},
             {"friction", "friction", "", 0.5, 0.35, 0.65, 0.0, 1.5, false}};
  return s;
}

// The outside effect: a bump in the draft's middle, no candidate's shape.
double outside(size_t i, double x) { return i >= 80 ? x * std::exp(-std::pow((static_cast<double>(i) - 100) / 5.0, 2)) : 0.0; }

struct Case {
  Samples samples;
  Oracle oracle;
};

// The measured data: the model with `truth` (value per candidate; the friction's base is 0.5) and
// optionally the outside effect, plus measurement noise; the baseline: the model plus one
// packing's noise; every probe: the model at the probe plus its own packing's noise.
Case make_case(const Synthetic& s, const Vec& truth, uint64_t seed, double outside_strength = 0) {
  Case c;
  Rng rm(seed * 3 + 1), r0(seed * 3 + 2);
  const Vec m = s.noise.draw_meas(rm), n0 = s.noise.draw_model(r0);
  c.samples.where = s.where, c.samples.experiment = s.experiment;
  for (size_t i = 0; i < kN; ++i) {
    double y = s.mu[i];
    for (size_t k = 0; k < truth.size(); ++k) y += s.effect[k](i, truth[k]) - s.effect[k](i, s.specs[k].base);
    y += outside(i, outside_strength);
    c.samples.d.push_back(y + m[i]);
    c.samples.y0.push_back(s.mu[i] + n0[i]);
  }
  auto probe_seed = std::make_shared<uint64_t>(seed * 1000003);
  c.oracle = [s, probe_seed](const std::vector<Probe>& p) {
    std::vector<Vec> out;
    for (const auto& x : p) {
      Rng r(++*probe_seed);
      const Vec nk = s.noise.draw_model(r);
      Vec y(kN);
      for (size_t i = 0; i < kN; ++i)
        y[i] = s.mu[i] + s.effect[x.candidate](i, x.value) - s.effect[x.candidate](i, s.specs[x.candidate].base) + nk[i];
      out.push_back(y);
    }
    return out;
  };
  return c;
}

Options quick(uint64_t seed, bool intervals) {
  Options o;
  o.seed = seed;
  o.null_draws = 200;
  o.interval_draws = 200;
  o.intervals = intervals;
  return o;
}

// The diagnosis of one synthetic case: truth per candidate, data seed, the outside bump's strength.
Result diagnose_case(const Vec& truth, uint64_t seed, double outside_strength = 0, uint64_t opt_seed = 1) {
  static const Synthetic s = make();
  std::ostringstream log;
  const Case c = make_case(s, truth, seed, outside_strength);
  return infer(c.samples, s.noise, s.specs, c.oracle, quick(opt_seed, true), log);
}

}  // namespace

TEST(NoiseModel, WhitenedCorrelatedNoiseIsStandardNormal) {
  const Synthetic s = make(0.01);
  double sum = 0, sum_lag = 0;
  size_t count = 0;
  for (uint64_t k = 0; k < 400; ++k) {
    Rng a(k + 1), b(k + 100000);
    Vec r = s.noise.draw_meas(a);
    const Vec n = s.noise.draw_model(b);
    for (size_t i = 0; i < r.size(); ++i) r[i] -= n[i];
    const Vec w = s.noise.whiten(r);
    for (size_t i = 0; i < w.size(); ++i) sum += w[i] * w[i], ++count;
    for (size_t i = 1; i < 80; ++i) sum_lag += w[i] * w[i - 1];
  }
  // chi2 of 48,000 unit normals: mean 1 within 4 of its standard errors (sqrt(2 / 48000) = 0.0065).
  EXPECT_NEAR(sum / count, 1.0, 4 * std::sqrt(2.0 / count));
  // The whitened components are uncorrelated (raw lag-1 correlation of this noise is about 0.8).
  EXPECT_NEAR(sum_lag / (400.0 * 79), 0.0, 4 / std::sqrt(400.0 * 79));
  // The correlation time estimator recovers the model noise's 0.02 s from one long draw.
  NoiseModel long_noise(Vec(2000), Vec(2000, 1.0), Vec(2000, 0.0), {{0, 2000, 0.02, 0.0}});
  Vec t(2000);
  for (size_t i = 0; i < t.size(); ++i) t[i] = 0.005 * i;
  long_noise = NoiseModel(t, Vec(2000, 1.0), Vec(2000, 0.0), {{0, 2000, 0.02, 0.0}});
  Rng r(5);
  EXPECT_NEAR(correlation_time(t, long_noise.draw_meas(r)), 0.02, 0.004);
}

TEST(Inference, FalseAlarmRateIsWithinItsBinomialBound) {
  const Synthetic s = make();
  int alarms = 0;
  constexpr int kCases = 200;
  std::ostringstream log;
  for (int k = 0; k < kCases; ++k) {
    const Case c = make_case(s, {0, 0, 0.5}, 100 + k);
    const Result r = infer(c.samples, s.noise, s.specs, c.oracle, quick(900 + k, true), log);
    alarms += !r.selected.empty();
  }
  // Binomial(200, 0.05): mean 10, sd 3.1. Within 3 sd above; and not a test that never fires.
  std::printf("false alarms: %d of %d at alpha = 0.05\n", alarms, kCases);
  EXPECT_LE(alarms, 19);
  EXPECT_GE(alarms, 2);
}

// The analyst's noise model when the model's scatter is estimated, as `diagnose` does, from the
// model over 3 packings (variance per sample, averaged over +-8 samples of the channel), with its
// degrees of freedom (runs.h: spread_dof) or, without them, taken as exact.
NoiseModel estimated_noise(const Synthetic& s, uint64_t seed, bool with_dof) {
  std::vector<Vec> runs;
  for (int r = 0; r < 3; ++r) {
    Rng g(seed * 7 + r);
    runs.push_back(s.noise.draw_model(g));
  }
  Vec sn(kN), dof;
  for (const auto& b : s.noise.blocks()) {
    Vec var(b.end - b.begin), t(s.t.begin() + b.begin, s.t.begin() + b.end);
    for (size_t i = b.begin; i < b.end; ++i) {
      const double mean = (runs[0][i] + runs[1][i] + runs[2][i]) / 3;
      for (const auto& x : runs) var[i - b.begin] += (x[i] - mean) * (x[i] - mean) / 2;
    }
    for (size_t i = 0; i < var.size(); ++i) {
      double sum = 0;
      int k = 0;
      for (size_t j = i > 8 ? i - 8 : 0; j <= i + 8 && j < var.size(); ++j) sum += var[j], ++k;
      sn[b.begin + i] = std::sqrt(sum / k);
    }
    const Vec nu = spread_dof(t, b.tau_model, 3, 8);
    dof.insert(dof.end(), nu.begin(), nu.end());
  }
  NoiseModel n(s.t, s.noise.sigma_white(), s.noise.sigma_meas(), sn, s.noise.blocks());
  if (with_dof) n.set_dof({}, dof);
  return n;
}

TEST(NoiseModel, ChiSquareDrawsAndSpreadDegreesOfFreedom) {
  // chi2(nu): mean nu, variance 2 nu (also below nu = 2, where Gamma(nu/2) needs the boost).
  for (double nu : {0.8, 3.0, 11.5}) {
    Rng r(17);
    double m = 0, v = 0;
    constexpr int kDraws = 40000;
    std::vector<double> x(kDraws);
    for (double& y : x) y = chi_square(r, nu), m += y / kDraws;
    for (double y : x) v += (y - m) * (y - m) / (kDraws - 1);
    EXPECT_NEAR(m, nu, 4 * std::sqrt(2 * nu / kDraws)) << nu;
    EXPECT_NEAR(v / (2 * nu), 1.0, 0.06) << nu;
  }
  // White noise: K samples of 2 degrees of freedom each: 2 K.
  Vec t(40);
  for (size_t i = 0; i < t.size(); ++i) t[i] = 0.005 * i;
  EXPECT_DOUBLE_EQ(spread_dof(t, 0.0, 3, 8)[20], 2.0 * 17);
  EXPECT_DOUBLE_EQ(spread_dof(t, 0.0, 3, 8)[0], 2.0 * 9);  // the window cut at the channel's start
  // Correlated (tau 0.02 s = 4 samples): against the simulated spread of the local variance
  // estimate, Var(s^2) = 2 sigma^4 / nu.
  const NoiseModel n(t, Vec(40, 1.0), Vec(40, 1.0), {{0, 40, 0.02, 0.0}});
  const double nu = spread_dof(t, 0.02, 3, 8)[20];
  double m = 0, m2 = 0;
  constexpr int kSets = 4000;
  for (int k = 0; k < kSets; ++k) {
    std::vector<Vec> runs;
    for (int r = 0; r < 3; ++r) {
      Rng g(1000 + 3 * k + r);
      runs.push_back(n.draw_meas(g));
    }
    double est = 0;
    for (size_t i = 12; i <= 28; ++i) {
      const double mean = (runs[0][i] + runs[1][i] + runs[2][i]) / 3;
      for (const auto& x : runs) est += (x[i] - mean) * (x[i] - mean) / 2 / 17;
    }
    m += est / kSets, m2 += est * est / kSets;
  }
  EXPECT_NEAR(m, 1.0, 0.03);
  EXPECT_LT(nu, 2.0 * 17 / 2);  // far fewer than white noise's 34
  EXPECT_NEAR((m2 - m * m) / (2.0 / nu), 1.0, 0.1) << "nu = " << nu;
}

TEST(Inference, FalseAlarmRateHoldsWithAnEstimatedScatter) {
  // Every case: its own scatter estimate from 3 packings. Taken as exact, the estimate's error
  // (too small in half the segments) makes the misfit look real; with its degrees of freedom the
  // null draws the true scatter too. A false alarm: anything but NOTHING MISSING.
  const Synthetic s = make();
  int alarms = 0, alarms_exact = 0;
  constexpr int kCases = 200;
  std::ostringstream log;
  for (int k = 0; k < kCases; ++k) {
    const Case c = make_case(s, {0, 0, 0.5}, 4100 + k);
    for (bool with_dof : {true, false}) {
      const NoiseModel est = estimated_noise(s, 8100 + k, with_dof);
      const Result r = infer(c.samples, est, s.specs, c.oracle, quick(600 + k, false), log);
      (with_dof ? alarms : alarms_exact) += r.verdict.rfind("NOTHING MISSING", 0) != 0;
    }
  }
  // Two tests at 5 % each (a selection; the misfit that remains, one min-p test over its groups
  // and the total): at most 10 %, Binomial(200, 0.1): mean 20, sd 4.2; within 3 sd above. (Taken as
  // exact, the same cases gave 29 to 33: most of them misfit "found" in a segment whose scatter
  // came out small.)
  std::printf("false alarms with an estimated scatter: %d of %d (taken as exact: %d)\n", alarms, kCases, alarms_exact);
  EXPECT_LE(alarms, 32);
  EXPECT_GE(alarms, 2);
}

TEST(Inference, IntervalsCoverTruthsOffTheNodes) {
  const Synthetic s = make();
  int covered = 0, found = 0;
  constexpr int kCases = 100;
  std::ostringstream log;
  for (int k = 0; k < kCases; ++k) {
    Rng r(77 + k);
    const double truth = 0.15 + 0.7 * r.uniform();  // anywhere in the range, not at 0.5 or 1
    const Case c = make_case(s, {truth, 0, 0.5}, 300 + k);
    const Result res = infer(c.samples, s.noise, s.specs, c.oracle, quick(500 + k, true), log);
    const auto& cr = res.candidates[0];
    covered += cr.lower <= truth && truth <= cr.upper;
    found += !res.selected.empty() && res.selected[0] == 0;
  }
  std::printf("95 %% intervals: %d of %d cover the truth; found first %d\n", covered, kCases, found);
  EXPECT_GE(covered, 90);
  EXPECT_GE(found, 90);
}

TEST(Inference, ATruthBeyondTheRangeIsFoundByWidening) {
  const Result r = diagnose_case({4.0, 0, 0.5}, 42, 0, 1);  // 4x the searched maximum of 1
  ASSERT_FALSE(r.selected.empty()) << r.verdict;
  EXPECT_EQ(r.selected[0], 0u);
  const auto& cr = r.candidates[0];
  EXPECT_GE(cr.widenings, 1);
  EXPECT_GE(cr.spec.hi, 4.0);
  EXPECT_NEAR(cr.value, 4.0, 0.6) << r.verdict;
  EXPECT_LE(cr.lower, 4.0);
  EXPECT_GE(cr.upper, 4.0);
  EXPECT_EQ(r.verdict.rfind("EXPLAINED", 0), 0u) << r.verdict;
}

TEST(Inference, AMisfitOutsideTheCandidatesIsUnexplained) {
  const Result r = diagnose_case({0, 0, 0.5}, 43, 0.3, 2);
  EXPECT_EQ(r.verdict.find("EXPLAINED"), r.verdict.find("UNEXPLAINED") + 2) << r.verdict;  // never "EXPLAINED:" alone
  EXPECT_NE(r.verdict.find("blade/draft/all"), std::string::npos) << r.verdict;
  EXPECT_FALSE(r.fully_explained);
}

TEST(Inference, APartialFixIsNotCalledTheAnswer) {
  const Result r = diagnose_case({0.6, 0, 0.5}, 44, 0.3, 3);  // a cohesion plus the outside bump
  ASSERT_FALSE(r.selected.empty()) << r.verdict;
  EXPECT_EQ(r.selected[0], 0u);
  EXPECT_EQ(r.verdict.rfind("PARTIAL", 0), 0u) << r.verdict;
  EXPECT_NE(r.verdict.find("blade/draft/all"), std::string::npos) << r.verdict;
}

TEST(Inference, TwoEffectsAreFoundInOrderOfSize) {
  const Result r = diagnose_case({0.7, 0.45, 0.5}, 45, 0, 4);
  ASSERT_EQ(r.selected.size(), 2u) << r.verdict;
  EXPECT_EQ(r.selected[0], 0u);
  EXPECT_EQ(r.selected[1], 1u);
  for (size_t k : {0, 1}) {
    const double truth = k == 0 ? 0.7 : 0.45;
    EXPECT_LE(r.candidates[k].lower, truth) << r.verdict;
    EXPECT_GE(r.candidates[k].upper, truth) << r.verdict;
  }
  EXPECT_EQ(r.verdict.rfind("EXPLAINED", 0), 0u) << r.verdict;
}

TEST(Inference, AMisCalibratedParameterCompetesWithTheEffects) {
  const Result r = diagnose_case({0, 0, 0.62}, 46, 0, 5);  // friction 0.62 where the model has 0.5
  ASSERT_FALSE(r.selected.empty()) << r.verdict;
  EXPECT_EQ(r.selected[0], 2u) << r.verdict;
  // Within its interval's width of the truth (the coverage itself is the test above).
  EXPECT_NEAR(r.candidates[2].value, 0.62, r.candidates[2].upper - r.candidates[2].lower) << r.verdict;
  EXPECT_NE(r.verdict.find("mis-calibrated"), std::string::npos) << r.verdict;
}

TEST(Inference, AnUndetectedEffectGetsAnUpperLimit) {
  const Result r = diagnose_case({0, 0, 0.5}, 47, 0, 6);
  ASSERT_TRUE(r.selected.empty()) << r.verdict;  // this draw (fixed seeds) is not one of the 5 % false alarms
  EXPECT_EQ(r.verdict.rfind("NOTHING MISSING", 0), 0u) << r.verdict;
  // The limit is above 0 and below what the data would have shown plainly (the detected 0.15-0.85
  // of the coverage test).
  EXPECT_GT(r.candidates[0].upper, 0.0);
  EXPECT_LT(r.candidates[0].upper, 0.5);
  EXPECT_EQ(r.candidates[0].lower, 0.0);
}

// Two scalar samples (a shear test's cohesion and friction angle) and two candidate parameters,
// each moving one of them: fitted together they leave a zero misfit by construction, so the
// verdict is UNDETERMINED (not "the rest is noise" from zero degrees of freedom); a third
// candidate is never tried. The data: 20 sigma off in the first sample, 8 in the second.
TEST(Inference, AsManyValuesAsSamplesIsUndeterminedNotExplained) {
  const Vec t{0.0, 1.0}, meas{1.0, 1.0}, model{0.2, 0.2};
  const NoiseModel noise(t, meas, model, {{0, 1, 0, 0}, {1, 2, 0, 0}});
  Samples s;
  s.d = {20.0, 8.0}, s.y0 = {0.0, 0.0};
  s.where = {"shear/cohesion/all", "shear/friction_angle/all"}, s.experiment = {"shear", "shear"};
  const std::vector<CandidateSpec> specs{{"a of soil", "a", "", 1, 0.5, 1.5, 0, 100, false},
                                         {"b of soil", "b", "", 1, 0.5, 1.5, 0, 100, false},
                                         {"c of soil", "c", "", 1, 0.5, 1.5, 0, 100, false}};
  // Sample 0 moves 20 per unit of a, sample 1 8 per unit of b (the truth: a = b = 2); c moves
  // both, 5 and -2 per unit: it would be a third value for two samples.
  const Oracle oracle = [](const std::vector<Probe>& p) {
    std::vector<Vec> out;
    for (const auto& x : p)
      out.push_back(x.candidate == 0   ? Vec{20 * (x.value - 1), 0.0}
                    : x.candidate == 1 ? Vec{0.0, 8 * (x.value - 1)}
                                       : Vec{5 * (x.value - 1), -2 * (x.value - 1)});
    return out;
  };
  std::ostringstream log;
  const Result r = infer(s, noise, specs, oracle, quick(7, false), log);
  ASSERT_EQ(r.selected.size(), 2u) << r.verdict;
  EXPECT_TRUE(r.undetermined);
  EXPECT_FALSE(r.fully_explained && !r.undetermined);
  EXPECT_EQ(r.verdict.rfind("UNDETERMINED", 0), 0u) << r.verdict;
  bool said = false;
  for (const auto& w : r.warnings) said = said || w.find("no degree of freedom") != std::string::npos;
  EXPECT_TRUE(said) << log.str();
  EXPECT_EQ(log.str().find("step 3"), std::string::npos) << log.str();  // c never tried
}

// One scalar sample 20 sigma off and one candidate that can move it by at most 2 (its limit): fitted
// as many values as samples, yet the misfit that remains is real, and the verdict says so (not
// UNDETERMINED, which is for a zero misfit that tests nothing).
TEST(Inference, MisfitLeftAfterAsManyValuesAsSamplesIsStillReported) {
  const NoiseModel noise(Vec{0.0}, Vec{1.0}, Vec{0.2}, {{0, 1, 0, 0}});
  Samples s;
  s.d = {20.0}, s.y0 = {0.0};
  s.where = {"repose/repose_angle/all"}, s.experiment = {"repose"};
  const std::vector<CandidateSpec> specs{{"a of soil", "a", "", 1, 0.5, 1.5, 0, 2, false}};
  const Oracle oracle = [](const std::vector<Probe>& p) {
    std::vector<Vec> out;
    for (const auto& x : p) out.push_back(Vec{2 * (x.value - 1)});
    return out;
  };
  std::ostringstream log;
  const Result r = infer(s, noise, specs, oracle, quick(3, false), log);
  ASSERT_EQ(r.selected.size(), 1u) << r.verdict;  // a is supported: as many values as samples
  EXPECT_FALSE(r.undetermined) << r.verdict;
  EXPECT_NE(r.verdict.rfind("UNDETERMINED", 0), 0u) << r.verdict;
  EXPECT_GT(r.chi2_final, 100.0) << r.verdict;  // at least (20 - 2)^2 / (1 + 0.2^2) of it stays
  // The warning says which end a held: its top (2), the data asking for more.
  auto warned = [](const Result& x, const std::string& what) {
    for (const auto& w : x.warnings)
      if (w.find("a of soil: its best value alone is at the limit of what a allows") != std::string::npos &&
          w.find(what) != std::string::npos)
        return true;
    return false;
  };
  EXPECT_TRUE(warned(r, "(2 ): the data ask for more than this effect can give")) << r.verdict;
  // The mirror image: the data 20 below, a held at its lowest (0): they ask for less than it can be.
  s.d = {-20.0};
  const Result low = infer(s, noise, specs, oracle, quick(3, false), log);
  EXPECT_TRUE(warned(low, "(0 ): the data ask for less than it can be")) << low.verdict;
  EXPECT_FALSE(warned(low, "more than")) << low.verdict;
}
