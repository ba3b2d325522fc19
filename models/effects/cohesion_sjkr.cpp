// Simplified JKR cohesion (SJKR), as LIGGGHTS' "cohesion sjkr": while two surfaces touch, an
// attraction proportional to the contact area,
//   F_c = -k A,   A = 2 pi R* delta                 (LIGGGHTS gran_cohesion_sjkr; Johnson, Kendall &
//                                                   Roberts 1971 for the idea of a surface-energy term)
// with k the cohesion energy density [J/m^3]. A is the first-order (small-overlap) area of the
// contact circle, a^2 = 2 R* delta; LIGGGHTS' exact lens area of two spheres differs by O(delta/R).
// Against a wall R* = R and the same A holds. The attraction vanishes at delta = 0, so the force is
// conservative: stored energy -k pi R* delta^2, nothing dissipated.
// Acts in the extras, after friction: the Coulomb limit sees the repulsive force only (LIGGGHTS'
// tangential_reduce = on).
#include <cmath>

#include "../effect.h"

namespace dibble::models {
namespace {

class CohesionSjkr final : public Effect {
 public:
  explicit CohesionSjkr(const ParamValues& p) : k_(p.at("cohesion_energy_density")) {}
  void apply(const ContactInput& in, ContactOutput& out, double*) const override {
    out.fn -= k_ * 2.0 * M_PI * in.r_eff * in.delta;
    out.kn -= k_ * 2.0 * M_PI * in.r_eff;  // dF/d(delta): softer
    if (in.energy) out.stored -= k_ * M_PI * in.r_eff * in.delta * in.delta;
  }

 private:
  double k_;
};

const Registrar reg({
    "sjkr", Role::Extra,
    "Simplified JKR cohesion: attraction k A over the contact area A = 2 pi R* delta (soil-soil cohesion)",
    "LIGGGHTS cohesion sjkr (gran_cohesion_sjkr); Johnson, Kendall & Roberts 1971",
    {{"cohesion_energy_density", "J/m^3", 0.0, 0.0, 1.0e6, "cohesion energy density k of the pair"}},
    0,
    [](const ParamValues& p) { return std::make_unique<CohesionSjkr>(p); },
    "cohesion_energy_density",
    false,
    5.0e4,  // diagnosis range: up to a cohesion of a few particle weights per contact
    // soil-soil cohesion, and the same liquid-bridge attraction between soil and steel (LIGGGHTS
    // applies sjkr to walls as well)
    {"particle-particle", "particle-wall"},
});

}  // namespace
}  // namespace dibble::models
