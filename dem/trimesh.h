#pragma once
// A triangle mesh with its topology: vertices welded by position, degenerate triangles dropped,
// and for every edge and vertex the triangles that share it. The contact search needs the
// topology to give one contact per physical contact (mesh_contact.h): a closest point on a shared
// edge or vertex is a contact only when every triangle sharing that feature agrees on it.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vec.h"

namespace dibble::dem {

struct TriMesh {
  std::vector<Vec3> vertices;                  // [m]
  std::vector<std::array<uint32_t, 3>> tris;   // counter-clockwise seen from the normal side

  // Topology, filled by finalize():
  std::vector<std::array<uint32_t, 3>> tri_edges;  // global edge of (v0,v1), (v1,v2), (v2,v0)
  std::vector<std::array<uint32_t, 2>> edges;      // edge endpoints (lower vertex first)
  std::vector<uint32_t> edge_tri_start, edge_tris;   // CSR: triangles of each edge
  std::vector<uint32_t> vert_tri_start, vert_tris;   // CSR: triangles of each vertex

  size_t size() const { return tris.size(); }
  Vec3 corner(size_t t, int k) const { return vertices[tris[t][k]]; }
  Vec3 normal(size_t t) const;  // unit normal of triangle t
  double area(size_t t) const;
  void bounds(Vec3& lo, Vec3& hi) const;

  // Appends another mesh (its vertices renumbered). Call finalize() afterwards.
  void append(const TriMesh& other);
  // x -> scale * R x + shift, R from an axis-angle rotation (axis need not be unit; angle [rad]).
  void transform(double scale, const Vec3& axis, double angle, const Vec3& shift);
  // Welds vertices closer than tol (default 1e-9 x the bounding-box diagonal), drops degenerate
  // triangles (zero area after welding) and builds the topology. Returns the number dropped.
  size_t finalize(double tol = -1);
};

}  // namespace dibble::dem
