#pragma once
// Restitution-to-damping mapping shared by the Hertz-Mindlin effects.
#include <algorithm>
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

// Energy a force f opposing a relative velocity v (|f| along -v) removes during one step [J].
// The force is evaluated with velocity Verlet's half-step velocity v and acts through the two
// half kicks around it, slowing the relative motion (effective mass m) by f dt/(2 m) each: the mean
// speed while it acts is |v| - f dt/(2 m), so the work is f dt (|v| - f dt / (2 m)) (0 when the
// force stops the motion within the step and more would reverse it). Without the correction the
// estimate f |v| dt is high by f dt/(2 m |v|) (2 % for an impact resolved in 50 steps).
inline double resisted_work(double f, double v, double m, double dt) {
  return f * dt * std::max(0.0, v - 0.5 * f * dt / m);
}

}  // namespace dibble::models
