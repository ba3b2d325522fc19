#include "mass_properties.h"

#include <stdexcept>

namespace dibble::mechanism {

MassProps mass_properties(const std::vector<Triangle>& tris, double density, double thickness) {
  double amount = 0;  // area (shell) or volume (solid)
  Vec3 first = Vec3::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // int x x^T
  for (const Triangle& t : tris) {
    const Vec3 s = t[0] + t[1] + t[2];
    Eigen::Matrix3d outer = s * s.transpose();
    for (const Vec3& v : t) outer += v * v.transpose();
    double w;
    if (thickness > 0) {
      w = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).norm();
      first += w * s / 3.0;
      second += w / 12.0 * outer;
    } else {
      w = t[0].dot(t[1].cross(t[2])) / 6.0;
      first += w * s / 4.0;
      second += w / 20.0 * outer;
    }
    amount += w;
  }
  if (!(amount > 0))
    throw std::invalid_argument(thickness > 0 ? "mass properties: the mesh has no area"
                                              : "mass properties: the mesh encloses no volume (not closed, or "
                                                "inward-facing); give a shell thickness instead");
  const double rho = thickness > 0 ? density * thickness : density;
  MassProps m;
  m.mass = rho * amount;
  m.com = first / amount;
  // Inertia about the origin I = tr(C) 1 - C, shifted to the COM (parallel axis theorem).
  const Eigen::Matrix3d C = rho * second - m.mass * m.com * m.com.transpose();
  m.inertia = C.trace() * Eigen::Matrix3d::Identity() - C;
  return m;
}

}  // namespace dibble::mechanism
