#pragma once
// Bulk material data and the EDEM pair-mixing rules for effective moduli.
#include <string>

namespace dibble::models {

struct Material {
  std::string name;
  double density = 0;        // [kg/m^3]
  double shear_modulus = 0;  // G [Pa]
  double youngs_modulus = 0; // E [Pa]
  double poisson = 0;        // nu [-]
};

// Completes a material given either G or E (seed eq. (2): G = E / (2 (1 + nu))).
Material complete_material(Material m);

// 1/E* = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2   (EDEM theory reference, Hertz-Mindlin)
double effective_youngs(const Material& a, const Material& b);
// 1/G* = (2 - nu_1)/G_1 + (2 - nu_2)/G_2       (EDEM theory reference, Mindlin)
double effective_shear(const Material& a, const Material& b);

// Rayleigh time step T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) (EDEM; Li, Xu & Thornton 2005).
double rayleigh_time(const Material& m, double radius);

// Hertz contact duration of an elastic impact at speed v (Johnson 1985, eq. 11.24):
// t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
double hertz_contact_time(double m_eff, double r_eff, double e_eff, double v);

// Lab-data helpers from the seed (Zeng et al. 2021): eq. (3) nu = K0/(1+K0); eq. (4) K0 = 1 - sin(phi).
double poisson_from_k0(double k0);
double k0_from_friction_angle(double phi_rad);

}  // namespace dibble::models
