#pragma once
// Linked-cell neighbour search with a Verlet skin, and the per-pair contact history.
// The list is a half list in CSR form: row i holds partners j > i with |x_i - x_j| < r_i + r_j + skin.
// History slots live beside each pair entry; on every rebuild they are carried over by the pair's
// stable ids, so contact springs survive rebuilds and the spatial re-sorting of slots.
#include <cstdint>
#include <string>
#include <vector>

#include "particles.h"

namespace dibble::dem {

class StateArchive;

struct CellGrid {
  Vec3 lo = Vec3::Zero();
  double h = 1;      // cell edge [m]
  int nx = 1, ny = 1, nz = 1;
  void setup(const Vec3& lo, const Vec3& hi, double min_cell, size_t n_particles);
  int cell_of(const Vec3& x) const;
  int ncells() const { return nx * ny * nz; }
  // rank[c]: cell c's place in the order particles are stored in: x fastest, then y, then z (the
  // cell index itself). DIBBLE_CELL_ORDER=morton in the environment stores them along the Morton
  // (Z-order) curve of the cells' (x, y, z) indices instead, so that a cell's neighbours above and
  // below lie near it in memory too (x fastest puts them nx * ny cells away). Measured on the
  // scaling bed (docs/benchmarks.md): Morton is 0.71x as fast at 1e5 particles: x fastest walks
  // its partners' cells as 9 forward streams, which the hardware prefetcher follows, and their
  // window (3 cell layers) still fits the cache; hence the default. DIBBLE_CELL_ORDER=tiles:T
  // stores tile columns of T x T cells one after another (z, then y, then x fastest inside one), so
  // that the window is 3 T^2 cells at any bed size: slower too (0.68x at T = 32, 0.94x at 64 with
  // 1.1e6 particles; 0.85-1.0x at 1e5), as partners across a tile's border lie a column away.
  std::vector<uint32_t> rank;
  void save(StateArchive& a, const std::string& key) const;  // checkpoint.cpp
  void load(const StateArchive& a, const std::string& key);

 private:
  int rank_nx_ = 0, rank_ny_ = 0;  // the grid the ranks were made for
  void rank_cells();
};

class NeighborList {
 public:
  // Sorts nothing; assumes `cell_start` (indexed by the grid's rank) describes particles grouped by cell (as after
  // System::sort_by_cell). Carries the history of touching pairs over from the previous list.
  void build(const Particles& p, const CellGrid& grid, const std::vector<int>& cell_of_slot,
             const std::vector<uint32_t>& cell_start, double skin, int hist_stride, int threads);

  std::vector<uint32_t> offsets;   // row i: entries [offsets[i], offsets[i+1])
  std::vector<uint32_t> partner;   // partner slot
  std::vector<double> hist;        // hist_stride doubles per entry
  std::vector<uint8_t> touch;      // 1 while the pair is in contact
  int stride = 0;

  size_t pairs() const { return partner.size(); }
  size_t touching() const;
  void save(StateArchive& a, const std::string& key) const;  // checkpoint.cpp
  void load(const StateArchive& a, const std::string& key);

 private:
  // Previous list, expressed in stable ids, for carrying history over.
  std::vector<int64_t> row_id_, partner_id_;
  std::vector<int32_t> old_row_of_id_;
  // Buffers kept from build to build (their capacity, not their contents): the previous list's
  // arrays and each thread's rows.
  std::vector<uint32_t> old_offsets_, count_;
  std::vector<double> old_hist_;
  std::vector<uint8_t> old_touch_;
  std::vector<std::vector<uint32_t>> t_partner_;
  std::vector<std::vector<double>> t_hist_;
  std::vector<std::vector<uint8_t>> t_touch_;
  std::vector<size_t> t_used_;  // the entries of each thread's part
};

}  // namespace dibble::dem
