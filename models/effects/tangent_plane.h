#pragma once
// Keeping a contact's or bond's tangential vectors (springs, shear force, moments) in the plane
// normal to the current contact normal, shared by mindlin, epsd and the parallel bond.
#include <cmath>

#include "../vec.h"

namespace dibble::models {

// Projects v onto the plane normal to the unit vector n and restores its length: a rigid rotation of
// v with the contact frame (as LIGGGHTS' tangential history and Potyondy & Cundall's bond do).
// The length factor is sqrt(|v|^2 / (|v|^2 - c^2)), c = v.n. A vector along n has no tangential part:
// it becomes zero.
// (A Taylor series in c^2/|v|^2, tried to save the square root, made one contact of the history
// carry-over test (tests/test_solver.cpp) differ by 45 % after a forced rebuild: round-off landing on
// the other side of a stick/slip switch, which Mindlin and EPSD both have. Kept exact.)
inline void rotate_into_plane(Vec3& v, const Vec3& n) {
  const double c = v.dot(n);
  if (c == 0.0) return;
  const double l2 = v.squaredNorm(), p2 = l2 - c * c;  // |v|^2 before and after the projection
  if (p2 <= 1e-12 * l2) {
    v.setZero();
    return;
  }
  v -= c * n;
  v *= std::sqrt(l2 / p2);
}

}  // namespace dibble::models
