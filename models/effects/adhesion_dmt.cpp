// DMT adhesion (soil to steel): a constant attraction while the surfaces touch,
//   F_a = -2 pi w R*                                (Derjaguin, Muller & Toporov 1975: the pull-off
//                                                   force of a sphere on a flat, w = work of adhesion)
// w [J/m^2] is the work of adhesion (twice the surface energy of like surfaces). Meant for the
// soil-steel pair (soil sticking to the duckbill, the blade), it works on any pair. Conservative:
// stored energy -F_a delta, continuous at delta = 0; nothing dissipated. In the extras, after
// friction (the Coulomb limit sees the repulsive force only).
#include <cmath>

#include "../effect.h"

namespace dibble::models {
namespace {

class AdhesionDmt final : public Effect {
 public:
  explicit AdhesionDmt(const ParamValues& p) : w_(p.at("adhesion_work")) {}
  void apply(const ContactInput& in, ContactOutput& out, double*) const override {
    const double f = 2.0 * M_PI * w_ * in.r_eff;
    out.fn -= f;
    if (in.energy) out.stored -= f * in.delta;
  }

 private:
  double w_;
};

const Registrar reg({
    "dmt", Role::Extra,
    "DMT adhesion: constant attraction 2 pi w R* while touching (soil-steel adhesion)",
    "Derjaguin, Muller & Toporov 1975 (J. Colloid Interface Sci. 53)",
    {{"adhesion_work", "J/m^2", 0.0, 0.0, 2.0, "work of adhesion w of the pair"}},
    0,
    [](const ParamValues& p) { return std::make_unique<AdhesionDmt>(p); },
    "adhesion_work",
    false,
    1.0,  // diagnosis range: a pull-off of a hundred particle weights (wet clay on steel: kPa of adhesion stress)
    // soil-steel adhesion, and adhesion between the soil's own particles (fine, moist grains)
    {"particle-wall", "particle-particle"},
});

}  // namespace
}  // namespace dibble::models
