// Registers the mindlin tangential effect (physics in mindlin.h).
#include "mindlin.h"

#include "../kernel_effect.h"

namespace dibble::models {
namespace {

const Registrar reg({
    "mindlin", Role::Tangential,
    "Mindlin no-slip tangential spring with restitution damping and Coulomb limit (EDEM)",
    "Mindlin 1949; Mindlin & Deresiewicz 1953; EDEM 2.x theory reference guide",
    {{"restitution", "-", 0.5, 0.01, 1.0, "coefficient of restitution of the pair"},
     {"friction", "-", 0.5, 0.0, 10.0, "coefficient of static friction mu_s"}},
    3,
    [](const ParamValues& p) { return std::make_unique<KernelEffect<MindlinKernel>>(p); },
});

}  // namespace
}  // namespace dibble::models
