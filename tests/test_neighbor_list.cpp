// The neighbour list against a search of all pairs: row i holds exactly the partners j > i with
// |x_i - x_j| < r_i + r_j + skin, each once, in increasing slot order, on 1 and on 2 threads, for a
// polydisperse random cloud sorted by cell as System::sort_by_cell sorts it (the cell order of the
// process: DIBBLE_CELL_ORDER is read once); and the contact histories carried from build to build.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <random>
#include <vector>

#include "neighbor.h"
#include "particles.h"

using namespace dibble;

namespace {
struct Cloud {
  dem::Particles p;
  dem::CellGrid grid;
  std::vector<int> cell_of_slot;
  std::vector<uint32_t> cell_start;
};

Cloud sorted_cloud(double skin) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vec3 lo(0, 0, 0), hi(0.03, 0.02, 0.025);
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int k = 0; k < 3000; ++k) {
    x.emplace_back(hi.x() * u(rng), hi.y() * u(rng), hi.z() * u(rng));
    r.push_back(0.0005 + 0.001 * u(rng));  // radii 0.5-1.5 mm
  }
  Cloud c;
  double rmax = 0;
  for (double ri : r) rmax = std::max(rmax, ri);
  c.grid.setup(lo, hi, 2 * rmax + skin, x.size());
  const size_t n = x.size();
  std::vector<int> cell(n);
  std::vector<uint32_t> rank(n);
  for (size_t i = 0; i < n; ++i) cell[i] = c.grid.cell_of(x[i]), rank[i] = c.grid.rank[cell[i]];
  c.cell_start.assign(c.grid.ncells() + 1, 0);
  for (uint32_t k : rank) ++c.cell_start[k + 1];
  for (int k = 0; k < c.grid.ncells(); ++k) c.cell_start[k + 1] += c.cell_start[k];
  std::vector<uint32_t> order(n), fill(c.cell_start.begin(), c.cell_start.end() - 1);
  for (size_t i = 0; i < n; ++i) order[fill[rank[i]]++] = static_cast<uint32_t>(i);
  for (uint32_t i : order) {
    c.p.add(x[i], Vec3::Zero(), r[i], 0, 1000.0);
    c.cell_of_slot.push_back(cell[i]);
  }
  return c;
}
}  // namespace

TEST(NeighborList, RowsHoldExactlyThePairsWithinTheCutOff) {
  const double skin = 0.0003;
  const char* order = std::getenv("DIBBLE_CELL_ORDER") ? std::getenv("DIBBLE_CELL_ORDER") : "x fastest";
  const Cloud c = sorted_cloud(skin);
  const size_t n = c.p.size();
  // Every pair, by brute force.
  std::vector<std::vector<uint32_t>> want(n);
  size_t total = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const double cut = c.p.r[i] + c.p.r[j] + skin;
      if ((c.p.x[i] - c.p.x[j]).squaredNorm() < cut * cut) want[i].push_back(static_cast<uint32_t>(j)), ++total;
    }
  ASSERT_GT(total, 3000u) << "a cloud with neighbours";
  for (int threads : {1, 2}) {
    dem::NeighborList nl;
    nl.build(c.p, c.grid, c.cell_of_slot, c.cell_start, skin, 0, threads);
    ASSERT_EQ(nl.offsets.size(), n + 1);
    EXPECT_EQ(nl.pairs(), total) << order << ", " << threads << " thread(s)";
    for (size_t i = 0; i < n; ++i) {
      const std::vector<uint32_t> got(nl.partner.begin() + nl.offsets[i], nl.partner.begin() + nl.offsets[i + 1]);
      ASSERT_EQ(got, want[i]) << "row " << i << ", " << order << ", " << threads << " thread(s)";
    }
  }
}

// History carry-over from build to build: a pair listed again keeps its history if it was touching
// (and starts from zero if it was not, or is new), whatever the threads' buffers held before. The
// skin shrinks and grows between builds, so a build lists fewer pairs than the buffers hold from
// the one before (their stale tail must not leak into the list) and then more (new pairs, grown
// buffers). Checked against a map of the expected history per particle-id pair.
TEST(NeighborList, HistoriesFollowTheirPairsFromBuildToBuild) {
  const Cloud c = sorted_cloud(0.0006);
  const int stride = 3;
  using Key = std::pair<int64_t, int64_t>;
  auto value = [](const Key& k, int s, int build) { return double(k.first) * 1e4 + double(k.second) + 0.1 * s + 0.01 * build; };
  for (int threads : {1, 2}) {
    dem::NeighborList nl;
    std::map<Key, int> touched_in;  // pair -> the build whose history it holds (touching then)
    int build = 0;
    for (double skin : {0.0006, 0.0003, 0.0006, 0.0001}) {
      nl.build(c.p, c.grid, c.cell_of_slot, c.cell_start, skin, stride, threads);
      ASSERT_EQ(nl.offsets.size(), c.p.size() + 1);
      ASSERT_EQ(nl.hist.size(), nl.pairs() * stride);
      ASSERT_EQ(nl.touch.size(), nl.pairs());
      std::map<Key, int> next;
      size_t carried = 0, fresh = 0;
      for (size_t i = 0; i + 1 < nl.offsets.size(); ++i)
        for (uint32_t k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k) {
          const Key key{c.p.id[i], c.p.id[nl.partner[k]]};
          const auto it = touched_in.find(key);
          if (it != touched_in.end()) {
            ++carried;
            ASSERT_EQ(nl.touch[k], 1) << "build " << build << ", " << threads << " thread(s)";
            for (int s = 0; s < stride; ++s) {
              ASSERT_EQ(nl.hist[k * stride + s], value(key, s, it->second));
            }
          } else {
            ++fresh;
            ASSERT_EQ(nl.touch[k], 0) << "build " << build << ", " << threads << " thread(s)";
            for (int s = 0; s < stride; ++s) {
              ASSERT_EQ(nl.hist[k * stride + s], 0.0);
            }
          }
          // Every other pair touches now, with a history that names this build.
          if ((key.first + key.second) % 2 == 0) {
            nl.touch[k] = 1;
            for (int s = 0; s < stride; ++s) nl.hist[k * stride + s] = value(key, s, build);
            next[key] = build;
          } else {
            nl.touch[k] = 0;
          }
        }
      if (build > 0) {
        EXPECT_GT(carried, 1000u) << "build " << build;
      }
      EXPECT_GT(fresh, 0u) << "build " << build;
      touched_in.swap(next);
      ++build;
    }
  }
}
