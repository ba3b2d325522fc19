#include "bond_lanes.h"

#include "simd_variants.h"

namespace dibble::models {
namespace {

// (Two loops: as one, GCC did not vectorise the geometry.)
DIBBLE_LANES inline void kinematics_lanes(BondBatch& __restrict b, BondEnds& __restrict e) {
  const int nb = b.count;
  for (int k = 0; k < nb; ++k) {
    double n[3];
    bond_axis_lane(e, b.ri[k], b.rj[k], k, n, b.dist[k], e.li[k], e.lj[k]);
    for (int d = 0; d < 3; ++d) b.n[d][k] = n[d];
  }
  for (int k = 0; k < nb; ++k) {
    const double n[3] = {b.n[0][k], b.n[1][k], b.n[2][k]};
    double v[3], w[3];
    bond_motion_lane(e, k, n, e.li[k], e.lj[k], v, w);
    for (int d = 0; d < 3; ++d) b.v_rel[d][k] = v[d], b.w_rel[d][k] = w[d];
  }
}

DIBBLE_LANES inline void loads_lanes(const BondBatch& __restrict b, BondEnds& __restrict e) {
  const int nb = b.count;
  for (int k = 0; k < nb; ++k) {
    const double n[3] = {b.n[0][k], b.n[1][k], b.n[2][k]};
    const double ft[3] = {b.ft[0][k], b.ft[1][k], b.ft[2][k]};
    const double m[3] = {b.torque[0][k], b.torque[1][k], b.torque[2][k]};
    bond_loads_lane(e, k, n, e.li[k], e.lj[k], b.fn[k], ft, m);
  }
}

}  // namespace

DIBBLE_SIMD_VARIANTS(bond_kinematics, (BondBatch & b, BondEnds& e), kinematics_lanes, (b, e))
DIBBLE_SIMD_VARIANTS(bond_loads, (const BondBatch& b, BondEnds& e), loads_lanes, (b, e))

// The staged path: the solver's geometry, the law's batch, the loads.
void BondEffect::step_ends(BondBatch& b, BondEnds& e, double* state, int stride) const {
  bond_kinematics(b, e);
  step_batch(b, state, stride);
  bond_loads(b, e);
}

}  // namespace dibble::models
