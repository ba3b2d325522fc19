// The diagnosis' statistics (loop/inference.h) on synthetic signatures with correlated noise, no
// DEM: a model of three channels (two phases of a force, one draft), candidate effects and a
// parameter with known response shapes, the measurement's noise and the model's packing noise
// both correlated in time. Each probe of the model gets its own packing noise, as a DEM run does.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "inference.h"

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
