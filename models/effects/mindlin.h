#pragma once
// Mindlin no-slip tangential force with a Coulomb limit, as in EDEM's "Hertz-Mindlin (no slip)".
//   S_t   = 8 G* sqrt(R* delta)                     (Mindlin 1949; EDEM theory reference guide)
//   F_t   = -S_t xi - 2 sqrt(5/6) beta sqrt(S_t m*) v_t, xi = integral of v_t dt
//   |F_t| <= mu_s |F_n|: when exceeded, the spring xi is shortened so that S_t |xi| = mu_s |F_n| and
//   the force is the sliding force without damping (LIGGGHTS tangential_model_history does the same).
// The spring xi is kept in the tangent plane: each step it is projected onto the plane normal to the
// current n and rescaled to its old length (a rigid rotation of the spring with the contact).
// Energy: stored 1/2 S_t |xi|^2; dissipated c |v_t|^2 dt (sticking) or mu_s |F_n| x slip (sliding).
// (The change of S_t with the overlap is neither: it shows as the balance's small residual.)
// History: 3 slots, the spring vector xi [m]. A kernel (kernel_effect.h); registered in mindlin.cpp.
#include <cmath>

#include "../contact_lanes.h"
#include "../effect.h"
#include "damping.h"
#include "tangent_plane.h"

namespace dibble::models {

struct MindlinKernel {
  explicit MindlinKernel(const ParamValues& p)
      : beta(restitution_beta(p.at("restitution"))), mu(p.at("friction")) {}

  [[gnu::always_inline]] void apply(const ContactInput& in, ContactOutput& out, double* h) const {
    const Vec3& n = in.n;
    Vec3 xi(h[0], h[1], h[2]);
    rotate_into_plane(xi, n);  // into the current tangent plane, keeping its length
    const Vec3 vt = in.v_rel - in.v_rel.dot(n) * n;
    xi += vt * in.dt;

    const double st = 8.0 * in.g_eff * in.a;  // a = sqrt(R* delta)
    const double f_limit = mu * std::fabs(out.fn);
    const double f_spring = st * xi.norm();
    Vec3 ft;
    if (f_spring > f_limit) {  // sliding: clip the spring to the Coulomb limit
      xi *= f_limit / f_spring;
      ft = -st * xi;
      if (in.energy) out.dissipated += f_limit * (f_spring - f_limit) / st;  // Coulomb force x slip |xi_trial| - |xi|
    } else {
      const double c = restitution_damping(beta, st, in.m_eff);
      ft = -st * xi - c * vt;
      if (in.energy) {
        const double v = vt.norm();
        out.dissipated += resisted_work(c * v, v, in.m_eff, in.dt);
      }
    }
    out.ft += ft;
    if (in.energy) out.stored += 0.5 * st * xi.squaredNorm();
    h[0] = xi.x();
    h[1] = xi.y();
    h[2] = xi.z();
  }

  // The same as apply() for every lane (contact_lanes.h), energy bookkeeping off: rotate_into_plane's
  // two early exits and the stick/slip branch become selects.
  static constexpr int lane_slots = 3;  // history slots apply_lanes reads and writes
  [[gnu::always_inline]] void apply_lanes(ContactLanes& L, int o) const {
    for (int k = 0; k < L.count; ++k) {
      const double n[3] = {L.n[0][k], L.n[1][k], L.n[2][k]};
      double xi[3] = {L.h[o][k], L.h[o + 1][k], L.h[o + 2][k]};
      {  // rotate_into_plane (tangent_plane.h)
        const double c = lane_dot(xi[0], xi[1], xi[2], n[0], n[1], n[2]);
        const double l2 = lane_dot(xi[0], xi[1], xi[2], xi[0], xi[1], xi[2]), p2 = l2 - c * c;
        const double s = std::sqrt(l2 / p2);
        const bool keep = c == 0.0, zero = p2 <= 1e-12 * l2;
        for (int d = 0; d < 3; ++d) {
          const double r = zero ? 0.0 : (xi[d] - c * n[d]) * s;
          xi[d] = keep ? xi[d] : r;
        }
      }
      const double vn = lane_dot(L.v_rel[0][k], L.v_rel[1][k], L.v_rel[2][k], n[0], n[1], n[2]);
      double vt[3];
      for (int d = 0; d < 3; ++d) vt[d] = L.v_rel[d][k] - vn * n[d], xi[d] = xi[d] + vt[d] * L.dt;
      const double st = 8.0 * L.g_eff * L.a[k];
      const double f_limit = mu * std::fabs(L.fn[k]);
      const double f_spring = st * std::sqrt(lane_dot(xi[0], xi[1], xi[2], xi[0], xi[1], xi[2]));
      const bool slide = f_spring > f_limit;
      const double scale = f_limit / f_spring;
      const double c = restitution_damping(beta, st, L.m_eff[k]);
      for (int d = 0; d < 3; ++d) {
        const double xs = xi[d] * scale;
        const double ft = slide ? -st * xs : -st * xi[d] - c * vt[d];
        xi[d] = slide ? xs : xi[d];
        L.ft[d][k] += ft;
        L.h[o + d][k] = xi[d];
      }
    }
  }

  double beta, mu;
};

}  // namespace dibble::models
