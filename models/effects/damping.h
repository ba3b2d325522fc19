#pragma once
// Restitution-to-damping mapping shared by the Hertz-Mindlin effects.
#include <cmath>

namespace dibble::models {

// EDEM Hertz-Mindlin (no slip): beta = ln e / sqrt(ln^2 e + pi^2) (EDEM theory reference guide;
// Tsuji, Tanaka & Ishida 1992). beta = 0 for e = 1.
inline double restitution_beta(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return l / std::sqrt(l * l + M_PI * M_PI);
}

// Damping coefficient c = -2 sqrt(5/6) beta sqrt(S m*) of F_d = -c v (EDEM theory reference guide).
inline double restitution_damping(double beta, double stiffness, double m_eff) {
  return -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(stiffness * m_eff);
}

}  // namespace dibble::models
