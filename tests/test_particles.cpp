// The particle arrays' re-ordering (dem/particles.h): every array, the strided histories included,
// ends up with slot k holding what slot order[k] held, on one thread and on two (which share the
// arrays out), against a copy made element by element.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "particles.h"
#include "rng.h"

using namespace dibble;

namespace {
// 5,000 particles (above the size at which two threads share the work) with distinct values in
// every array, and wall and mesh histories of the strides a 5-wall, hertz-mindlin-cdt run has.
dem::Particles filled() {
  dem::Particles p;
  dem::Rng rng(3);
  p.set_wall_stride(35);
  p.set_mesh_stride(44);
  for (int k = 0; k < 5000; ++k) {
    const size_t i = p.add(Vec3(rng.uniform(), rng.uniform(), rng.uniform()),
                           Vec3(rng.uniform(), rng.uniform(), rng.uniform()), 1e-3 * rng.uniform(0.5, 1.5), k % 3,
                           1452.0);
    p.w[i] = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
    p.f[i] = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
    p.t[i] = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
    p.f_ext[i] = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
    p.wall_mask[i] = static_cast<uint32_t>(k * 7);
    p.mesh_contacts[i] = static_cast<uint8_t>(k % 5);
  }
  for (double& h : p.wall_hist) h = rng.uniform();
  for (double& h : p.mesh_hist) h = rng.uniform();
  return p;
}
}  // namespace

// Three kinds of order: a full shuffle (gathered whole), a rebuild's re-sort, where a few particles
// enter other cells and the slots between shift by one (only the moved slots are rewritten:
// reading one of them after it was written, or skipping one, fails this), and the identity.
TEST(Particles, PermuteMovesEverySlotsDataOnOneAndTwoThreads) {
  const dem::Particles before = filled();
  const size_t n = before.size();
  std::vector<uint32_t> shuffle(n), resort(n), identity(n);
  std::iota(shuffle.begin(), shuffle.end(), 0u);
  identity = resort = shuffle;
  dem::Rng rng(9);
  for (size_t k = n - 1; k > 0; --k) std::swap(shuffle[k], shuffle[static_cast<size_t>(rng.uniform() * (k + 1)) % (k + 1)]);
  for (int m = 0; m < 12; ++m) {  // particle a moves to slot b, forwards or backwards
    const size_t a = static_cast<size_t>(rng.uniform() * n) % n;
    const size_t b = std::min(n - 1, static_cast<size_t>(std::max(0.0, double(a) + rng.uniform(-0.02, 0.02) * double(n))));
    if (a < b) std::rotate(resort.begin() + a, resort.begin() + a + 1, resort.begin() + b + 1);
    else std::rotate(resort.begin() + b, resort.begin() + a, resort.begin() + a + 1);
  }
  size_t moved = 0;
  for (size_t k = 0; k < n; ++k) moved += resort[k] != k;
  ASSERT_GT(moved, n / 20);
  ASSERT_LT(moved, n / 2);  // the case a rebuild meets: a fifth of the slots in a planting run
  for (const auto* order_p : {&shuffle, &resort, &identity})
  for (int threads : {1, 2}) {
    const std::vector<uint32_t>& order = *order_p;
    SCOPED_TRACE(std::string(order_p == &shuffle ? "shuffle" : order_p == &resort ? "re-sort" : "identity") + ", " +
                 std::to_string(threads) + " thread(s)");
    dem::Particles p = before;
    p.permute(order, threads);
    ASSERT_EQ(p.size(), before.size());
    for (size_t k = 0; k < order.size(); ++k) {
      const size_t o = order[k];
      ASSERT_EQ(p.x[k], before.x[o]) << k;
      ASSERT_EQ(p.v[k], before.v[o]) << k;
      ASSERT_EQ(p.w[k], before.w[o]) << k;
      ASSERT_EQ(p.f[k], before.f[o]) << k;
      ASSERT_EQ(p.t[k], before.t[o]) << k;
      ASSERT_EQ(p.f_ext[k], before.f_ext[o]) << k;
      ASSERT_EQ(p.r[k], before.r[o]) << k;
      ASSERT_EQ(p.m[k], before.m[o]) << k;
      ASSERT_EQ(p.inv_m[k], before.inv_m[o]) << k;
      ASSERT_EQ(p.inv_i[k], before.inv_i[o]) << k;
      ASSERT_EQ(p.mat[k], before.mat[o]) << k;
      ASSERT_EQ(p.id[k], before.id[o]) << k;
      ASSERT_EQ(p.wall_mask[k], before.wall_mask[o]) << k;
      ASSERT_EQ(p.mesh_contacts[k], before.mesh_contacts[o]) << k;
      ASSERT_TRUE(std::equal(p.wall_hist.begin() + k * 35, p.wall_hist.begin() + (k + 1) * 35,
                             before.wall_hist.begin() + o * 35)) << k;
      ASSERT_TRUE(std::equal(p.mesh_hist.begin() + k * 44, p.mesh_hist.begin() + (k + 1) * 44,
                             before.mesh_hist.begin() + o * 44)) << k;
    }
  }
}
