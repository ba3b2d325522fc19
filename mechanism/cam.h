#pragma once
// The jaw cam: jaw opening angle as a function of the cup's phase psi, the disc angle measured
// from the cup's lowest point (psi = 0 there, positive as the disc turns on). Between the table's
// points the angle follows the 3-4-5 polynomial rise s(u) = 10u^3 - 15u^4 + 6u^5 (zero velocity
// and acceleration at every point: dwells join smoothly; Norton, "Cam Design and Manufacturing
// Handbook", 2009, ch. 3). Outside the table the first/last angle holds; the table is periodic
// in psi with period 2 pi (psi is wrapped into [-pi, pi)).
#include <vector>

namespace dibble::mechanism {

struct CamPoint {
  double psi;    // [rad]
  double angle;  // jaw opening [rad]
};

class Cam {
 public:
  Cam() = default;
  explicit Cam(std::vector<CamPoint> table);  // throws std::invalid_argument if psi does not increase
  // The seed-like default: closed until 5 deg before the lowest point, open to 25 deg by 20 deg
  // after it, held to 50 deg, closed again by 80 deg.
  static Cam standard();
  double angle(double psi) const;
  double slope(double psi) const;      // d angle / d psi
  double curvature(double psi) const;  // d^2 angle / d psi^2
  const std::vector<CamPoint>& table() const { return t_; }

 private:
  int segment(double psi, double& u, double& h) const;  // -1 outside
  std::vector<CamPoint> t_;
};

double wrap_angle(double a);  // into [-pi, pi)

}  // namespace dibble::mechanism
