#pragma once
// Mass, centre of mass and inertia of a body from its triangles: a closed surface is a solid of
// the given density (signed tetrahedra from the origin, divergence theorem; Eberly, "Polyhedral
// Mass Properties", 2002), an open one a shell of the given thickness (thin-lamina triangles).
// Second moment of a triangle (a, b, c) of area A: int x x^T dA = A/12 (a a^T + b b^T + c c^T + s s^T),
// s = a + b + c; of a tetrahedron (0, a, b, c) of signed volume V: V/20 (a a^T + b b^T + c c^T + s s^T).
#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace dibble::mechanism {

using Vec3 = Eigen::Vector3d;

struct MassProps {
  double mass = 0;                                   // [kg]
  Vec3 com = Vec3::Zero();                           // [m], in the body frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero(); // about the COM, body axes [kg m^2]
};

using Triangle = std::array<Vec3, 3>;

// thickness > 0: a shell; thickness = 0: a solid (the surface must be closed and outward-facing,
// else the volume comes out non-positive and std::invalid_argument is thrown).
MassProps mass_properties(const std::vector<Triangle>& tris, double density, double thickness);

}  // namespace dibble::mechanism
