#include "system.h"

#include "bond_lanes.h"
#include "lane_transpose.h"
#include "simd_variants.h"

#include <omp.h>

#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <atomic>
#include <thread>

#include <algorithm>
#include <bit>
#include <type_traits>
#include <tuple>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <cstdio>
#include <cstdlib>

namespace dibble::dem {

System::System(SolverSettings s, models::ContactModel model) : s_(s), model_(std::move(model)) {
  if (!model_.complete()) throw std::invalid_argument("no contact law for material pair " + model_.missing_pair());
  hist_stride_ = model_.history_stride();
  has_bonds_ = model_.has_bonds();
  s_.threads = std::max(1, s_.threads);
}

void System::sort_by_cell() {
  const size_t n = p_.size();
  double rmax = 0, rmin = std::numeric_limits<double>::max();
  for (double r : p_.r) rmax = std::max(rmax, r), rmin = std::min(rmin, r);
  if (n == 0) rmax = rmin = 1e-3;
  rmax_ = rmax;
  if (s_.skin <= 0) s_.skin = 0.5 * rmin;
  grid_.setup(s_.domain_lo, s_.domain_hi, 2.0 * rmax + s_.skin, n);
  std::vector<int> cells(n);
  std::vector<uint32_t> ranks(n);
  for (size_t i = 0; i < n; ++i) cells[i] = grid_.cell_of(p_.x[i]), ranks[i] = grid_.rank[cells[i]];
  // Counting sort by the cells' rank (CellGrid::rank: x fastest, or their Morton order): slots of
  // one cell become contiguous (cache locality for the pair and bond loops). cell_start_ is
  // indexed by rank.
  cell_start_.assign(grid_.ncells() + 1, 0);
  for (uint32_t c : ranks) ++cell_start_[c + 1];
  for (int c = 0; c < grid_.ncells(); ++c) cell_start_[c + 1] += cell_start_[c];
  if (s_.sort) {
    std::vector<uint32_t> order(n), fill(cell_start_.begin(), cell_start_.end() - 1);
    for (size_t i = 0; i < n; ++i) order[fill[ranks[i]]++] = static_cast<uint32_t>(i);
    p_.permute(order, s_.threads);
    cell_of_slot_.resize(n);
    for (size_t k = 0; k < n; ++k) cell_of_slot_[k] = cells[order[k]];
  } else {
    throw std::logic_error("unsorted neighbour search is not supported");
  }
}

void System::rebuild() {
  // Remove particles that left the domain (counted in lost()).
  std::vector<uint8_t> drop(p_.size(), 0);
  size_t ndrop = 0;
  for (size_t i = 0; i < p_.size(); ++i) {
    const Vec3& x = p_.x[i];
    if ((x.array() < s_.domain_lo.array()).any() || (x.array() > s_.domain_hi.array()).any() ||
        !x.allFinite()) {
      drop[i] = 1;
      ++ndrop;
    }
  }
  if (ndrop) {
    p_.remove(drop);
    lost_ += static_cast<long>(ndrop);
  }
  const int wstride = hist_stride_ * static_cast<int>(walls_.size());
  if (p_.wall_stride != wstride) p_.set_wall_stride(wstride);
  const int mstride = meshes_.empty() ? 0 : MeshWalls::stride(hist_stride_);
  if (p_.mesh_stride != mstride) p_.set_mesh_stride(mstride);
  sort_by_cell();
  nl_.build(p_, grid_, cell_of_slot_, cell_start_, s_.skin, hist_stride_, s_.threads);
  // The bonds' new slots (they read the particles' ids, write the bond list) beside the wall
  // candidates and the force blocks (they read the positions and the neighbour list, write the
  // wall histories and the blocks): no data in common, so two threads take them side by side (the
  // bonds' re-map, 1.1 ms a rebuild on the planting run, had been serial with the other waiting).
#pragma omp parallel sections num_threads(2) if (s_.threads > 1 && bonds_.size() > 0)
  {
#pragma omp section
    bonds_.remap(p_);
#pragma omp section
    {
      x_at_build_ = p_.x;
      find_wall_candidates(true);
      make_blocks();
    }
  }
  need_rebuild_ = false;
  ++rebuilds_;
}

void System::find_wall_candidates(bool reset_far) {
  const size_t nw = walls_.size(), n = x_at_build_.size();
  wall_near_.assign(nw, {});
  wall_listed_.assign(nw, 0);
  for (size_t w = 0; w < nw; ++w) {
    const PlaneWall& wall = walls_[w];
    if (wall.velocity.dot(wall.normal) != 0.0) continue;  // its distances change: scanned in full
    wall_listed_[w] = 1;
    const double d0 = wall.normal.dot(wall.point);
    const uint32_t bit = 1u << std::min<size_t>(w, 31);
    for (size_t i = 0; i < n; ++i) {
      const double dist = std::fabs(x_at_build_[i].dot(wall.normal) - d0), reach = p_.r[i] + s_.skin;
      if (dist < reach) {
        wall_near_[w].push_back(static_cast<uint32_t>(i));
      } else if (reset_far && w < 31 && (p_.wall_mask[i] & bit)) {
        std::fill_n(p_.wall_hist.data() + i * p_.wall_stride + w * hist_stride_, hist_stride_, 0.0);
        p_.wall_mask[i] &= ~bit;
      }
    }
  }
}

void System::make_blocks() {
  const size_t n = p_.size(), nt = static_cast<size_t>(s_.threads);
  block_.assign(nt + 1, n);
  reach_.assign(nt, n);
  block_[0] = 0;
  // The work of slot i's row, roughly: 1 for its kick and drift, 1 per listed pair (a distance
  // test), 5 per touching pair (a contact law). Blocks split the sum evenly.
  std::vector<double> work(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) {
    double w = 1.0;
    for (uint32_t k = nl_.offsets[i]; k < nl_.offsets[i + 1]; ++k) w += nl_.touch[k] ? 5.0 : 1.0;
    work[i + 1] = work[i] + w;
  }
  for (size_t t = 1; t < nt; ++t) {
    const double target = work[n] * static_cast<double>(t) / static_cast<double>(nt);
    const auto it = std::lower_bound(work.begin() + block_[t - 1], work.end() - 1, target);
    block_[t] = static_cast<size_t>(it - work.begin());
  }
  for (size_t t = 0; t < nt; ++t) {
    size_t r = block_[t + 1];
    for (uint32_t k = nl_.offsets[block_[t]]; k < nl_.offsets[block_[t + 1]]; ++k)
      r = std::max<size_t>(r, nl_.partner[k] + 1);
    reach_[t] = r;
  }
  blocks_for_ = n;
}

std::pair<size_t, size_t> System::block(int tid, size_t n) const {
  if (blocks_for_ == n && block_.size() == static_cast<size_t>(s_.threads) + 1) return {block_[tid], block_[tid + 1]};
  const size_t nt = static_cast<size_t>(s_.threads);  // particles added since the build: an even split
  return {n * tid / nt, n * (tid + 1) / nt};
}

namespace detail {
// What the pair loop gathers of the two particles of each touching pair in a batch (i the lower id),
// the lever arms and the loads computed from it, as arrays (one lane per pair).
struct PairEnds {
  static constexpr int kSize = models::ContactLanes::kMax;
  alignas(32) double d[3][kSize], dist2[kSize], rs[kSize], ri[kSize], rj[kSize], mi[kSize], mj[kSize];
  alignas(32) double vi[3][kSize], vj[3][kSize], wi[3][kSize], wj[3][kSize];
  alignas(32) double li[kSize], lj[kSize];                   // lever arms r - delta/2
  alignas(32) double f[3][kSize], ti[3][kSize], tj[3][kSize];  // force on i (j gets -f), torques on i, j
};
}  // namespace detail

// Touching pairs wait in a batch and their contact law is evaluated for the whole batch in one call:
// the law's chain of square roots and divisions then overlaps from one contact to the next, and a
// law with a lane form (models/contact_lanes.h) runs the batch as vector instructions, its geometry
// and loads here too. Forces are added in the order the pairs came, so the sums are the same.
struct System::PairBatch {
  static constexpr int kSize = detail::PairEnds::kSize;
  struct Pending {
    Vec3 *Fi, *Ti, *Fj, *Tj;
  };
  const models::PairLaw* law = nullptr;
  int n = 0;
  uint32_t i[kSize], j[kSize];  // the slots (i the lower id): velocities gathered at the flush
  detail::PairEnds ends;
  models::ContactLanes lanes;
  models::ContactInput in[kSize];  // the laws without a lane form, or with the energy bookkeeping
  models::ContactOutput out[kSize];
  double* hist[kSize];
  Pending pending[kSize];
};

// Wall contacts of a law with a lane form wait in a batch too (one per thread), evaluated in one
// call and added in the order they came (System::flush(WallBatch&, ...)).
struct System::WallBatch {
  static constexpr int kSize = models::ContactLanes::kMax;
  struct Pending {
    uint32_t i, w;
    double li;  // centre to the contact point on the wall [m]
  };
  const models::PairLaw* law = nullptr;
  models::ContactLanes lanes;
  Pending pending[kSize];
  double* hist[kSize];
};

namespace {
// a x b on plain arrays, in Eigen's order (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0), so results
// equal Vec3::cross bit for bit. The contact and bond loops use it instead of Eigen's 3-vectors: GCC
// spilled those temporaries as two 8-byte stores read back by one 16-byte load, a store-forwarding
// stall per contact or bond.
[[gnu::always_inline]] inline void cross(const double* a, const double* b, double* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

// The contact geometry of every pair of the batch (Eigen's operations, in its order, as System's
// contacts always had them): normal n = d / |d| (j -> i), overlap, R*, m*, I_r, lever arms, and the
// relative motion at the contact point, v_i + w_i x (-l_i n) - (v_j + w_j x (l_j n)).
DIBBLE_LANES inline void pair_geometry_lanes(detail::PairEnds& __restrict e, models::ContactLanes& __restrict L) {
  const int nb = L.count;
  for (int k = 0; k < nb; ++k) {
    const double dist = std::sqrt(e.dist2[k]);
    L.n[0][k] = e.d[0][k] / dist, L.n[1][k] = e.d[1][k] / dist, L.n[2][k] = e.d[2][k] / dist;
    const double delta = e.rs[k] - dist;
    L.delta[k] = delta;
    const double ri = e.ri[k], rj = e.rj[k], mi = e.mi[k], mj = e.mj[k];
    L.r_eff[k] = ri * rj / e.rs[k];
    L.m_eff[k] = mi * mj / (mi + mj);
    const double Ii = 0.4 * mi * ri * ri + mi * ri * ri, Ij = 0.4 * mj * rj * rj + mj * rj * rj;
    L.roll_inertia[k] = Ii * Ij / (Ii + Ij);
    e.li[k] = ri - 0.5 * delta, e.lj[k] = rj - 0.5 * delta;
  }
  // (A second loop: as one loop GCC did not vectorise the bonds' equivalent.)
  for (int k = 0; k < nb; ++k) {
    double u[3], q[3], wi[3], wj[3], wu[3], wq[3];
    for (int d = 0; d < 3; ++d) {
      u[d] = -e.li[k] * L.n[d][k], q[d] = e.lj[k] * L.n[d][k];
      wi[d] = e.wi[d][k], wj[d] = e.wj[d][k];
    }
    cross(wi, u, wu);
    cross(wj, q, wq);
    for (int d = 0; d < 3; ++d) {
      L.v_rel[d][k] = (e.vi[d][k] + wu[d]) - (e.vj[d][k] + wq[d]);
      L.w_rel[d][k] = wi[d] - wj[d];
    }
  }
}

// Force and torques from a contact law's output (Out: ContactLanes; Ends:
// the gathered lever arms and where the loads go): f = F_n n + F_t on i (j gets -f);
// T_i = (-l_i n) x F_t + M, T_j = (l_j n) x (-F_t) - M.
template <class Out, class Ends>
DIBBLE_LANES inline void loads_lanes(const Out& __restrict b, Ends& __restrict e) {
  const int nb = b.count;
  for (int k = 0; k < nb; ++k) {
    double u[3], q[3], t[3], mt[3], ut[3], qt[3];
    for (int d = 0; d < 3; ++d) {
      e.f[d][k] = b.fn[k] * b.n[d][k] + b.ft[d][k];
      u[d] = -e.li[k] * b.n[d][k], q[d] = e.lj[k] * b.n[d][k];
      t[d] = b.ft[d][k], mt[d] = -b.ft[d][k];
    }
    cross(u, t, ut);
    cross(q, mt, qt);
    for (int d = 0; d < 3; ++d) e.ti[d][k] = ut[d] + b.torque[d][k], e.tj[d][k] = qt[d] - b.torque[d][k];
  }
}

DIBBLE_SIMD_VARIANTS(pair_geometry, (detail::PairEnds & e, models::ContactLanes& L), pair_geometry_lanes, (e, L))
DIBBLE_SIMD_VARIANTS(pair_loads, (const models::ContactLanes& L, detail::PairEnds& e), loads_lanes, (L, e))
}  // namespace

// The touching pairs of one particle's row of the list, found without a branch per pair: each
// listed pair's distance is tested and its index written to the next place, which advances only
// when the pair touches (whether a listed pair touches is close to a coin toss in a dense bed: as a
// branch it was mispredicted about every other pair). A contact that ended forgets its history here.
// The touching pairs keep the list's order, so the batches and every sum are those of before.
struct System::RowHits {
  static constexpr int kMax = 64;  // a longer row is taken in parts
  uint32_t k[kMax];
};

[[gnu::always_inline]] inline int System::row_hits(size_t i, uint32_t k0, uint32_t k1, RowHits& h) {
  const double* X = p_.x.front().data();
  const double* R = p_.r.data();
  const double xi0 = X[3 * i], xi1 = X[3 * i + 1], xi2 = X[3 * i + 2], ri = R[i];
  const uint32_t* partner = nl_.partner.data();
  uint8_t* touch = nl_.touch.data();
  int n = 0;
  for (uint32_t k = k0; k < k1; ++k) {
    const uint32_t j = partner[k];
    const double d0 = xi0 - X[3 * j], d1 = xi1 - X[3 * j + 1], d2 = xi2 - X[3 * j + 2];
    const double rs = ri + R[j];
    const double dist2 = (d0 * d0 + d1 * d1) + d2 * d2;  // Eigen's squaredNorm
    const bool hit = !(dist2 >= rs * rs);
    h.k[n] = k;
    n += hit;
    if (touch[k] && !hit) {  // the contact ended (rare): forget its history
      touch[k] = 0;
      double* hist = nl_.hist.data() + size_t(k) * hist_stride_;
      std::fill(hist, hist + hist_stride_, 0.0);
    }
  }
  return n;
}

namespace {
constexpr uint64_t kSignBit = uint64_t(1) << 63;
// a and b exchanged where mask is all ones, left where it is zero (no branch).
template <class T>
[[gnu::always_inline]] inline void swap_masked(T& a, T& b, uint64_t mask) {
  uint64_t x, y;
  if constexpr (std::is_pointer_v<T>) x = reinterpret_cast<uintptr_t>(a), y = reinterpret_cast<uintptr_t>(b);
  else x = a, y = b;
  const uint64_t t = (x ^ y) & mask;
  x ^= t, y ^= t;
  if constexpr (std::is_pointer_v<T>) a = reinterpret_cast<T>(x), b = reinterpret_cast<T>(y);
  else a = static_cast<T>(x), b = static_cast<T>(y);
}
}  // namespace

// A touching pair of the list (d = x_i - x_j, dist2 = |d|^2, rs = r_i + r_j). n points from j to i;
// lever arms r - delta/2 (contact point at the middle of the overlap). i's force and torque go to
// Fi, Ti, j's to Fj, Tj (compute_forces). The pair is always evaluated with the lower id as i:
// history slots (springs of i relative to j) then keep their meaning when a rebuild stores the pair
// under the other particle's row. The pair is gathered into the batch (PairEnds); flush computes
// its contact.
[[gnu::always_inline]] inline void System::pair_contact(size_t i, size_t j, double* d, double dist2, double rs,
                                                        double* hist, PairBatch& b, Vec3* Fi, Vec3* Ti, Vec3* Fj,
                                                        Vec3* Tj, double* E) {
  // The ends swapped when j has the lower id, without a branch: after the cell sort that is a coin
  // toss, and as a branch (GCC makes one of a select here) it was mispredicted about every other
  // pair. Masks instead: -(a - b) is (b - a) exactly, and flipping the sign bit is negation.
  const uint64_t swap = uint64_t(0) - uint64_t(p_.id[i] > p_.id[j]);  // all ones or all zeros
  swap_masked(i, j, swap), swap_masked(Fi, Fj, swap), swap_masked(Ti, Tj, swap);
  for (int c = 0; c < 3; ++c) d[c] = std::bit_cast<double>(std::bit_cast<uint64_t>(d[c]) ^ (swap & kSignBit));
  const models::PairLaw* law = model_.law(p_.mat[i], p_.mat[j]);
  if (b.n == PairBatch::kSize || (b.n > 0 && law != b.law)) flush(b, E);
  b.law = law;
  const int k = b.n++;
  // What flush will read of this pair, asked for now: its history (the first and last byte: a
  // record may straddle two lines) and both ends' velocities and spins.
  __builtin_prefetch(hist, 1);
  __builtin_prefetch(hist + std::max(hist_stride_, 1) - 1, 1);
  __builtin_prefetch(p_.v[j].data()), __builtin_prefetch(p_.w[j].data());
  __builtin_prefetch(p_.v[i].data()), __builtin_prefetch(p_.w[i].data());
  detail::PairEnds& e = b.ends;
  for (int c = 0; c < 3; ++c) e.d[c][k] = d[c];
  e.dist2[k] = dist2, e.rs[k] = rs;
  b.i[k] = static_cast<uint32_t>(i), b.j[k] = static_cast<uint32_t>(j);
  b.hist[k] = hist;
  b.pending[k] = {Fi, Ti, Fj, Tj};
}

void System::flush(PairBatch& b, double* E) {
  if (b.n == 0) return;
  models::ContactLanes& L = b.lanes;
  detail::PairEnds& e = b.ends;
  L.count = b.n;
  L.dt = s_.dt;
  // The two ends' velocities, two pairs at a time (core/lane_transpose.h), and their sizes.
  const double *V = p_.v.front().data(), *W = p_.w.front().data();
  gather3_all<4, PairBatch::kSize>(b.n, {b.i, b.j, b.i, b.j}, {V, V, W, W}, {e.vi, e.vj, e.wi, e.wj});
  for (int k = 0; k < b.n; ++k) e.ri[k] = p_.r[b.i[k]], e.rj[k] = p_.r[b.j[k]];
  for (int k = 0; k < b.n; ++k) e.mi[k] = p_.m[b.i[k]], e.mj[k] = p_.m[b.j[k]];
  pair_geometry(e, L);
  L.zero_outputs();
  if (b.law->has_lanes() && !s_.track_energy) {
    b.law->apply_lanes(L, b.hist);
  } else {  // contact by contact (the same geometry)
    for (int k = 0; k < b.n; ++k) {
      models::ContactInput& in = b.in[k];
      for (int d = 0; d < 3; ++d) in.n[d] = L.n[d][k], in.v_rel[d] = L.v_rel[d][k], in.w_rel[d] = L.w_rel[d][k];
      in.delta = L.delta[k], in.r_eff = L.r_eff[k], in.m_eff = L.m_eff[k], in.roll_inertia = L.roll_inertia[k];
      in.dt = s_.dt;
      in.energy = s_.track_energy;
      b.out[k] = models::ContactOutput{};
    }
    b.law->apply_batch(b.in, b.out, b.hist, b.n);
    for (int k = 0; k < b.n; ++k) {
      const models::ContactOutput& out = b.out[k];
      L.fn[k] = out.fn;
      for (int d = 0; d < 3; ++d) L.ft[d][k] = out.ft[d], L.torque[d][k] = out.torque[d];
      E[kEDiss] += out.dissipated;
      E[kEStored] += out.stored;
    }
  }
  pair_loads(L, e);
  int k = 0;
#if defined(__SSE2__)
  // Two pairs' loads out of the lanes at a time, each added as an (x, y) pair and z (core/lane_transpose.h).
  for (; k + 1 < b.n; k += 2) {
    __m128d f[2], ti[2], tj[2];
    double fz[2], tiz[2], tjz[2];
    lane_pairs(e.f, k, f[0], f[1], fz[0], fz[1]);
    lane_pairs(e.ti, k, ti[0], ti[1], tiz[0], tiz[1]);
    lane_pairs(e.tj, k, tj[0], tj[1], tjz[0], tjz[1]);
    for (int h = 0; h < 2; ++h) {
      const PairBatch::Pending& c = b.pending[k + h];
      const uint32_t i = b.i[k + h], j = b.j[k + h];
      add3(c.Fi[i].data(), f[h], fz[h]);
      sub3(c.Fj[j].data(), f[h], fz[h]);
      add3(c.Ti[i].data(), ti[h], tiz[h]);
      add3(c.Tj[j].data(), tj[h], tjz[h]);
    }
  }
#endif
  for (; k < b.n; ++k) {
    const PairBatch::Pending& c = b.pending[k];
    double *fi = c.Fi[b.i[k]].data(), *fj = c.Fj[b.j[k]].data(), *ti = c.Ti[b.i[k]].data(), *tj = c.Tj[b.j[k]].data();
    for (int d = 0; d < 3; ++d) {
      fi[d] += e.f[d][k];
      fj[d] -= e.f[d][k];
      ti[d] += e.ti[d][k];
      tj[d] += e.tj[d][k];
    }
  }
  b.n = 0;
}

// One particle-wall contact; the wall is rigid with infinite mass (R* = r_i, m* = m_i).
inline void System::wall_force(size_t i, size_t w, double dist, Vec3* F, Vec3* T, WallLoad* load, size_t& contacts,
                               double* E, WallBatch& wb) {
  const PlaneWall& wall = walls_[w];
  double* hist = p_.wall_hist.data() + i * p_.wall_stride + w * hist_stride_;
  const uint32_t bit = 1u << std::min<size_t>(w, 31);
  const double ri = p_.r[i];
  Vec3 n = wall.normal;
  if (wall.finite && dist > -ri && dist < ri) {
    // A plate: contact with its closest point (face, edge or corner), from either side.
    const Vec3 d = p_.x[i] - wall.closest_point(p_.x[i], time_);
    const double gap = d.norm();
    n = gap > 1e-9 * ri ? Vec3(d / gap) : (dist >= 0 ? wall.normal : Vec3(-wall.normal));
    dist = gap;
  }
  if (dist >= ri || dist <= -ri) {
    if (p_.wall_mask[i] & bit) {  // contact released: reset its history
      std::fill(hist, hist + hist_stride_, 0.0);
      if (w < 31) p_.wall_mask[i] &= ~bit;
    }
    return;
  }
  p_.wall_mask[i] |= bit;
  ++contacts;
  models::ContactInput in;
  in.n = n;
  in.delta = ri - dist;
  in.r_eff = ri;
  in.m_eff = p_.m[i];
  in.roll_inertia = 1.4 * p_.m[i] * ri * ri;
  const double li = dist;  // contact point on the wall surface
  in.v_rel = p_.v[i] + p_.w[i].cross(-li * in.n) - wall.velocity;
  in.w_rel = p_.w[i];
  in.dt = s_.dt;
  in.energy = s_.track_energy;
  const models::PairLaw* law = model_.law(p_.mat[i], wall.material);
  // With a lane form and no energy bookkeeping the contact waits in the batch (as the pairs do);
  // otherwise it is evaluated now, after the contacts before it.
  const bool lanes = law->has_lanes() && !s_.track_energy;
  models::ContactLanes& L = wb.lanes;
  if (L.count > 0 && (!lanes || L.count == WallBatch::kSize || law != wb.law)) flush(wb, F, T, load, E);
  if (lanes) {
    const int k = models::push_lane(L, in);
    wb.law = law;
    wb.pending[k] = {static_cast<uint32_t>(i), static_cast<uint32_t>(w), li};
    wb.hist[k] = hist;
    return;
  }
  models::ContactOutput out;
  law->apply(in, out, hist);
  add_wall_loads(i, w, li, in.n, out, F, T, load, E);
}

void System::flush(WallBatch& wb, Vec3* F, Vec3* T, WallLoad* load, double* E) {
  models::ContactLanes& L = wb.lanes;
  if (L.count == 0) return;
  L.dt = s_.dt;
  L.zero_outputs();
  wb.law->apply_lanes(L, wb.hist);
  for (int k = 0; k < L.count; ++k) {
    const WallBatch::Pending& c = wb.pending[k];
    add_wall_loads(c.i, c.w, c.li, Vec3(L.n[0][k], L.n[1][k], L.n[2][k]), models::lane_output(L, k), F, T, load, E);
  }
  L.count = 0;
}

// A wall contact's force and torque on particle i, its energy terms and the wall's reaction.
void System::add_wall_loads(size_t i, size_t w, double li, const Vec3& n, const models::ContactOutput& out, Vec3* F,
                            Vec3* T, WallLoad* load, double* E) const {
  const PlaneWall& wall = walls_[w];
  const Vec3 wp = wall.point_at(time_);
  const Vec3 fi = out.fn * n + out.ft;
  F[i] += fi;
  T[i] += (-li * n).cross(out.ft) + out.torque;
  E[kEDiss] += out.dissipated;
  E[kEStored] += out.stored;
  E[kEWork] += fi.dot(wall.velocity) * s_.dt;  // a translating wall's work on the particle
  const Vec3 cp = p_.x[i] - li * n;
  load[w].force -= fi;
  load[w].torque += (cp - wp).cross(-fi) - out.torque;
}

namespace {
constexpr int kB = models::BondBatch::kMax;

using models::BondEnds;

// Where a bond's j-side loads go: F, T for the thread's own slots [own, own + own_n), FS, TS (its
// spill buffers, indexed by slot too) for the others.
struct BondSinks {
  double *F, *T, *FS, *TS;
  size_t own, own_n;
  double* f(size_t j) const { return (j - own < own_n ? F : FS) + 3 * j; }
  double* t(size_t j) const { return (j - own < own_n ? T : TS) + 3 * j; }
};

// Bond k's force on i and j (-f) and torques added, in bond order: i's sums (cur, fi, ti) kept over
// its run of bonds (the bonds are sorted by i; i is one of the thread's own slots), j's added in
// place (a bond's j is never its own i, so never the slot held in registers). With SkipBroken, the
// bonds whose brk is not None add nothing.
template <bool SkipBroken>
void add_bond_loads(int nk, const uint32_t* I, const uint32_t* J, const models::BondBreak* brk, const BondEnds& e,
                    const BondSinks& out, size_t& cur, double (&fi)[3], double (&ti)[3]) {
  double *F = out.F, *T = out.T;
#if defined(__SSE2__)
  // (x, y) as one pair, z alone (core/lane_transpose.h): the same additions, two components an instruction.
  __m128d fxy = _mm_loadu_pd(fi), txy = _mm_loadu_pd(ti);
  double fz = fi[2], tz = ti[2];
  auto one = [&](int k, __m128d f, double f2, __m128d a, double a2, __m128d c, double c2) {
    if (SkipBroken && brk[k] != models::BondBreak::None) return;
    if (I[k] != cur) {
      if (cur != SIZE_MAX) store3(F + 3 * cur, fxy, fz), store3(T + 3 * cur, txy, tz);
      cur = I[k];
      load3(F + 3 * cur, fxy, fz), load3(T + 3 * cur, txy, tz);
    }
    fxy = _mm_add_pd(fxy, f), fz += f2;
    txy = _mm_add_pd(txy, a), tz += a2;
    sub3(out.f(J[k]), f, f2);
    add3(out.t(J[k]), c, c2);
  };
  int k = 0;
  for (; k + 1 < nk; k += 2) {
    __m128d f0, f1, a0, a1, c0, c1;
    double fz0, fz1, az0, az1, cz0, cz1;
    lane_pairs(e.f, k, f0, f1, fz0, fz1);
    lane_pairs(e.ti, k, a0, a1, az0, az1);
    lane_pairs(e.tj, k, c0, c1, cz0, cz1);
    one(k, f0, fz0, a0, az0, c0, cz0);
    one(k + 1, f1, fz1, a1, az1, c1, cz1);
  }
  if (k < nk)
    one(k, _mm_setr_pd(e.f[0][k], e.f[1][k]), e.f[2][k], _mm_setr_pd(e.ti[0][k], e.ti[1][k]), e.ti[2][k],
        _mm_setr_pd(e.tj[0][k], e.tj[1][k]), e.tj[2][k]);
  store3(fi, fxy, fz), store3(ti, txy, tz);
#else
  for (int k = 0; k < nk; ++k) {
    if (SkipBroken && brk[k] != models::BondBreak::None) continue;
    if (I[k] != cur) {
      if (cur != SIZE_MAX)
        for (int d = 0; d < 3; ++d) F[3 * cur + d] = fi[d], T[3 * cur + d] = ti[d];
      cur = I[k];
      for (int d = 0; d < 3; ++d) fi[d] = F[3 * cur + d], ti[d] = T[3 * cur + d];
    }
    double *fj = out.f(J[k]), *tj = out.t(J[k]);
    for (int d = 0; d < 3; ++d) {
      fi[d] += e.f[d][k], ti[d] += e.ti[d][k];
      fj[d] -= e.f[d][k], tj[d] += e.tj[d][k];
    }
  }
#endif
}

}  // namespace

// Bonds [b0, b1) (models::BondEffect), at the bond centre (bonds.h); the contact effects act
// separately. Runs of consecutive bonds of one law go to the law as one batch: gather, kinematics,
// the law's step_batch, loads, then forces and energies added in bond order, so every sum is that of
// one bond at a time, bit for bit (scalar code on arrays: see cross).
void System::bond_forces(size_t b0, size_t b1, size_t own_lo, size_t own_hi, Vec3* F, Vec3* T, Vec3* FS, Vec3* TS,
                         double* E, std::vector<uint32_t>& broke) {
  models::BondBatch batch;
  BondEnds ends;
  batch.dt = s_.dt;
  batch.energy = s_.track_energy;
  const double* X = p_.x.front().data();
  const double* V = p_.v.front().data();
  const double* W = p_.w.front().data();
  const double* R = p_.r.data();
  const BondSinks out{F->data(), T->data(), FS->data(), TS->data(), own_lo, own_hi - own_lo};
  // The bonds are sorted by si: particle i's force and torque stay in registers over its run.
  size_t cur = SIZE_MAX;
  double fi[3] = {}, ti[3] = {};
  for (size_t first = b0; first < b1;) {
    const models::PairLaw* const* laws = bonds_.law.data() + first;
    const int most = static_cast<int>(std::min<size_t>(kB, b1 - first));
    int nk = 1;
    while (nk < most && laws[nk] == laws[0]) ++nk;
    const models::PairLaw* law = laws[0];
    if (!law) {  // bonds retired since the last rebuild (BondList::retire): no loads
      first += nk;
      continue;
    }
    const uint32_t *I = bonds_.si.data() + first, *J = bonds_.sj.data() + first;
    gather3_all<6, kB>(nk, {I, J, I, J, I, J}, {X, X, V, V, W, W}, {ends.xi, ends.xj, ends.vi, ends.vj, ends.wi, ends.wj});
    // The next batch's bond states (64 bytes a bond, a stream of several MB that the hardware
    // prefetcher here did not keep ahead of with batches of 32): asked for now, used a batch later,
    // one line per bond of this batch beside its radii (as one burst of 64 prefetches it took 9 % of
    // this function's samples in the planting run, waiting on the full miss queue). Spread out, it
    // measured the same as no prefetch at all with batches of 64 here; it stays for the stream the
    // prefetcher lost with batches of 32 (docs/benchmarks.md, "Cost of bonds").
    {
      const size_t next = std::min(first + nk + kB, b1);
      const char* from = reinterpret_cast<const char*>(bonds_.state.data() + (first + nk) * bonds_.stride());
      const char* to = reinterpret_cast<const char*>(bonds_.state.data() + next * bonds_.stride());
      const char* a = from;
      for (int k = 0; k < nk; ++k, a += 64) {
        batch.ri[k] = R[I[k]], batch.rj[k] = R[J[k]];
        if (a < to) __builtin_prefetch(a, 1);
      }
      for (; a < to; a += 64) __builtin_prefetch(a, 1);
    }
    batch.count = nk;
    law->bond()->step_ends(batch, ends, bonds_.state.data() + first * bonds_.stride(), bonds_.stride());
    // Almost always no bond of the batch breaks and the energies are not kept: then the adds run
    // without a test per bond (E is left as it is: the stored energies are 0 then). Otherwise the
    // broken ones are flagged and skipped, and the energies summed in bond order.
    bool intact = !batch.energy;
    for (int k = 0; k < nk; ++k) intact &= batch.brk[k] == models::BondBreak::None;
    if (intact) {
      add_bond_loads<false>(nk, I, J, batch.brk, ends, out, cur, fi, ti);
    } else {
      for (int k = 0; k < nk; ++k) {
        if (batch.brk[k] == models::BondBreak::None) {
          E[kEStored] += batch.stored[k];
        } else {
          bonds_.breaking[first + k] = static_cast<uint8_t>(batch.brk[k]);
          broke.push_back(static_cast<uint32_t>(first + k));
          E[kEReleased] += batch.stored[k];
        }
      }
      add_bond_loads<true>(nk, I, J, batch.brk, ends, out, cur, fi, ti);
    }
    first += nk;
  }
  if (cur != SIZE_MAX)
    for (int d = 0; d < 3; ++d) out.F[3 * cur + d] = fi[d], out.T[3 * cur + d] = ti[d];
}

void System::check_bond_time_step() const {
  const auto [omega_dt, nb] = bonds_.max_omega_dt(p_, s_.dt);
  if (omega_dt <= s_.max_bond_omega_dt || s_.force_time_step) return;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "unsafe time step for the bonds formed at t = %.4g s: a particle with %d bonds has omega_max dt = "
                "%.3g > %.2g (velocity Verlet is unstable beyond 2). Set time.dt <= %.3g s, or time.force = true "
                "to run anyway",
                time_, nb, omega_dt, s_.max_bond_omega_dt, s_.dt * s_.max_bond_omega_dt / omega_dt);
  throw std::invalid_argument(buf);
}

void System::compute_forces() { forces_and_kick(0.0); }

// Spins until `count` reaches `n` (other threads of the team add to it); yields now and then, so
// threads that share a core (more threads than cores) still get on.
static void wait_for(const std::atomic<int>& count, int n) {
  for (int spins = 0; count.load(std::memory_order_acquire) < n; ++spins) {
#if defined(__x86_64__)
    _mm_pause();
#endif
    if (spins % 1024 == 1023) std::this_thread::yield();
  }
}

void System::forces_and_kick(double h) {
  if (need_rebuild_) rebuild();
  if (wall_listed_.size() != walls_.size()) find_wall_candidates(false);  // walls added since the build
  const size_t nb = bonds_.size();
  const size_t n = p_.size();
  const int nt = s_.threads;
  const size_t nw = walls_.size();
  if (static_cast<int>(tf_.size()) != nt) tf_.assign(nt, {}), tt_.assign(nt, {});
  if (static_cast<int>(bond_broke_.size()) != nt) bond_broke_.assign(nt, {});
  te_.assign(size_t(nt) * kEStride, 0.0);
  std::vector<std::vector<WallLoad>> loads(nt, std::vector<WallLoad>(nw));
  std::vector<size_t> wc(nt, 0);
  wall_n_.resize(nw);
  wall_d_.resize(nw);
  for (size_t w = 0; w < nw; ++w) wall_n_[w] = walls_[w].normal, wall_d_[w] = walls_[w].normal.dot(walls_[w].point_at(time_));
  const bool meshes = !meshes_.empty();
  if (meshes) {
    meshes_.set_energy(s_.track_energy);
    // Triangles may drift half the skin from where they were binned, particles the other half.
    if (meshes_.update(time_, 0.5 * s_.skin, grid_, s_.threads)) meshes_.bin(grid_, rmax_ + s_.skin, s_.threads);
    meshes_.near(p_, x_at_build_, s_.skin, rebuilds_, s_.threads);
    meshes_.list_placing();  // placed by the threads below
    mesh_acc_.resize(nt);
    for (auto& a : mesh_acc_) meshes_.reset(a);
  }

  if (blocks_for_ != n || block_.size() != static_cast<size_t>(nt) + 1) make_blocks();
  // Where each thread's forces go, deterministically for a thread count: a thread writes its
  // block's slots straight into p_.f / p_.t; what its pairs give partners in later blocks (j > i)
  // and its bonds give their j in other blocks (before or after its own: a bond's i is the lower
  // id, not the lower slot) goes into its spill buffer, over [lo, hi) but its own block, which the
  // owners add after a barrier, in thread order. (With bonds every thread but the first once wrote
  // all its forces into a buffer over all slots, zeroed and summed each step.)
  std::vector<size_t> lo(nt), hi(nt);  // the slots of thread t's buffer that it writes: [lo, b) and [e, hi)
  const bool spill = nt > 1;

  const int pair_way = pair_tuner_.next();
  double pair_seconds = 0;
  // The moving meshes' triangles near a particle, placed by all threads at the start and counted
  // in `placed` (a thread waits for every part just before its mesh contacts, long after: no
  // barrier that would make the faster thread wait for the slower one's pairs).
  const bool place = meshes && meshes_.placing() > 0;
  std::atomic<int> placed{0};
#pragma omp parallel num_threads(nt)
  {
    const int tid = omp_get_thread_num();
    const auto [b, e] = block(tid, n);
    const int team = omp_get_num_threads();  // (nt, unless the runtime gave fewer)
    if (place) {
      meshes_.place_listed(tid, team);
      placed.fetch_add(1, std::memory_order_release);
    }
    for (size_t i = b; i < e; ++i) p_.f[i] = p_.m[i] * s_.gravity + p_.f_ext[i], p_.t[i].setZero();
    // This thread's bonds: those whose i lies in its block (the bonds are sorted by i); and the
    // slots their partners reach.
    size_t bond_first = 0, bond_last = 0;
    uint32_t j_lo = static_cast<uint32_t>(b), j_hi = static_cast<uint32_t>(e);
    if (nb) {
      const auto* si = bonds_.si.data();
      bond_first = std::lower_bound(si, si + nb, static_cast<uint32_t>(b)) - si;
      bond_last = std::lower_bound(si + bond_first, si + nb, static_cast<uint32_t>(e)) - si;
      if (spill)
        for (size_t k = bond_first; k < bond_last; ++k)
          j_lo = std::min(j_lo, bonds_.sj[k]), j_hi = std::max(j_hi, bonds_.sj[k] + 1);
    }
    Vec3 *F = p_.f.data(), *T = p_.t.data();  // this thread's own slots
    Vec3 *FS = F, *TS = T;                       // partners in other blocks (the spill buffer)
    if (spill) {
      lo[tid] = j_lo, hi[tid] = std::max<size_t>(reach_[tid], j_hi);
      if (tf_[tid].size() != n) tf_[tid].resize(n), tt_[tid].resize(n);
      std::fill(tf_[tid].begin() + lo[tid], tf_[tid].begin() + b, Vec3::Zero());
      std::fill(tt_[tid].begin() + lo[tid], tt_[tid].begin() + b, Vec3::Zero());
      std::fill(tf_[tid].begin() + e, tf_[tid].begin() + hi[tid], Vec3::Zero());
      std::fill(tt_[tid].begin() + e, tt_[tid].begin() + hi[tid], Vec3::Zero());
      FS = tf_[tid].data(), TS = tt_[tid].data();
    }
    double* hist = nl_.hist.data();
    // Energy sums on this thread's own stack (a shared array, even padded, can put two threads'
    // sums on one cache line: written per contact, that false sharing cost 30 % at 2 threads).
    double E[kEStride] = {};
    PairBatch batch;
    // Two ways to visit the touching pairs, in the list's order both (the same bits, whichever
    // runs): a branch per listed pair (way 0), or the rows' touching pairs found first without one
    // (way 1, row_hits). The tuner times them on thread 0 (dem/loop_tuner.h).
    const double t_pairs = tid == 0 ? omp_get_wtime() : 0.0;
    auto contact = [&](size_t i, uint32_t k) {
      const uint32_t j = nl_.partner[k];
      const bool own = j < e;
      nl_.touch[k] = 1;
      const double *xi = p_.x[i].data(), *xj = p_.x[j].data();
      double d[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
      const double dist2 = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];  // Eigen's squaredNorm
      pair_contact(i, j, d, dist2, p_.r[i] + p_.r[j], hist + k * hist_stride_, batch, F, T, own ? F : FS,
                   own ? T : TS, E);
    };
    if (pair_way == 0) {
      for (size_t i = b; i < e; ++i)
        for (uint32_t k = nl_.offsets[i]; k < nl_.offsets[i + 1]; ++k) {
          const uint32_t j = nl_.partner[k];
          const double *xi = p_.x[i].data(), *xj = p_.x[j].data();
          double d[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
          const double rs = p_.r[i] + p_.r[j];
          const double dist2 = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];  // Eigen's squaredNorm
          if (dist2 >= rs * rs) {  // most listed pairs: decided without reading more of j
            if (nl_.touch[k]) {    // the contact ended: forget its history
              nl_.touch[k] = 0;
              std::fill(hist + k * hist_stride_, hist + (k + 1) * hist_stride_, 0.0);
            }
            continue;
          }
          nl_.touch[k] = 1;
          const bool own = j < e;
          pair_contact(i, j, d, dist2, rs, hist + k * hist_stride_, batch, F, T, own ? F : FS, own ? T : TS, E);
        }
    } else {
      RowHits hits;
      for (size_t i = b; i < e; ++i)
        for (uint32_t k0 = nl_.offsets[i], k1 = nl_.offsets[i + 1]; k0 < k1; k0 += RowHits::kMax) {
          const int nh = row_hits(i, k0, std::min<uint32_t>(k1, k0 + RowHits::kMax), hits);
          // (The distance again in contact(): the same operations, so the same bits; j's row is in
          // L1 now, which is cheaper than keeping it for every listed pair.)
          for (int h = 0; h < nh; ++h) contact(i, hits.k[h]);
        }
    }
    flush(batch, E);
    if (tid == 0) pair_seconds = (omp_get_wtime() - t_pairs) / double(std::max<uint32_t>(1, nl_.offsets[e] - nl_.offsets[b]));
    WallBatch wbatch;
    // This thread's wall loads and contact count as its own objects while it adds to them (the
    // threads' entries of loads and wc lie side by side in memory: written per contact, they
    // shared cache lines between the threads), moved out after the walls.
    std::vector<WallLoad> my_loads(nw);
    size_t my_wc = 0;
    for (size_t w = 0; w < nw; ++w) {
      const uint32_t bit = 1u << std::min<size_t>(w, 31);
      auto visit = [&](size_t i) {
        const double dist = p_.x[i].dot(wall_n_[w]) - wall_d_[w];
        // Far from the wall and no history to reset: nothing to do (the common case).
        if ((dist >= p_.r[i] || dist <= -p_.r[i]) && !(p_.wall_mask[i] & bit)) return;
        wall_force(i, w, dist, F, T, my_loads.data(), my_wc, E, wbatch);
      };
      // A listed wall that has since been set moving along its normal is scanned in full.
      if (wall_listed_[w] && walls_[w].velocity.dot(walls_[w].normal) == 0.0) {  // the block's part of the list
        const std::vector<uint32_t>& near = wall_near_[w];
        for (auto it = std::lower_bound(near.begin(), near.end(), b); it != near.end() && *it < e; ++it) visit(*it);
      } else {
        for (size_t i = b; i < e; ++i) visit(i);
      }
    }
    flush(wbatch, F, T, my_loads.data(), E);
    loads[tid] = std::move(my_loads), wc[tid] = my_wc;
    if (meshes) {
      if (place) wait_for(placed, team);
      for (size_t i = b; i < e; ++i) meshes_.particle(i, p_, model_, hist_stride_, s_.dt, F, T, mesh_acc_[tid]);
      meshes_.flush(mesh_acc_[tid], p_, s_.dt, F, T);
    }
    // The bonds by the block of their i, not dealt round the threads in chunks: then each thread
    // read the positions and velocities of every slot, half of them just written by the other
    // thread's drift and kick, and the bond loop waited on lines held by the other core.
    bond_broke_[tid].clear();
    if (bond_last > bond_first) bond_forces(bond_first, bond_last, b, e, F, T, FS, TS, E, bond_broke_[tid]);
    std::copy(E, E + kEStride, te_.begin() + size_t(tid) * kEStride);
    // Add the buffers that hold this block's slots, in thread order.
    if (nt > 1) {
#pragma omp barrier
      for (int t = 0; t < nt; ++t) {
        if (t == tid) continue;  // (a thread's buffer holds nothing of its own block)
        const size_t from = std::max(b, lo[t]), to = std::min(e, hi[t]);
        for (size_t i = from; i < to; ++i) p_.f[i] += tf_[t][i], p_.t[i] += tt_[t][i];
      }
    }
    if (h != 0.0)  // the block's forces are complete: velocity Verlet's second half kick
      for (size_t i = b; i < e; ++i) {
        p_.v[i] += h * p_.inv_m[i] * p_.f[i];
        p_.w[i] += h * p_.inv_i[i] * p_.t[i];
      }
  }
  pair_tuner_.record(pair_way, pair_seconds);
  // The bonds that broke, in bond order (thread t's bonds precede thread t+1's), recorded and
  // retired in place: the list is compacted at the next rebuild, not after every step with a break.
  if (nb) {
    size_t nbroke = 0;
    for (const auto& v : bond_broke_) nbroke += v.size();
    if (nbroke) {
      broke_all_.clear();
      for (const auto& v : bond_broke_) broke_all_.insert(broke_all_.end(), v.begin(), v.end());
      bonds_.retire(p_, time_, broke_all_);
    }
  }
  // New bonds start from zero force and first count the displacement after this evaluation.
  if (has_bonds_) {
    const size_t before = bonds_.formed();
    bonds_.form(p_, model_, time_, s_.dt);
    if (bonds_.formed() != static_cast<long>(before)) check_bond_time_step();
  }
  wall_loads_.assign(nw, WallLoad{});
  wall_contacts_ = 0;
  forces_valid_ = true;
  n_forced_ = n;
  if (meshes) {
    meshes_.reduce(mesh_acc_);
    wall_contacts_ += meshes_.contacts();
  }
  // Energy of this evaluation, summed in thread order (deterministic).
  energy_.stored = meshes ? meshes_.step_stored() : 0.0;
  if (meshes) energy_.boundary_work += meshes_.step_work(), energy_.dissipated += meshes_.step_dissipated();
  for (int t = 0; t < nt; ++t) {
    const double* E = te_.data() + size_t(t) * kEStride;
    energy_.dissipated += E[kEDiss];
    energy_.stored += E[kEStored];
    energy_.boundary_work += E[kEWork];
    energy_.released += E[kEReleased];
  }
  for (int t = 0; t < nt; ++t) {
    wall_contacts_ += wc[t];
    for (size_t w = 0; w < nw; ++w)
      wall_loads_[w].force += loads[t][w].force, wall_loads_[w].torque += loads[t][w].torque;
  }
}

// Velocity Verlet (kick-drift-kick) for translation and rotation of spheres
// (Allen & Tildesley 1987, sect. 3.2; the scheme LIGGGHTS' fix nve/sphere uses).
void System::step() {
  // Forces are evaluated once per step (a second evaluation would advance the contact springs
  // twice). Only the very first step needs them beforehand; particles added since the last
  // evaluation (factories append at the end) start with their weight.
  if (!forces_valid_) compute_forces();
  const size_t n = p_.size();
  for (size_t i = n_forced_; i < n; ++i) p_.f[i] = p_.m[i] * s_.gravity + p_.f_ext[i], p_.t[i].setZero();
  const double dt = s_.dt, h = 0.5 * dt;
  // Kick, drift, and whether a particle moved more than half the skin since the build (then the
  // neighbour list is rebuilt before the forces).
  const double lim2 = 0.25 * s_.skin * s_.skin;
  bool moved = need_rebuild_ || x_at_build_.size() != n;  // particles added or removed
  const bool check = !moved;
#pragma omp parallel num_threads(s_.threads) reduction(|| : moved)
  {
    const auto [b, e] = block(omp_get_thread_num(), n);
    for (size_t i = b; i < e; ++i) {
      p_.v[i] += h * p_.inv_m[i] * p_.f[i];
      p_.w[i] += h * p_.inv_i[i] * p_.t[i];
      p_.x[i] += dt * p_.v[i];
      if (check && (p_.x[i] - x_at_build_[i]).squaredNorm() > lim2) moved = true;
    }
  }
  time_ += dt;
  if (moved) need_rebuild_ = true;
  forces_and_kick(h);
  ++steps_;
}

void System::for_each_block(const std::function<void(int, size_t, size_t)>& fn) const {
  const size_t n = p_.size();
  if (s_.threads <= 1) return fn(0, 0, n);
#pragma omp parallel num_threads(s_.threads)
  {
    // (Every block is run should the runtime give fewer threads than asked.)
    for (int t = omp_get_thread_num(); t < s_.threads; t += omp_get_num_threads()) {
      const auto [b, e] = block(t, n);
      fn(t, b, e);
    }
  }
}

double System::kinetic_energy() const {
  double e = 0;
  for (size_t i = 0; i < p_.size(); ++i)
    e += 0.5 * p_.m[i] * p_.v[i].squaredNorm() + 0.5 / p_.inv_i[i] * p_.w[i].squaredNorm();
  return e;
}

double System::potential_energy() const {
  double e = 0;
  for (size_t i = 0; i < p_.size(); ++i) e -= p_.m[i] * s_.gravity.dot(p_.x[i]);
  return e;
}

double System::contact_omega_dt() const {
  const size_t n = p_.size();
  if (n == 0 || nl_.offsets.size() != n + 1) return 0;
  // Gershgorin bound of M^-1/2 K M^-1/2 over translation and rotation (6 per particle): a
  // contact's normal spring k_n = 2 E* sqrt(R* d) and tangential spring k_t = 8 G* sqrt(R* d)
  // (Mindlin) at lever arms l ~ r. The tangential springs twist the spheres: a sphere's rotational
  // frequency sqrt(k_t r^2 / (2/5 m r^2)) exceeds the translational one, so it sets the bound.
  std::vector<double> rt(n, 0.0), rr(n, 0.0);  // translational and rotational row sums
  for (size_t i = 0; i < n; ++i)
    for (uint32_t k = nl_.offsets[i]; k < nl_.offsets[i + 1]; ++k) {
      if (!nl_.touch[k]) continue;
      const size_t j = nl_.partner[k];
      const double rs = p_.r[i] + p_.r[j], d = rs - (p_.x[i] - p_.x[j]).norm();
      if (d <= 0) continue;
      const models::PairLaw* law = model_.law(p_.mat[i], p_.mat[j]);
      const double a = std::sqrt(p_.r[i] * p_.r[j] / rs * d);
      const double kn = 2 * law->e_eff() * a, kt = 8 * law->g_eff() * a;
      const double mi = p_.m[i], mj = p_.m[j], Ii = 1.0 / p_.inv_i[i], Ij = 1.0 / p_.inv_i[j];
      const double li = p_.r[i], lj = p_.r[j];
      const double kk = kn + kt;
      rt[i] += kk / mi + kk / std::sqrt(mi * mj) + kt * li / std::sqrt(mi * Ii) + kt * lj / std::sqrt(mi * Ij);
      rt[j] += kk / mj + kk / std::sqrt(mi * mj) + kt * lj / std::sqrt(mj * Ij) + kt * li / std::sqrt(mj * Ii);
      rr[i] += kt * li * li / Ii + kt * li * lj / std::sqrt(Ii * Ij) + kt * li / std::sqrt(Ii * mi) + kt * li / std::sqrt(Ii * mj);
      rr[j] += kt * lj * lj / Ij + kt * li * lj / std::sqrt(Ii * Ij) + kt * lj / std::sqrt(Ij * mj) + kt * lj / std::sqrt(Ij * mi);
    }
  double w2 = 0;
  for (size_t i = 0; i < n; ++i)
    if (p_.inv_m[i] > 0) w2 = std::max({w2, rt[i], rr[i]});
  return s_.dt * std::sqrt(w2);
}

double System::coordination_number() const {
  if (p_.size() == 0) return 0;
  return (2.0 * static_cast<double>(nl_.touching()) + static_cast<double>(wall_contacts_)) /
         static_cast<double>(p_.size());
}

}  // namespace dibble::dem
