#pragma once
// Closest point of a triangle to a point, and which feature of the triangle holds it: the face
// interior, one of the three edges or one of the three corners (the Voronoi regions of
// Ericson, "Real-Time Collision Detection", 2005, sect. 5.1.5). Points within a relative
// tolerance of an edge or corner are snapped to it, so two triangles sharing an edge classify a
// point on that edge the same way despite round-off (mesh_contact.h relies on this).
#include <algorithm>

#include "vec.h"

namespace dibble::dem {

enum class TriFeature : uint8_t { Face, Edge, Vertex };

struct TriClosest {
  Vec3 q;              // closest point
  double dist2;        // squared distance
  TriFeature feature;
  int index;           // Edge: local edge k = (v_k, v_{k+1}); Vertex: local corner k
};

inline TriClosest closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  constexpr double tol = 1e-10;
  // Barycentric coordinates of the projection of p onto the plane.
  const Vec3 e0 = b - a, e1 = c - a, d = p - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = d.dot(e0), d21 = d.dot(e1);
  const double den = d00 * d11 - d01 * d01;
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den, u = 1.0 - v - w;
  if (u > tol && v > tol && w > tol) {
    const Vec3 q = u * a + v * b + w * c;
    return {q, (p - q).squaredNorm(), TriFeature::Face, 0};
  }
  // Outside (or on the rim): the closest point of the three edges.
  const Vec3* P[3] = {&a, &b, &c};
  TriClosest best{Vec3::Zero(), 1e300, TriFeature::Edge, 0};
  for (int k = 0; k < 3; ++k) {
    const Vec3& s0 = *P[k];
    const Vec3 seg = *P[(k + 1) % 3] - s0;
    const double s = std::clamp((p - s0).dot(seg) / seg.squaredNorm(), 0.0, 1.0);
    const Vec3 q = s0 + s * seg;
    const double d2 = (p - q).squaredNorm();
    if (d2 < best.dist2) {
      if (s <= tol) best = {s0, (p - s0).squaredNorm(), TriFeature::Vertex, k};
      else if (s >= 1.0 - tol) best = {*P[(k + 1) % 3], (p - *P[(k + 1) % 3]).squaredNorm(), TriFeature::Vertex, (k + 1) % 3};
      else best = {q, d2, TriFeature::Edge, k};
    }
  }
  return best;
}

}  // namespace dibble::dem
