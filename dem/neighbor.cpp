#include "neighbor.h"

#include <stdexcept>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>

namespace dibble::dem {

void CellGrid::setup(const Vec3& lo_, const Vec3& hi, double min_cell, size_t n_particles) {
  lo = lo_;
  h = min_cell;
  const Vec3 ext = hi - lo;
  // Cap the cell count at ~8 per particle (and 16M) so a huge domain with few particles stays cheap.
  const double cap = std::max<double>(64.0, std::min<double>(16e6, 8.0 * n_particles));
  while (true) {
    nx = std::max(1, static_cast<int>(std::ceil(ext.x() / h)));
    ny = std::max(1, static_cast<int>(std::ceil(ext.y() / h)));
    nz = std::max(1, static_cast<int>(std::ceil(ext.z() / h)));
    if (static_cast<double>(nx) * ny * nz <= cap) break;
    h *= 1.25;
  }
  rank_cells();
}

namespace {
// The bits of v spread to every third bit (v < 2^21): the Morton code's one axis.
uint64_t spread3(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

// The cell order DIBBLE_CELL_ORDER asks for: 0 x fastest (unset), -1 Morton ("morton"), T > 0
// tiles of T x T cell columns ("tiles" = 16, "tiles:T"). Anything else is refused by name.
static int cell_order_from_env() {
  const char* e = std::getenv("DIBBLE_CELL_ORDER");
  if (!e || !*e || std::string(e) == "linear") return 0;
  const std::string v(e);
  if (v == "morton") return -1;
  if (v == "tiles") return 16;
  if (v.rfind("tiles:", 0) == 0) {
    const int t = std::atoi(v.c_str() + 6);
    if (t >= 1 && t <= 4096) return t;
  }
  throw std::invalid_argument("DIBBLE_CELL_ORDER=" + v + ": allowed are linear (the default), morton, tiles, tiles:T (T in 1..4096)");
}

void CellGrid::rank_cells() {
  const size_t n = static_cast<size_t>(ncells());
  static const int order = cell_order_from_env();
  if (rank.size() == n && rank_nx_ == nx && rank_ny_ == ny) return;  // the same grid: the same order
  rank.resize(n);
  rank_nx_ = nx, rank_ny_ = ny;
  if (order == 0) {
    for (size_t c = 0; c < n; ++c) rank[c] = static_cast<uint32_t>(c);
    return;
  }
  if (order > 0) {  // tile columns one after another; inside one, z, then y, then x fastest
    const int t = order;
    uint32_t k = 0;
    for (int ty = 0; ty < ny; ty += t)
      for (int tx = 0; tx < nx; tx += t)
        for (int z = 0; z < nz; ++z)
          for (int y = ty; y < std::min(ny, ty + t); ++y)
            for (int x = tx; x < std::min(nx, tx + t); ++x) rank[(size_t(z) * ny + y) * nx + x] = k++;
    return;
  }
  std::vector<std::pair<uint64_t, uint32_t>> code(n);
  for (int z = 0, c = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x, ++c)
        code[c] = {spread3(static_cast<uint64_t>(x)) | spread3(static_cast<uint64_t>(y)) << 1 | spread3(static_cast<uint64_t>(z)) << 2,
                   static_cast<uint32_t>(c)};
  std::sort(code.begin(), code.end());  // codes are distinct: a total order
  for (size_t k = 0; k < n; ++k) rank[code[k].second] = static_cast<uint32_t>(k);
}

int CellGrid::cell_of(const Vec3& x) const {
  const int ix = std::clamp(static_cast<int>((x.x() - lo.x()) / h), 0, nx - 1);
  const int iy = std::clamp(static_cast<int>((x.y() - lo.y()) / h), 0, ny - 1);
  const int iz = std::clamp(static_cast<int>((x.z() - lo.z()) / h), 0, nz - 1);
  return (iz * ny + iy) * nx + ix;
}

namespace {
// The slot ranges [lo, hi) of cell c's neighbour cells that hold particles (its own included; at
// most 27), in the order dz, dy, dx. Slots are sorted by cell: cell cc's are
// [cell_start[rank[cc]], cell_start[rank[cc] + 1]).
int neighbour_ranges(const CellGrid& g, const std::vector<uint32_t>& cell_start, int c, uint32_t* lo, uint32_t* hi) {
  const int cx = c % g.nx, cy = (c / g.nx) % g.ny, cz = c / (g.nx * g.ny);
  int nr = 0;
  for (int z = std::max(0, cz - 1); z <= std::min(g.nz - 1, cz + 1); ++z)
    for (int y = std::max(0, cy - 1); y <= std::min(g.ny - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(g.nx - 1, cx + 1); ++x) {
        const uint32_t rk = g.rank[(z * g.ny + y) * g.nx + x];
        if (cell_start[rk + 1] > cell_start[rk]) lo[nr] = cell_start[rk], hi[nr] = cell_start[rk + 1], ++nr;
      }
  return nr;
}
}  // namespace

size_t NeighborList::touching() const {
  size_t n = 0;
  for (uint8_t t : touch) n += t;
  return n;
}

void NeighborList::build(const Particles& p, const CellGrid& g, const std::vector<int>& cell_of_slot,
                         const std::vector<uint32_t>& cell_start, double skin, int hist_stride,
                         int threads) {
  const size_t n = p.size();
  // Keep the old list (in ids) for the history carry-over (the new one is built into the storage of
  // the one before it).
  std::vector<uint32_t>& old_offsets = old_offsets_;
  std::vector<double>& old_hist = old_hist_;
  std::vector<uint8_t>& old_touch = old_touch_;
  old_offsets.swap(offsets);
  old_hist.swap(hist);
  old_touch.swap(touch);
  const bool carry = hist_stride > 0 && stride == hist_stride && !old_offsets.empty();
  int64_t max_id = 0;
  for (int64_t id : p.id) max_id = std::max(max_id, id);
  for (int64_t id : row_id_) max_id = std::max(max_id, id);
  if (carry) {
    old_row_of_id_.assign(max_id + 1, -1);
    for (size_t r = 0; r < row_id_.size(); ++r) old_row_of_id_[row_id_[r]] = static_cast<int32_t>(r);
  }
  stride = hist_stride;

  auto find_old = [&](int64_t a, int64_t b) -> int64_t {  // old entry of pair (a,b), or -1
    for (int pass = 0; pass < 2; ++pass) {
      const int64_t owner = pass ? b : a, other = pass ? a : b;
      if (owner > max_id || static_cast<size_t>(owner) >= old_row_of_id_.size()) continue;
      const int32_t row = old_row_of_id_[owner];
      if (row < 0) continue;
      for (uint32_t k = old_offsets[row]; k < old_offsets[row + 1]; ++k)
        if (partner_id_[k] == other) return old_touch[k] ? static_cast<int64_t>(k) : -1;
    }
    return -1;
  };

  const int nt = std::max(1, threads);
  auto& t_partner = t_partner_;
  auto& t_hist = t_hist_;
  auto& t_touch = t_touch_;
  t_partner.resize(nt), t_hist.resize(nt), t_touch.resize(nt);
  // Each thread's part fills [0, used) of its buffers, which keep their size from build to build:
  // no zeroing of what is written anyway (clear() and resize() each time cost a memset a build).
  t_used_.assign(nt, 0);
  std::vector<uint32_t>& count = count_;
  count.assign(n, 0);

#pragma omp parallel num_threads(nt)
  {
    const int tid = omp_get_thread_num();
    auto& mp = t_partner[tid];
    auto& mh = t_hist[tid];
    auto& mt = t_touch[tid];
    const double* X = p.x.empty() ? nullptr : p.x.front().data();
    const double* R = p.r.data();
    // The slot ranges of the cell's 27 neighbour cells (its own included), found once per cell:
    // the slots are sorted by cell, so a thread's rows walk its cells one after another.
    uint32_t lo[27], hi[27];
    int nr = 0;
    int cell = -1;
    std::vector<uint32_t> cand;  // a row's candidates, appended without a branch
    size_t used = 0;
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; ++i) {
      if (cell_of_slot[i] != cell) {
        cell = cell_of_slot[i];
        nr = neighbour_ranges(g, cell_start, cell, lo, hi);
        size_t most = 0;
        for (int r = 0; r < nr; ++r) most += hi[r] - lo[r];
        if (cand.size() < most) cand.resize(most);
      }
      const double xi = X[3 * i], yi = X[3 * i + 1], zi = X[3 * i + 2], ri = R[i];
      uint32_t* c = cand.data();
      size_t m = 0;
      // Only partners after i (j > i): about half of the 27 cells lie wholly before i.
      for (int r = 0; r < nr; ++r) {
        for (uint32_t j = std::max<uint32_t>(lo[r], static_cast<uint32_t>(i + 1)); j < hi[r]; ++j) {
          // The same operations as (p.x[i] - p.x[j]).squaredNorm() < (r_i + r_j + skin)^2.
          const double cut = ri + R[j] + skin;
          const double dx = xi - X[3 * j], dy = yi - X[3 * j + 1], dz = zi - X[3 * j + 2];
          c[m] = j;
          m += (dx * dx + dy * dy) + dz * dz < cut * cut;
        }
      }
      // Deterministic order within a row, independent of the cell visiting order.
      std::sort(c, c + m);
      count[i] = static_cast<uint32_t>(m);
      const size_t before = used;
      if (mp.size() < before + m || mt.size() < before + m || mh.size() < (before + m) * hist_stride) {
        // Grown by half at least: rare after the first builds.
        const size_t grown = std::max(before + m, mp.size() + mp.size() / 2 + 1024);
        mp.resize(grown), mt.resize(grown), mh.resize(grown * hist_stride);
      }
      used += m;
      std::copy(c, c + m, mp.data() + before);
      for (size_t k = 0; k < m; ++k) {
        const int64_t old = carry ? find_old(p.id[i], p.id[c[k]]) : -1;
        mt[before + k] = old >= 0 ? 1 : 0;
        double* h = mh.data() + (before + k) * hist_stride;
        if (old >= 0) std::copy(old_hist.data() + old * hist_stride, old_hist.data() + (old + 1) * hist_stride, h);
        else std::fill(h, h + hist_stride, 0.0);
      }
    }
    t_used_[tid] = used;
  }
  offsets.assign(n + 1, 0);
  for (size_t i = 0; i < n; ++i) offsets[i + 1] = offsets[i] + count[i];
  const size_t total = offsets[n];
  // With a quarter to spare: a bed that is still compacting grows its list build after build.
  const size_t room = total + total / 4;
  if (partner.capacity() < total) partner.reserve(room);
  if (hist.capacity() < total * hist_stride) hist.reserve(room * hist_stride);
  if (touch.capacity() < total) touch.reserve(room);
  partner.resize(total);
  hist.resize(total * hist_stride);
  touch.resize(total);
  partner_id_.resize(total);
  // The threads' parts in thread order (static schedule: thread t holds a contiguous block of
  // rows), each copied by its own thread (several MB of history a build: serially, the other
  // thread waited).
  std::vector<size_t> from(nt + 1, 0);
  for (int t = 0; t < nt; ++t) from[t + 1] = from[t] + t_used_[t];
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    const size_t m = t_used_[t];
    std::copy_n(t_partner[t].begin(), m, partner.begin() + from[t]);
    std::copy_n(t_hist[t].begin(), m * hist_stride, hist.begin() + from[t] * hist_stride);
    std::copy_n(t_touch[t].begin(), m, touch.begin() + from[t]);
    for (size_t k = from[t]; k < from[t + 1]; ++k) partner_id_[k] = p.id[partner[k]];
  }
  row_id_ = p.id;
}

}  // namespace dibble::dem
