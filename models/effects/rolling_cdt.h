#pragma once
// Rolling friction type A, constant directional torque (CDT), as in EDEM's rolling friction option:
//   M_r = -mu_r R* |F_n| w_r / |w_r|                (Zhou et al. 1999; Ai et al. 2011, model A)
// with w_r the relative angular velocity projected onto the tangent plane (twist about n is not
// rolling). A pure torque: i gets M_r, j gets -M_r.
// The sign function makes the torque chatter when w_r passes zero (Ai et al. 2011, section 2.1).
// We cap |M_r| at the torque that would stop the relative rolling in one step, I_r |w_r| / dt,
// so a sphere at rest stays at rest; the torque is unchanged while it rolls.
// History: 4 slots, for the energy bookkeeping only (see apply). A kernel (kernel_effect.h);
// registered in rolling_cdt.cpp.
#include <algorithm>
#include <cmath>

#include "../contact_lanes.h"
#include "../effect.h"

namespace dibble::models {

struct CdtKernel {
  explicit CdtKernel(const ParamValues& p) : mu_r(p.at("rolling_friction")) {}
  [[gnu::always_inline]] void apply(const ContactInput& in, ContactOutput& out, double* h) const {
    const Vec3 wr = in.w_rel - in.w_rel.dot(in.n) * in.n;
    // Energy: the previous step's torque M worked on the relative rolling between the half-step
    // velocities around it, -M . (w_before + w_now) / 2 dt (h[3] holds M . w_before). Taken a step
    // late because in a bed the torque reverses the rolling every step (it chatters about w = 0)
    // and no estimate from one evaluation captures that.
    if (in.energy) out.dissipated -= 0.5 * (h[3] + Vec3(h[0], h[1], h[2]).dot(wr)) * in.dt;
    const double w = wr.norm();
    Vec3 m = Vec3::Zero();
    if (w > 0.0) {
      const double m_cdt = mu_r * in.r_eff * std::fabs(out.fn);
      const double m_stop = in.roll_inertia * w / in.dt;
      m = -std::min(m_cdt, m_stop) / w * wr;
    }
    out.torque += m;
    if (in.energy) h[0] = m.x(), h[1] = m.y(), h[2] = m.z(), h[3] = m.dot(wr);
  }
  // The same as apply() for every lane (contact_lanes.h), energy bookkeeping off (its 4 history
  // slots are then left alone, as apply() does).
  static constexpr int lane_slots = 0;  // history slots apply_lanes reads and writes
  [[gnu::always_inline]] void apply_lanes(ContactLanes& L, int /*hist_offset*/) const {
    for (int k = 0; k < L.count; ++k) {
      const double n[3] = {L.n[0][k], L.n[1][k], L.n[2][k]};
      const double wn = lane_dot(L.w_rel[0][k], L.w_rel[1][k], L.w_rel[2][k], n[0], n[1], n[2]);
      double wr[3];
      for (int d = 0; d < 3; ++d) wr[d] = L.w_rel[d][k] - wn * n[d];
      const double w = std::sqrt(lane_dot(wr[0], wr[1], wr[2], wr[0], wr[1], wr[2]));
      const double m_cdt = mu_r * L.r_eff[k] * std::fabs(L.fn[k]);
      const double m_stop = L.roll_inertia[k] * w / L.dt;
      const double f = -std::min(m_cdt, m_stop) / w;
      for (int d = 0; d < 3; ++d) L.torque[d][k] += w > 0.0 ? f * wr[d] : 0.0;
    }
  }
  double mu_r;
};

}  // namespace dibble::models
