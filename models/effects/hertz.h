#pragma once
// Hertz normal force with restitution damping, as in EDEM's "Hertz-Mindlin (no slip)".
//   F_n   = 4/3 E* sqrt(R*) delta^(3/2)             (Hertz 1882; EDEM theory reference guide)
//   S_n   = 2 E* sqrt(R* delta)                     (normal stiffness dF_n/d delta)
//   F_n^d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n      (beta from restitution, see damping.h)
//   energy: stored 8/15 E* sqrt(R*) delta^(5/2) = 2/5 F_e delta; dissipated: the dashpot's work
//   (resisted_work in damping.h)
// The sum is not clipped at zero, as in EDEM and LIGGGHTS' default: a slight attraction can
// appear at the end of a damped contact.
// A kernel (kernel_effect.h); registered in hertz.cpp.
#include <cmath>

#include "../contact_lanes.h"
#include "../effect.h"
#include "damping.h"

namespace dibble::models {

struct HertzKernel {
  explicit HertzKernel(const ParamValues& p) : beta(restitution_beta(p.at("restitution"))) {}
  [[gnu::always_inline]] void apply(const ContactInput& in, ContactOutput& out, double*) const {
    const double sn = 2.0 * in.e_eff * in.a;        // a = sqrt(R* delta)
    const double fe = (2.0 / 3.0) * sn * in.delta;  // = 4/3 E* sqrt(R*) delta^(3/2)
    const double vn = in.v_rel.dot(in.n);
    const double c = restitution_damping(beta, sn, in.m_eff);
    out.fn += fe - c * vn;
    out.kn += sn;
    if (in.energy) {
      out.dissipated += resisted_work(c * std::fabs(vn), std::fabs(vn), in.m_eff, in.dt);  // dashpot work
      out.stored += 0.4 * fe * in.delta;  // integral of F_e d(delta) = 8/15 E* sqrt(R*) delta^(5/2)
    }
  }
  // The same as apply() for every lane (contact_lanes.h), energy bookkeeping off.
  static constexpr int lane_slots = 0;  // history slots apply_lanes reads and writes
  [[gnu::always_inline]] void apply_lanes(ContactLanes& L, int /*hist_offset*/) const {
    for (int k = 0; k < L.count; ++k) {
      const double sn = 2.0 * L.e_eff * L.a[k];
      const double fe = (2.0 / 3.0) * sn * L.delta[k];
      const double vn = lane_dot(L.v_rel[0][k], L.v_rel[1][k], L.v_rel[2][k], L.n[0][k], L.n[1][k], L.n[2][k]);
      const double c = restitution_damping(beta, sn, L.m_eff[k]);
      L.fn[k] += fe - c * vn;
      L.kn[k] += sn;
    }
  }
  double beta;
};

}  // namespace dibble::models
