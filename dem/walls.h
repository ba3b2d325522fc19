#pragma once
// Planar walls: infinite, or a finite rectangle, fixed or translating at constant velocity.
// An infinite wall is one-sided: particles live on the side its normal points to. A finite wall is a
// thin two-sided plate (a blade): a particle touches its closest point (on a face, an edge or a
// corner), so rounding an edge is smooth and a particle behind the plate is pushed from the back.
#include <string>
#include <vector>

#include "vec.h"

namespace dibble::dem {

struct PlaneWall {
  std::string name;
  Vec3 point = Vec3::Zero();   // a point on the plane at t = 0 [m]
  Vec3 normal = Vec3::UnitZ(); // unit normal, pointing into the particles' side
  Vec3 velocity = Vec3::Zero();// translation velocity [m/s]
  int material = 0;
  bool finite = false;         // finite: a rectangle centred at `point`
  Vec3 axis_u = Vec3::UnitX(); // in-plane axis of the rectangle (made orthogonal to normal)
  double half_u = 0, half_v = 0;  // rectangle half sizes along axis_u and normal x axis_u [m]

  Vec3 point_at(double t) const { return point + velocity * t; }
  // Signed distance from the plane at time t, and whether the foot of the perpendicular lies on
  // the (finite) wall.
  bool covers(const Vec3& x, double t) const;
  // Finite wall: the point of the rectangle closest to x at time t.
  Vec3 closest_point(const Vec3& x, double t) const;
};

// Load on a wall accumulated over one step: force on the wall and torque about its point [N, N m].
struct WallLoad {
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
};

}  // namespace dibble::dem
