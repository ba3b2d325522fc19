// The neighbour list against a search of all pairs: row i holds exactly the partners j > i with
// |x_i - x_j| < r_i + r_j + skin, each once, in increasing slot order, on 1 and on 2 threads, for a
// polydisperse random cloud sorted by cell as System::sort_by_cell sorts it (the cell order of the
// process: DIBBLE_CELL_ORDER is read once).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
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
