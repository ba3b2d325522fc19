// Rolling friction type C, elastic-plastic spring-dashpot (EPSD), Ai et al. 2011 model C:
//   k_r   = 2.25 k_n mu_r^2 R*^2                    (Ai et al. 2011, eq. 13; k_n = current S_n)
//   M_k  <- M_k - k_r w_r dt,  |M_k| <= M_m = mu_r R* |F_n|   (eqs. 10-12)
//   M_d   = -C_r w_r, C_r = eta_r 2 sqrt(I_r k_r)   (eqs. 14-16), applied while |M_k| < M_m, and
//           scaled by f (the model's full-mobilisation factor) once the spring is at its limit.
// w_r is the relative angular velocity projected onto the tangent plane. The spring torque is kept
// in the tangent plane like the Mindlin spring. History: 3 slots, M_k [N m].
#include <cmath>

#include "../effect.h"
#include "damping.h"
#include "tangent_plane.h"

namespace dibble::models {
namespace {

class RollingEpsd final : public Effect {
 public:
  explicit RollingEpsd(const ParamValues& p)
      : mu_r_(p.at("rolling_friction")), eta_(p.at("rolling_damping")), f_(p.at("rolling_full_damping")) {}

  void apply(const ContactInput& in, ContactOutput& out, double* h) const override {
    const Vec3& n = in.n;
    Vec3 mk(h[0], h[1], h[2]);
    rotate_into_plane(mk, n);
    const Vec3 wr = in.w_rel - in.w_rel.dot(n) * n;
    const double kr = 2.25 * out.kn * mu_r_ * mu_r_ * in.r_eff * in.r_eff;
    mk -= kr * in.dt * wr;
    const double m_max = mu_r_ * in.r_eff * std::fabs(out.fn);
    const double m = mk.norm();
    const double cr = eta_ * 2.0 * std::sqrt(in.roll_inertia * kr);
    Vec3 md = -cr * wr;
    if (m > m_max) {
      mk *= m_max / m;
      md *= f_;
      if (in.energy && kr > 0) out.dissipated += m_max * (m - m_max) / kr;  // limit torque x plastic rotation
    }
    out.torque += mk + md;
    if (in.energy) {
      out.dissipated += resisted_work(md.norm(), wr.norm(), in.roll_inertia, in.dt);
      if (kr > 0) out.stored += 0.5 * mk.squaredNorm() / kr;
    }
    h[0] = mk.x();
    h[1] = mk.y();
    h[2] = mk.z();
  }

 private:
  double mu_r_, eta_, f_;
};

const Registrar reg({
    "epsd", Role::Rolling,
    "Rolling friction type C: elastic-plastic spring-dashpot rolling torque (Ai et al. 2011)",
    "Ai, Chen, Rotter & Ooi 2011 (Powder Technol. 206, 269-282) model C; Iwashita & Oda 1998",
    {{"rolling_friction", "-", 0.0, 0.0, 1.0, "coefficient of rolling friction mu_r"},
     {"rolling_damping", "-", 0.3, 0.0, 1.0, "rolling viscous damping ratio eta_r"},
     {"rolling_full_damping", "-", 0.0, 0.0, 1.0, "damping factor f once the rolling spring is at its limit"}},
    3,
    [](const ParamValues& p) { return std::make_unique<RollingEpsd>(p); },
});

}  // namespace
}  // namespace dibble::models
