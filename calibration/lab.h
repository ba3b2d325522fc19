#pragma once
// Soil laboratory relations of the seed (Zeng et al. 2021, eqs. 1-4), to turn lab measurements
// into DEM material values, plus the Coulomb fit of a direct-shear series.
#include <cmath>
#include <stdexcept>
#include <vector>

namespace dibble::calibration {

// eq. (2): G = E / (2 (1 + nu)) [Pa]
inline double shear_modulus(double youngs_modulus, double poisson) { return youngs_modulus / (2 * (1 + poisson)); }
// eq. (4), Jaky: K0 = 1 - sin(phi), phi the internal friction angle [deg]
inline double lateral_pressure_coefficient(double phi_deg) { return 1 - std::sin(phi_deg * M_PI / 180); }
// eq. (3): nu = K0 / (1 + K0)
inline double poisson_from_k0(double k0) { return k0 / (1 + k0); }

// eq. (1), tau = C + sigma tan(phi): least-squares line through (normal stress, peak shear stress).
struct CoulombFit {
  double cohesion = 0;   // C [Pa]
  double phi_deg = 0;    // internal friction angle [deg]
  double r2 = 0;
};
inline CoulombFit coulomb_fit(const std::vector<double>& sigma, const std::vector<double>& tau) {
  const size_t n = sigma.size();
  if (n < 2 || tau.size() != n) throw std::invalid_argument("Coulomb fit: needs two or more (sigma, tau) pairs");
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < n; ++i)
    sx += sigma[i], sy += tau[i], sxx += sigma[i] * sigma[i], sxy += sigma[i] * tau[i], syy += tau[i] * tau[i];
  const double d = n * sxx - sx * sx;
  if (d == 0) throw std::invalid_argument("Coulomb fit: the normal stresses must differ");
  const double slope = (n * sxy - sx * sy) / d, c = (sy - slope * sx) / n;
  CoulombFit f{c, std::atan(slope) * 180 / M_PI, 0};
  const double ss_tot = syy - sy * sy / n;
  double ss_res = 0;
  for (size_t i = 0; i < n; ++i) ss_res += std::pow(tau[i] - c - slope * sigma[i], 2);
  f.r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : 1;
  return f;
}

}  // namespace dibble::calibration
