// The bond loop runs bonds in batches (BondEffect::step_batch, structure of arrays, SSE2, AVX2 and
// AVX-512 variants: core/simd_variants.h). Each variant must give exactly what step() gives one bond
// at a time: outputs, break flags and the intact bonds' states, bit for bit, on random bonds that
// cover every branch (fresh bonds with zero state, tangential state along the axis, bonds that break
// in tension and in shear, energy tracked or not). The solver calls step_ends (geometry, law and
// loads from the two ends' motion): the three stages and the parallel bond's one pass must equal
// the same done one bond at a time with Eigen's vectors and step().
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "bond_lanes.h"
#include "effect.h"
#include "simd_variants.h"

using namespace dibble;
using namespace dibble::models;

namespace {

std::unique_ptr<BondEffect> parallel_bond(double sigma, double tau) {
  const EffectInfo* info = Registry::instance().find(Role::Bond, "parallel");
  ParamValues p;
  for (const auto& s : info->params) p[s.name] = s.def;
  p["bond_normal_stiffness"] = 2.4e9, p["bond_shear_stiffness"] = 1.7e9;
  p["bond_normal_strength"] = sigma, p["bond_shear_strength"] = tau;
  return std::unique_ptr<BondEffect>(static_cast<BondEffect*>(info->make(p).release()));
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Case {
  BondBatch batch;
  std::vector<double> state;
};

// A batch of n random bonds; kind picks the special cases of bond k by k % 8.
Case random_batch(std::mt19937_64& rng, int n, bool energy) {
  std::normal_distribution<double> g(0.0, 1.0);
  Case c;
  BondBatch& b = c.batch;
  b.count = n, b.dt = 1e-5, b.energy = energy;
  c.state.assign(size_t(n) * 8, 0.0);
  for (int k = 0; k < n; ++k) {
    Vec3 n3(g(rng), g(rng), g(rng));
    n3.normalize();
    for (int d = 0; d < 3; ++d) {
      b.n[d][k] = n3[d];
      b.v_rel[d][k] = 0.01 * g(rng);
      b.w_rel[d][k] = 5.0 * g(rng);
    }
    b.dist[k] = 2.2e-3, b.ri[k] = 1e-3, b.rj[k] = 1e-3;
    double* s = c.state.data() + size_t(k) * 8;
    switch (k % 8) {
      case 0: break;  // a fresh bond: F_t . n == 0 exactly (rotate_into_plane returns early)
      case 1:         // tangential force and moment along the axis: nothing is left after projection
        for (int d = 0; d < 3; ++d) s[1 + d] = 0.3 * n3[d], s[5 + d] = 1e-6 * n3[d];
        s[0] = 0.1;
        break;
      default:
        for (int j = 0; j < 8; ++j) s[j] = (j == 0 || j >= 4 ? 1e-5 : 1.0) * g(rng) * (k % 8 == 7 ? 40 : 1);
    }
  }
  return c;
}

// One bond at a time through step(), the reference: the base class's loop (what a law without a
// batch of its own gets).
Case one_by_one(const BondEffect& law, Case c) {
  law.BondEffect::step_batch(c.batch, c.state.data(), 8);
  return c;
}

// Compares outputs and intact states; returns the number of broken bonds seen.
int expect_same(const Case& ref, const Case& got, const char* what) {
  int broken = 0;
  for (int k = 0; k < ref.batch.count; ++k) {
    SCOPED_TRACE(testing::Message() << what << ", bond " << k);
    EXPECT_EQ(ref.batch.brk[k], got.batch.brk[k]);
    if (ref.batch.brk[k] != got.batch.brk[k]) continue;
    EXPECT_TRUE(same_bits(ref.batch.fn[k], got.batch.fn[k])) << ref.batch.fn[k] << " vs " << got.batch.fn[k];
    EXPECT_TRUE(same_bits(ref.batch.stored[k], got.batch.stored[k]));
    for (int d = 0; d < 3; ++d) {
      EXPECT_TRUE(same_bits(ref.batch.ft[d][k], got.batch.ft[d][k])) << d;
      EXPECT_TRUE(same_bits(ref.batch.torque[d][k], got.batch.torque[d][k])) << d;
    }
    if (ref.batch.brk[k] != BondBreak::None) {
      ++broken;
      continue;  // a broken bond's state is unspecified (it is removed)
    }
    for (int j = 0; j < 8; ++j) EXPECT_TRUE(same_bits(ref.state[k * 8 + j], got.state[k * 8 + j])) << "slot " << j;
  }
  return broken;
}

// Runs body(variant) with each SIMD variant this machine can run switched on in turn.
template <class Body>
void in_every_variant(Body body) {
  const SimdVariant had = simd_variant;
  for (SimdVariant variant : {SimdVariant::Baseline, SimdVariant::Avx2, SimdVariant::Avx512}) {
    if (!simd_available(variant)) continue;  // this machine cannot run it
    simd_variant = variant;
    body(variant);
  }
  simd_variant = had;
}

// body(variant, energy, n) for every variant, with energies kept and not, for batches of each size.
template <class Body>
void for_each_batch(std::initializer_list<int> sizes, Body body) {
  in_every_variant([&](SimdVariant variant) {
    for (bool energy : {false, true})
      for (int n : sizes) body(variant, energy, n);
  });
}

}  // namespace

TEST(BondBatch, EqualsOneByOneInEverySimdVariant) {
  std::mt19937_64 rng(20261215);
  // Strengths that about a third of the random bonds exceed, in tension or in shear.
  const auto law = parallel_bond(2e5, 2e5);
  int broken = 0, cases = 0;
  for_each_batch({1, 3, 8, 31, 32, 33, BondBatch::kMax - 1, BondBatch::kMax}, [&](SimdVariant variant, bool energy, int n) {
    const Case in = random_batch(rng, n, energy);
    const Case ref = one_by_one(*law, in);
    Case got = in;
    law->step_batch(got.batch, got.state.data(), 8);
    broken += expect_same(ref, got, simd_name(variant));
    ++cases;
  });
  EXPECT_GT(broken, cases);  // both branches of the break test were exercised
}

// A wider stride (a bond list holding a law with more state) leaves the other slots alone.
TEST(BondBatch, WiderStrideKeepsTheOtherSlots) {
  std::mt19937_64 rng(7);
  const auto law = parallel_bond(1e12, 1e12);
  const Case in = random_batch(rng, 5, false);
  const Case ref = one_by_one(*law, in);
  BondBatch b = in.batch;
  std::vector<double> wide(5 * 10, -7.0);
  for (int k = 0; k < 5; ++k) std::copy_n(in.state.begin() + k * 8, 8, wide.begin() + k * 10);
  law->step_batch(b, wide.data(), 10);
  for (int k = 0; k < 5; ++k) {
    for (int j = 0; j < 8; ++j) EXPECT_TRUE(same_bits(ref.state[k * 8 + j], wide[k * 10 + j]));
    EXPECT_EQ(wide[k * 10 + 8], -7.0);
    EXPECT_EQ(wide[k * 10 + 9], -7.0);
  }
}

namespace {

struct EndsCase {
  Case c;
  BondEnds e;
};

// random_batch's bonds and states, their ends placed so that the axis is about the batch's n (case 1's
// state along the axis then keeps a tangential part of round-off size), with random motion.
EndsCase random_ends(std::mt19937_64& rng, int n, bool energy) {
  std::normal_distribution<double> g(0.0, 1.0);
  EndsCase ec{random_batch(rng, n, energy), {}};
  BondBatch& b = ec.c.batch;
  BondEnds& e = ec.e;
  for (int k = 0; k < n; ++k) {
    b.ri[k] = 1e-3 * (1.0 + 0.3 * g(rng) * g(rng)), b.rj[k] = 1e-3 * (1.0 + 0.3 * g(rng) * g(rng));
    const double dist = (b.ri[k] + b.rj[k]) * (1.0 + 0.05 * g(rng));  // a gap or an overlap
    for (int d = 0; d < 3; ++d) {
      e.xj[d][k] = 0.01 * g(rng);
      e.xi[d][k] = e.xj[d][k] + dist * b.n[d][k];
      e.vi[d][k] = 0.01 * g(rng), e.vj[d][k] = 0.01 * g(rng);
      e.wi[d][k] = 5.0 * g(rng), e.wj[d][k] = 5.0 * g(rng);
    }
  }
  return ec;
}

// The reference for step_ends, written apart from models/bond_lanes.h: each bond's geometry with
// Eigen's 3-vectors (in the order the solver has always used, so the bits can be compared), the
// law's step() one bond at a time, the loads of Potyondy & Cundall (f = F_n n + F_t on i;
// T_i = (-l_i n) x F_t + M, T_j = (l_j n) x (-F_t) - M).
EndsCase one_by_one_ends(const BondEffect& law, EndsCase c) {
  BondBatch& b = c.c.batch;
  BondEnds& e = c.e;
  auto at = [&](const double (&a)[3][kBondLanes], int k) { return Vec3(a[0][k], a[1][k], a[2][k]); };
  for (int k = 0; k < b.count; ++k) {
    const Vec3 d = at(e.xi, k) - at(e.xj, k);
    BondInput in;
    in.dist = std::sqrt(d.squaredNorm());
    in.n = Vec3(d.x() / in.dist, d.y() / in.dist, d.z() / in.dist);
    in.ri = b.ri[k], in.rj = b.rj[k];
    const double half_delta = 0.5 * (in.ri + in.rj - in.dist);
    const double li = in.ri - half_delta, lj = in.rj - half_delta;
    const Vec3 wi = at(e.wi, k), wj = at(e.wj, k);
    in.v_rel = (at(e.vi, k) + wi.cross(-li * in.n)) - (at(e.vj, k) + wj.cross(lj * in.n));
    in.w_rel = wi - wj;
    in.dt = b.dt, in.energy = b.energy;
    BondOutput out;
    b.brk[k] = law.step(in, out, c.c.state.data() + size_t(k) * 8);
    b.stored[k] = out.stored;
    const Vec3 f = out.fn * in.n + out.ft;
    const Vec3 ti = (-li * in.n).cross(out.ft) + out.torque, tj = (lj * in.n).cross(-out.ft) - out.torque;
    for (int c3 = 0; c3 < 3; ++c3) e.f[c3][k] = f[c3], e.ti[c3][k] = ti[c3], e.tj[c3][k] = tj[c3];
  }
  return c;
}

}  // namespace

// The solver's call, both ways it can run (the three stages every bond law has, and the parallel
// bond's one pass), against the reference above, bit for bit.
TEST(BondBatch, OnePassAndStagesEqualOneByOneInEverySimdVariant) {
  std::mt19937_64 rng(20261224);
  const auto law = parallel_bond(2e5, 2e5);
  int broken = 0, intact = 0;
  for_each_batch({1, 2, 7, 8, 9, 31, 32, 33, BondBatch::kMax - 1, BondBatch::kMax}, [&](SimdVariant variant, bool energy, int n) {
    const EndsCase in = random_ends(rng, n, energy);
    const EndsCase ref = one_by_one_ends(*law, in);
    EndsCase staged = in, one_pass = in;
    law->BondEffect::step_ends(staged.c.batch, staged.e, staged.c.state.data(), 8);
    law->step_ends(one_pass.c.batch, one_pass.e, one_pass.c.state.data(), 8);
    for (const EndsCase* got : {&staged, &one_pass})
      for (int k = 0; k < n; ++k) {
        SCOPED_TRACE(testing::Message() << simd_name(variant) << (got == &staged ? ", staged" : ", one pass")
                                        << ", n " << n << ", bond " << k);
        ASSERT_EQ(ref.c.batch.brk[k], got->c.batch.brk[k]);
        EXPECT_TRUE(same_bits(ref.c.batch.stored[k], got->c.batch.stored[k]));
        const bool is_broken = ref.c.batch.brk[k] != BondBreak::None;
        if (got == &one_pass) ++(is_broken ? broken : intact);
        if (is_broken) continue;  // no loads (the solver skips them) and the state is unspecified
        for (int d = 0; d < 3; ++d) {
          EXPECT_TRUE(same_bits(ref.e.f[d][k], got->e.f[d][k])) << "f " << d;
          EXPECT_TRUE(same_bits(ref.e.ti[d][k], got->e.ti[d][k])) << "t_i " << d;
          EXPECT_TRUE(same_bits(ref.e.tj[d][k], got->e.tj[d][k])) << "t_j " << d;
        }
        for (int j = 0; j < 8; ++j)
          EXPECT_TRUE(same_bits(ref.c.state[k * 8 + j], got->c.state[k * 8 + j])) << "slot " << j;
      }
  });
  // Both outcomes exercised.
  EXPECT_GT(broken, 20);
  EXPECT_GT(intact, 20);
}
