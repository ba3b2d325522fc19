#include "walls.h"

#include <algorithm>
#include <cmath>

namespace dibble::dem {

bool PlaneWall::covers(const Vec3& x, double t) const {
  if (!finite) return true;
  const Vec3 d = x - point_at(t);
  const Vec3 u = (axis_u - axis_u.dot(normal) * normal).normalized();
  const Vec3 v = normal.cross(u);
  return std::fabs(d.dot(u)) <= half_u && std::fabs(d.dot(v)) <= half_v;
}

Vec3 PlaneWall::closest_point(const Vec3& x, double t) const {
  const Vec3 c = point_at(t);
  const Vec3 d = x - c;
  const Vec3 u = (axis_u - axis_u.dot(normal) * normal).normalized();
  const Vec3 v = normal.cross(u);
  return c + std::clamp(d.dot(u), -half_u, half_u) * u + std::clamp(d.dot(v), -half_v, half_v) * v;
}

}  // namespace dibble::dem
