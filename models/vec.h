#pragma once
// Shared vector type: Eigen's fixed-size 3-vector of doubles (SI units everywhere).
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace dibble {
using Vec3 = Eigen::Vector3d;
}
