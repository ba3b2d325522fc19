// The fused Hertz-Mindlin(-CDT) laws' lane form (models/contact_lanes.h, PairLaw::apply_lanes) against
// the same effects called one contact at a time: the same bits in both SIMD variants (SSE2, AVX2),
// over batches that cover every branch the lane form turns into a select: sticking and sliding,
// a fresh spring (xi = 0: rotate_into_plane's c = 0 exit), a spring along the normal (its p2 ~ 0
// exit), no relative rolling (w = 0), and batches of every length up to the batch size.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "contact_lanes.h"
#include "contact_law.h"
#include "simd_variants.h"

using namespace dibble;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Batch {
  std::vector<models::ContactInput> in;
  std::vector<std::vector<double>> hist;
};

// n random touching contacts; kind selects the special cases above for some lanes.
Batch random_batch(std::mt19937_64& rng, int n, int hs) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Batch b;
  for (int k = 0; k < n; ++k) {
    models::ContactInput in;
    in.n = Vec3(0.2 * u(rng), 0.2 * u(rng), 1.0).normalized();
    in.delta = 1e-6 * (1.05 + u(rng));
    in.r_eff = 5e-4 * (1.5 + u(rng)), in.m_eff = 3e-6 * (1.5 + u(rng)), in.roll_inertia = 1.2e-12 * (1.5 + u(rng));
    in.v_rel = Vec3(2e-3 * u(rng), 2e-3 * u(rng), 1e-2 * u(rng));
    in.w_rel = Vec3(20 * u(rng), 20 * u(rng), 5 * u(rng));
    in.dt = 5e-5;
    std::vector<double> h(hs, 0.0);
    const int kind = static_cast<int>(rng() % 5);
    const double scale = kind == 1 ? 1e-4 : 1e-7;  // a long spring slides, a short one sticks
    if (kind != 2) h[0] = scale * u(rng), h[1] = scale * u(rng), h[2] = scale * u(rng);  // kind 2: fresh
    if (kind == 3) h[0] = 1e-7 * in.n.x(), h[1] = 1e-7 * in.n.y(), h[2] = 1e-7 * in.n.z();  // along n
    if (kind == 4) in.w_rel = Vec3::Zero();  // no relative rotation: w = 0
    for (int s = 3; s < hs; ++s) h[s] = u(rng);  // CDT's energy slots: left as they are
    b.in.push_back(in);
    b.hist.push_back(h);
  }
  return b;
}

// The batch through the law's lane form, as dem/system.cpp's flush does: inputs gathered into
// lanes, outputs zeroed, the law's lane form, outputs scattered back.
void fused_lanes(const models::PairLaw& law, const std::vector<models::ContactInput>& in,
                 std::vector<models::ContactOutput>& out, std::vector<double*>& hist) {
  models::ContactLanes L;
  L.count = static_cast<int>(in.size());
  L.dt = in[0].dt;
  for (int k = 0; k < L.count; ++k) {
    const models::ContactInput& c = in[k];
    for (int d = 0; d < 3; ++d) L.n[d][k] = c.n[d], L.v_rel[d][k] = c.v_rel[d], L.w_rel[d][k] = c.w_rel[d];
    L.delta[k] = c.delta, L.r_eff[k] = c.r_eff, L.m_eff[k] = c.m_eff, L.roll_inertia[k] = c.roll_inertia;
    L.fn[k] = 0.0, L.kn[k] = 0.0;
    for (int d = 0; d < 3; ++d) L.ft[d][k] = 0.0, L.torque[d][k] = 0.0;
  }
  law.apply_lanes(L, hist.data());
  for (int k = 0; k < L.count; ++k) {
    out[k].fn = L.fn[k], out[k].kn = L.kn[k];
    for (int d = 0; d < 3; ++d) out[k].ft[d] = L.ft[d][k], out[k].torque[d] = L.torque[d][k];
  }
}

}  // namespace

// Both fusions with a lane form: hertz + mindlin + cdt and hertz + mindlin.
class ContactLanes : public ::testing::TestWithParam<bool> {};

TEST_P(ContactLanes, FusedBatchEqualsEffectsOneByOneInEverySimdVariant) {
  models::Material soil = models::complete_material({"soil", 1452, 1e6, 0, 0.42});
  const models::ParamValues v{{"restitution", 0.45}, {"friction", 0.4}, {"rolling_friction", 0.3}};
  using models::Role;
  std::vector<models::EffectChoice> law{{Role::Normal, "hertz"}, {Role::Tangential, "mindlin"}};
  if (GetParam()) law.push_back({Role::Rolling, "cdt"});
  const models::PairLaw fused(soil, soil, law, v), plain(soil, soil, law, v, false);
  ASSERT_TRUE(fused.fused());
  ASSERT_TRUE(fused.has_lanes());
  const int hs = fused.history_slots();
  ASSERT_EQ(hs, GetParam() ? 7 : 3);
  std::mt19937_64 rng(20261221);
  const SimdVariant had = simd_variant;
  int slides = 0, sticks = 0, variants = 0;
  for (SimdVariant variant : {SimdVariant::Baseline, SimdVariant::Avx2, SimdVariant::Avx512}) {
    if (!simd_available(variant)) continue;  // this machine cannot run it
    simd_variant = variant;
    ++variants;
    for (int n = 1; n <= models::ContactLanes::kMax; ++n)
      for (int rep = 0; rep < 20; ++rep) {
        Batch a = random_batch(rng, n, hs), b = a;
        std::vector<models::ContactOutput> oa(n), ob(n);
        std::vector<double*> pa(n);
        for (int k = 0; k < n; ++k) pa[k] = a.hist[k].data();
        fused_lanes(fused, a.in, oa, pa);
        for (int k = 0; k < n; ++k) plain.apply(b.in[k], ob[k], b.hist[k].data());
        for (int k = 0; k < n; ++k) {
          const std::string where = std::string(simd_name(variant)) + " n " + std::to_string(n) + " lane " +
                                    std::to_string(k);
          ASSERT_TRUE(same_bits(oa[k].fn, ob[k].fn)) << where << ": " << oa[k].fn << " vs " << ob[k].fn;
          ASSERT_TRUE(same_bits(oa[k].kn, ob[k].kn)) << where;
          for (int d = 0; d < 3; ++d) {
            ASSERT_TRUE(same_bits(oa[k].ft[d], ob[k].ft[d])) << where << " ft " << d << ": " << oa[k].ft[d] << " vs " << ob[k].ft[d];
            ASSERT_TRUE(same_bits(oa[k].torque[d], ob[k].torque[d])) << where << " torque " << d;
          }
          for (int s = 0; s < hs; ++s) ASSERT_TRUE(same_bits(a.hist[k][s], b.hist[k][s])) << where << " slot " << s;
          (ob[k].ft.norm() >= 0.4 * std::fabs(ob[k].fn) * (1 - 1e-12) ? slides : sticks)++;
        }
      }
  }
  simd_variant = had;
  EXPECT_GT(slides, 100 * variants);  // both sides of the Coulomb select were compared
  EXPECT_GT(sticks, 100 * variants);
}

INSTANTIATE_TEST_SUITE_P(Fusions, ContactLanes, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "HertzMindlinCdt" : "HertzMindlin"; });
