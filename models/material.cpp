#include "material.h"

#include <cmath>

namespace dibble::models {

Material complete_material(Material m) {
  if (m.shear_modulus > 0 && m.youngs_modulus <= 0)
    m.youngs_modulus = 2.0 * m.shear_modulus * (1.0 + m.poisson);
  else if (m.youngs_modulus > 0 && m.shear_modulus <= 0)
    m.shear_modulus = m.youngs_modulus / (2.0 * (1.0 + m.poisson));
  return m;
}

double effective_youngs(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson * a.poisson) / a.youngs_modulus +
                (1.0 - b.poisson * b.poisson) / b.youngs_modulus);
}

double effective_shear(const Material& a, const Material& b) {
  return 1.0 / ((2.0 - a.poisson) / a.shear_modulus + (2.0 - b.poisson) / b.shear_modulus);
}

double rayleigh_time(const Material& m, double radius) {
  return M_PI * radius * std::sqrt(m.density / m.shear_modulus) / (0.1631 * m.poisson + 0.8766);
}

double hertz_contact_time(double m_eff, double r_eff, double e_eff, double v) {
  return 2.868 * std::pow(m_eff * m_eff / (r_eff * e_eff * e_eff * v), 0.2);
}

double poisson_from_k0(double k0) { return k0 / (1.0 + k0); }
double k0_from_friction_angle(double phi_rad) { return 1.0 - std::sin(phi_rad); }

}  // namespace dibble::models
