#pragma once
// A bond's geometry and loads, one lane (bond) at a time, shared by the solver's staged path and a
// law's one-pass path (BondEffect::step_ends), so both run the same operations in the same order
// and give the same bits (the test BondBatch.OnePassAndStagesEqualOneByOneInEverySimdVariant holds both to step()).
//
// Geometry (as System's contacts: Eigen's operations in its order, dot (x + y) + z and so on):
//   d = x_i - x_j, dist = |d|, n = d / dist (j -> i),
//   lever arms to the bond centre, the middle of the gap or overlap (dem/bonds.h):
//     l_i = r_i - delta/2, l_j = r_j - delta/2, delta = r_i + r_j - dist,
//   relative motion at the bond centre: v_rel = v_i + w_i x (-l_i n) - (v_j + w_j x (l_j n)),
//   w_rel = w_i - w_j.
// Loads from the law's output F_n, F_t, M (Potyondy & Cundall 2004, sect. 2.3):
//   f = F_n n + F_t on i (j gets -f); T_i = (-l_i n) x F_t + M, T_j = (l_j n) x (-F_t) - M.
#include <cmath>
#include <tuple>
#include <utility>

#include "effect.h"

namespace dibble::models {

constexpr int kBondLanes = BondBatch::kMax;

// What the bond loop reads of the two particles of each bond in a batch, and what it adds to them.
struct BondEnds {
  alignas(64) double xi[3][kBondLanes], xj[3][kBondLanes], vi[3][kBondLanes], vj[3][kBondLanes];
  alignas(64) double wi[3][kBondLanes], wj[3][kBondLanes];
  alignas(64) double li[kBondLanes], lj[kBondLanes];                              // lever arms
  alignas(64) double f[3][kBondLanes], ti[3][kBondLanes], tj[3][kBondLanes];  // force on i, torques
};

// a x b on plain arrays in Eigen's order (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0): the same
// bits as Vec3::cross, without Eigen's temporaries (GCC spilled those as two 8-byte stores read back
// by one 16-byte load, a store-forwarding stall per bond).
[[gnu::always_inline]] inline void lane_cross(const double* a, const double* b, double* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

// Lever arms from the centres of i and j to the bond centre, the middle of the gap (or overlap)
// between the two surfaces: r - delta/2 with delta = r_i + r_j - dist, as for contacts.
[[gnu::always_inline]] inline std::pair<double, double> bond_lever_arms(double ri, double rj, double dist) {
  const double half_delta = 0.5 * (ri + rj - dist);
  return {ri - half_delta, rj - half_delta};
}

// Bond k's axis, distance and lever arms.
[[gnu::always_inline]] inline void bond_axis_lane(const BondEnds& e, double ri, double rj, int k, double (&n)[3],
                                                  double& dist, double& li, double& lj) {
  const double dx = e.xi[0][k] - e.xj[0][k], dy = e.xi[1][k] - e.xj[1][k], dz = e.xi[2][k] - e.xj[2][k];
  dist = std::sqrt((dx * dx + dy * dy) + dz * dz);
  n[0] = dx / dist, n[1] = dy / dist, n[2] = dz / dist;
  std::tie(li, lj) = bond_lever_arms(ri, rj, dist);
}

// Bond k's relative velocity and spin at the bond centre.
[[gnu::always_inline]] inline void bond_motion_lane(const BondEnds& e, int k, const double (&n)[3], double li,
                                                    double lj, double (&v_rel)[3], double (&w_rel)[3]) {
  double u[3], q[3], wi[3], wj[3], wu[3], wq[3];
  for (int d = 0; d < 3; ++d) {
    u[d] = -li * n[d], q[d] = lj * n[d];  // centres of i and j -> bond centre
    wi[d] = e.wi[d][k], wj[d] = e.wj[d][k];
  }
  lane_cross(wi, u, wu);
  lane_cross(wj, q, wq);
  for (int d = 0; d < 3; ++d) {
    v_rel[d] = (e.vi[d][k] + wu[d]) - (e.vj[d][k] + wq[d]);  // v_i + w_i x u - (v_j + w_j x q)
    w_rel[d] = wi[d] - wj[d];
  }
}

// Bond k's force on i and torques on i and j into e.f, e.ti, e.tj.
[[gnu::always_inline]] inline void bond_loads_lane(BondEnds& e, int k, const double (&n)[3], double li, double lj,
                                                   double fn, const double (&ft)[3], const double (&torque)[3]) {
  double u[3], q[3], mt[3], ut[3], qt[3];
  for (int d = 0; d < 3; ++d) {
    e.f[d][k] = fn * n[d] + ft[d];
    u[d] = -li * n[d], q[d] = lj * n[d];
    mt[d] = -ft[d];
  }
  lane_cross(u, ft, ut);
  lane_cross(q, mt, qt);
  for (int d = 0; d < 3; ++d) e.ti[d][k] = ut[d] + torque[d], e.tj[d][k] = qt[d] - torque[d];
}

// The staged path's two ends, each a loop over the batch in every SIMD variant: the geometry of
// every bond into b (n, dist, v_rel, w_rel) and e (li, lj), and the loads from b's outputs.
void bond_kinematics(BondBatch& b, BondEnds& e);
void bond_loads(const BondBatch& b, BondEnds& e);

}  // namespace dibble::models
