// Registers the hertz normal effect (physics in hertz.h).
#include "hertz.h"

#include "../kernel_effect.h"

namespace dibble::models {
namespace {

const Registrar reg({
    "hertz", Role::Normal,
    "Hertz elastic normal force with restitution-based viscous damping (EDEM Hertz-Mindlin no slip)",
    "Hertz 1882; Tsuji et al. 1992; EDEM 2.x theory reference guide",
    {{"restitution", "-", 0.5, 0.01, 1.0, "coefficient of restitution of the pair"}},
    0,
    [](const ParamValues& p) { return std::make_unique<KernelEffect<HertzKernel>>(p); },
});

}  // namespace
}  // namespace dibble::models
