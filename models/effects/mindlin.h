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

  double beta, mu;
};

}  // namespace dibble::models
