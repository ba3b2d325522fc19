#include "drive.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dibble::mechanism {

Drive resolve_drive(const DriveInput& in, double rel_tol) {
  int given = 0;
  for (const auto* x : {&in.radius, &in.omega, &in.speed, &in.lambda})
    if (*x) {
      ++given;
      if (!(**x > 0)) throw std::invalid_argument("drive: R, omega, v and lambda must be positive");
    }
  if (given < 2)
    throw std::invalid_argument("drive: give two of radius R, omega, speed v and lambda = R omega / v (got " +
                                std::to_string(given) + ")");
  Drive d;
  // Fill the two unknowns from lambda = R omega / v, in a fixed order.
  if (in.radius && in.omega) {
    d.radius = *in.radius, d.omega = *in.omega;
    d.speed = in.speed ? *in.speed : d.radius * d.omega / *in.lambda;
  } else if (in.radius && in.speed) {
    d.radius = *in.radius, d.speed = *in.speed, d.omega = *in.lambda * d.speed / d.radius;
  } else if (in.omega && in.speed) {
    d.omega = *in.omega, d.speed = *in.speed, d.radius = *in.lambda * d.speed / d.omega;
  } else if (in.radius) {  // R and lambda only: no speed scale
    throw std::invalid_argument("drive: R and lambda fix no speed; give omega or v as well");
  } else if (in.omega) {
    throw std::invalid_argument("drive: omega and lambda leave R and v open; give one of them");
  } else {
    throw std::invalid_argument("drive: v and lambda leave R and omega open; give one of them");
  }
  d.lambda = d.radius * d.omega / d.speed;
  auto check = [&](const std::optional<double>& given_value, double derived, const char* name) {
    if (given_value && std::fabs(*given_value - derived) > rel_tol * derived) {
      std::ostringstream os;
      os << "drive: inconsistent input: " << name << " = " << *given_value << " but R omega / v gives " << derived
         << " (R = " << d.radius << " m, omega = " << d.omega << " rad/s, v = " << d.speed
         << " m/s); give only two of R, omega, v, lambda";
      throw std::invalid_argument(os.str());
    }
  };
  check(in.lambda, d.lambda, "lambda");
  check(in.speed, d.speed, "v");
  return d;
}

}  // namespace dibble::mechanism
