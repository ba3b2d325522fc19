#pragma once
// The kinematic ratio of a rotary planter: lambda = R omega / v (R the radius of the cup hinges,
// omega the disc speed, v the forward speed; the seed: lambda = 1.068, omega = 1.57 rad/s).
// Any two of R, omega, v, lambda give the others; a third or fourth given value must agree.
#include <optional>
#include <string>

namespace dibble::mechanism {

struct Drive {
  double radius = 0;  // R [m]
  double omega = 0;   // [rad/s]
  double speed = 0;   // v [m/s]
  double lambda = 0;  // R omega / v [-]
};

struct DriveInput {
  std::optional<double> radius, omega, speed, lambda;
};

// Throws std::invalid_argument naming the values when fewer than two are given, one is not
// positive, or the given values disagree by more than rel_tol.
Drive resolve_drive(const DriveInput& in, double rel_tol = 1e-6);

}  // namespace dibble::mechanism
