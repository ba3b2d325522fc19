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
  double mu_r;
};

}  // namespace dibble::models
