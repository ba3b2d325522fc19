#pragma once
// Keeping a contact's or bond's tangential vectors (springs, shear force, moments) in the plane
// normal to the current contact normal, shared by mindlin, epsd and the parallel bond.
#include <cmath>

#include "../vec.h"

namespace dibble::models {

// Projects v onto the plane normal to the unit vector n and restores its length: a rigid rotation of
// v with the contact frame (as LIGGGHTS' tangential history and Potyondy & Cundall's bond do).
// The length factor is sqrt(|v|^2 / (|v|^2 - c^2)) = 1/sqrt(1 - x), c = v.n, x = c^2/|v|^2. A vector
// along n (x = 1) has no tangential part: it becomes zero.
// (A Taylor series for small x, tried to save the square root, made one contact of the history
// carry-over test (tests/test_solver.cpp) differ by 45 % after a forced rebuild: round-off landing on
// the other side of a stick/slip switch, which Mindlin and EPSD both have. Kept exact.)
inline void rotate_into_plane(Vec3& v, const Vec3& n) {
  const double c = v.dot(n);
  if (c == 0.0) return;
  const double x = c * c / v.squaredNorm();
  if (x >= 1.0 - 1e-12) {
    v.setZero();
    return;
  }
  v -= c * n;
  v *= 1.0 / std::sqrt(1.0 - x);
}

}  // namespace dibble::models
