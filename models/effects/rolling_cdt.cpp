// Registers the cdt rolling effect (physics in rolling_cdt.h).
#include "rolling_cdt.h"

#include "../kernel_effect.h"

namespace dibble::models {
namespace {

const Registrar reg({
    "cdt", Role::Rolling,
    "Rolling friction type A: constant directional torque mu_r R* |F_n| against relative rolling",
    "Zhou et al. 1999; Ai, Chen, Rotter & Ooi 2011 (Powder Technol. 206) model A; EDEM",
    {{"rolling_friction", "-", 0.0, 0.0, 1.0, "coefficient of rolling friction mu_r"}},
    4,  // the last torque and its product with the relative rolling then (energy bookkeeping)
    [](const ParamValues& p) { return std::make_unique<KernelEffect<CdtKernel>>(p); },
});

}  // namespace
}  // namespace dibble::models
