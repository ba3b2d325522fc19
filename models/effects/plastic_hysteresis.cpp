// Plastic (hysteretic) normal contact for a Hertz contact, Walton & Braun's (1986) idea of a
// stiffer unloading branch that leaves a permanent overlap, on Hertz's curve (as in Thornton &
// Ning 1998's unloading with a plastic offset):
//   loading (delta >= delta_max):  F = F_H(delta) = 4/3 E* sqrt(R*) delta^(3/2)   (the hertz effect)
//   unloading:  delta_0 = phi delta_max,  s = (delta - delta_0) / (delta_max - delta_0)
//               F = F_H(delta_max) max(s, 0)^(3/2)
// phi in [0, 0.5] is the plasticity ratio (0 = elastic). The unloading stiffness at delta_max is
// S_n / (1 - phi): the contact's highest frequency rises by 1/sqrt(1 - phi), which the time step
// must allow (phi <= 0.5: a factor 1.41 at most; the penetration and blade tests use a Rayleigh fraction of 0.15 for it).
// Energy: per load cycle to delta_max, 2/5 phi F_H(delta_max) delta_max is lost (the area between
// the branches), booked as the loading pushes delta_max up; stored is the unloading branch's
// integral, 2/5 F_max (delta_max - delta_0) s^(5/2).
// An extra that modifies the normal force: evaluated right after the normal effect (friction and
// rolling see the plastic force). Needs the hertz normal effect. History: 1 slot, delta_max.
#include <algorithm>
#include <cmath>

#include "../effect.h"

namespace dibble::models {
namespace {

class PlasticHysteresis final : public Effect {
 public:
  explicit PlasticHysteresis(const ParamValues& p) : phi_(p.at("plasticity_ratio")) {}
  void apply(const ContactInput& in, ContactOutput& out, double* h) const override {
    const double c = (4.0 / 3.0) * in.e_eff * std::sqrt(in.r_eff);
    auto hertz = [c](double d) { return c * d * std::sqrt(d); };
    const double d = in.delta, dmax_old = h[0];
    if (d >= dmax_old) {  // loading on the Hertz curve
      h[0] = d;
      if (in.energy) {
        out.dissipated += 0.4 * phi_ * (hertz(d) * d - hertz(dmax_old) * dmax_old);
        out.stored -= 0.4 * phi_ * hertz(d) * d;  // the hertz effect booked 2/5 F d; recoverable is (1 - phi) of it
      }
      return;
    }
    const double fmax = hertz(dmax_old), d0 = phi_ * dmax_old, span = dmax_old - d0;
    const double s = std::max(0.0, (d - d0) / span);
    const double f = fmax * s * std::sqrt(s);
    out.fn += f - hertz(d);
    out.kn += 1.5 * fmax * std::sqrt(s) / span - 2.0 * in.e_eff * std::sqrt(in.r_eff * d);
    if (in.energy) out.stored += 0.4 * fmax * span * s * s * std::sqrt(s) - 0.4 * hertz(d) * d;
  }

 private:
  double phi_;
};

const Registrar reg({
    "hysteresis", Role::Extra,
    "Plastic Hertz contact: stiffer unloading branch from delta_max leaving a permanent overlap phi delta_max",
    "Walton & Braun 1986 (J. Rheol. 30); Thornton & Ning 1998 (Powder Technol. 99)",
    {{"plasticity_ratio", "-", 0.0, 0.0, 0.5, "plasticity ratio phi: permanent overlap / largest overlap"}},
    1,
    [](const ParamValues& p) { return std::make_unique<PlasticHysteresis>(p); },
    "plasticity_ratio",
    true,
    0,  // diagnosis range: the parameter's own (0 to 0.5)
    // an aggregate yields against another and against the tool alike
    {"particle-particle", "particle-wall"},
});

}  // namespace
}  // namespace dibble::models
