// Hertz normal force with restitution damping, as in EDEM's "Hertz-Mindlin (no slip)".
//   F_n   = 4/3 E* sqrt(R*) delta^(3/2)             (Hertz 1882; EDEM theory reference guide)
//   S_n   = 2 E* sqrt(R* delta)                     (normal stiffness dF_n/d delta)
//   F_n^d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n      (beta from restitution, see damping.h)
//   energy: stored 8/15 E* sqrt(R*) delta^(5/2) = 2/5 F_e delta; dissipated: the dashpot's work
//   (resisted_work in damping.h)
// The sum is not clipped at zero, as in EDEM and LIGGGHTS' default: a slight attraction can
// appear at the end of a damped contact.
#include <cmath>

#include "../effect.h"
#include "damping.h"

namespace dibble::models {
namespace {

class Hertz final : public Effect {
 public:
  explicit Hertz(const ParamValues& p) : beta_(restitution_beta(p.at("restitution"))) {}
  void apply(const ContactInput& in, ContactOutput& out, double*) const override {
    const double sq = std::sqrt(in.r_eff * in.delta);
    const double sn = 2.0 * in.e_eff * sq;
    const double fe = (2.0 / 3.0) * sn * in.delta;  // = 4/3 E* sqrt(R*) delta^(3/2)
    const double vn = in.v_rel.dot(in.n);
    const double c = restitution_damping(beta_, sn, in.m_eff);
    out.fn += fe - c * vn;
    out.kn += sn;
    if (in.energy) {
      out.dissipated += resisted_work(c * std::fabs(vn), std::fabs(vn), in.m_eff, in.dt);  // dashpot work
      out.stored += 0.4 * fe * in.delta;
    }      // integral of F_e d(delta) = 8/15 E* sqrt(R*) delta^(5/2)
  }

 private:
  double beta_;
};

const Registrar reg({
    "hertz", Role::Normal,
    "Hertz elastic normal force with restitution-based viscous damping (EDEM Hertz-Mindlin no slip)",
    "Hertz 1882; Tsuji et al. 1992; EDEM 2.x theory reference guide",
    {{"restitution", "-", 0.5, 0.01, 1.0, "coefficient of restitution of the pair"}},
    0,
    [](const ParamValues& p) { return std::make_unique<Hertz>(p); },
});

}  // namespace
}  // namespace dibble::models
