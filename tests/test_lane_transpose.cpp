// core/lane_transpose.h against the plain definitions it stands for (one double at a time), for
// every count up to a full batch (the odd counts take its last, single-slot path).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "lane_transpose.h"

namespace {
constexpr int kN = 16;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(LaneTranspose, Gather3AllPicksEachSlotsVector) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const int slots = 50;
  std::vector<double> x(3 * slots), v(3 * slots);
  for (double& a : x) a = u(rng);
  for (double& a : v) a = u(rng);
  x[3 * 7 + 2] = -0.0;  // a signed zero keeps its sign
  for (int nk = 0; nk <= kN; ++nk) {
    uint32_t I[kN], J[kN];
    for (int k = 0; k < kN; ++k) I[k] = rng() % slots, J[k] = k == 0 ? 7 : rng() % slots;
    double xi[3][kN] = {}, xj[3][kN] = {}, vj[3][kN] = {};
    dibble::gather3_all<3, kN>(nk, {I, J, J}, {x.data(), x.data(), v.data()}, {xi, xj, vj});
    for (int k = 0; k < nk; ++k)
      for (int d = 0; d < 3; ++d) {
        EXPECT_TRUE(same_bits(xi[d][k], x[3 * I[k] + d])) << nk << " " << k << " " << d;
        EXPECT_TRUE(same_bits(xj[d][k], x[3 * J[k] + d])) << nk << " " << k << " " << d;
        EXPECT_TRUE(same_bits(vj[d][k], v[3 * J[k] + d])) << nk << " " << k << " " << d;
      }
    for (int k = nk; k < kN; ++k) EXPECT_EQ(xi[0][k], 0.0) << "lane " << k << " beyond the count written";
  }
}

TEST(LaneTranspose, RecordsToLanesAndBack) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int nk = 0; nk <= kN; ++nk) {
    std::vector<double> rec(8 * kN), back(8 * kN, 9.0);
    for (double& a : rec) a = u(rng);
    double lanes[8][kN] = {};
    double* const to[8] = {lanes[0], lanes[1], lanes[2], lanes[3], lanes[4], lanes[5], lanes[6], lanes[7]};
    dibble::gather_records(nk, rec.data(), to);
    for (int k = 0; k < nk; ++k)
      for (int f = 0; f < 8; ++f) EXPECT_TRUE(same_bits(lanes[f][k], rec[8 * k + f])) << nk << " " << k << " " << f;
    const double* const from[8] = {lanes[0], lanes[1], lanes[2], lanes[3], lanes[4], lanes[5], lanes[6], lanes[7]};
    dibble::scatter_records(nk, from, back.data());
    for (int k = 0; k < kN; ++k)
      for (int f = 0; f < 8; ++f)
        EXPECT_TRUE(same_bits(back[8 * k + f], k < nk ? rec[8 * k + f] : 9.0)) << nk << " " << k << " " << f;
  }
}

#if defined(__SSE2__)
TEST(LaneTranspose, LanePairsAreTwoLanesVectors) {
  double v[3][kN];
  for (int d = 0; d < 3; ++d)
    for (int k = 0; k < kN; ++k) v[d][k] = 10 * d + k;
  __m128d a, b;
  double za, zb;
  dibble::lane_pairs(v, 4, a, b, za, zb);
  double pa[2], pb[2];
  _mm_storeu_pd(pa, a), _mm_storeu_pd(pb, b);
  EXPECT_EQ(pa[0], 4.0);
  EXPECT_EQ(pa[1], 14.0);
  EXPECT_EQ(za, 24.0);
  EXPECT_EQ(pb[0], 5.0);
  EXPECT_EQ(pb[1], 15.0);
  EXPECT_EQ(zb, 25.0);
}
#endif
}  // namespace
