#include "trimesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

namespace dibble::dem {

Vec3 TriMesh::normal(size_t t) const {
  return (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0)).normalized();
}

double TriMesh::area(size_t t) const {
  return 0.5 * (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0)).norm();
}

void TriMesh::bounds(Vec3& lo, Vec3& hi) const {
  lo = Vec3::Constant(std::numeric_limits<double>::max());
  hi = -lo;
  for (const Vec3& v : vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  if (vertices.empty()) lo = hi = Vec3::Zero();
}

void TriMesh::append(const TriMesh& o) {
  const auto base = static_cast<uint32_t>(vertices.size());
  vertices.insert(vertices.end(), o.vertices.begin(), o.vertices.end());
  for (auto t : o.tris) tris.push_back({t[0] + base, t[1] + base, t[2] + base});
}

void TriMesh::transform(double scale, const Vec3& axis, double angle, const Vec3& shift) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (axis.norm() > 0 && angle != 0) R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  for (Vec3& v : vertices) v = scale * (R * v) + shift;
}

// CSR of the triangles touching each item (edge or vertex), triangles in increasing order.
static void build_csr(size_t nitems, const std::vector<std::pair<uint32_t, uint32_t>>& item_tri,
                      std::vector<uint32_t>& start, std::vector<uint32_t>& list) {
  start.assign(nitems + 1, 0);
  for (auto [item, t] : item_tri) ++start[item + 1];
  for (size_t k = 0; k < nitems; ++k) start[k + 1] += start[k];
  list.resize(item_tri.size());
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (auto [item, t] : item_tri) list[fill[item]++] = t;  // item_tri is sorted by triangle
}

size_t TriMesh::finalize(double tol) {
  Vec3 lo, hi;
  bounds(lo, hi);
  if (tol < 0) tol = 1e-9 * std::max((hi - lo).norm(), 1e-30);
  // Weld: vertices in the same tol-sized cell, or a neighbouring one, within tol are one vertex.
  std::vector<uint32_t> remap(vertices.size());
  std::vector<Vec3> welded;
  std::map<std::array<int64_t, 3>, std::vector<uint32_t>> cells;
  auto key = [&](const Vec3& v) {
    return std::array<int64_t, 3>{std::llround((v.x() - lo.x()) / tol), std::llround((v.y() - lo.y()) / tol),
                                  std::llround((v.z() - lo.z()) / tol)};
  };
  for (size_t i = 0; i < vertices.size(); ++i) {
    const auto k = key(vertices[i]);
    long found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          auto it = cells.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == cells.end()) continue;
          for (uint32_t w : it->second)
            if ((welded[w] - vertices[i]).norm() <= tol) {
              found = w;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<long>(welded.size());
      welded.push_back(vertices[i]);
      cells[k].push_back(static_cast<uint32_t>(found));
    }
    remap[i] = static_cast<uint32_t>(found);
  }
  vertices.swap(welded);
  // Drop degenerate triangles: repeated vertices or (near-)zero area relative to the edge lengths.
  std::vector<std::array<uint32_t, 3>> kept;
  size_t dropped = 0;
  for (auto t : tris) {
    for (auto& v : t) v = remap[v];
    const Vec3 a = vertices[t[0]], b = vertices[t[1]], c = vertices[t[2]];
    const double l2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    const double twice_area = (b - a).cross(c - a).norm();
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(twice_area > 1e-12 * l2)) {
      ++dropped;
      continue;
    }
    kept.push_back(t);
  }
  tris.swap(kept);
  // Edges: one global index per vertex pair.
  std::unordered_map<uint64_t, uint32_t> edge_of;
  edges.clear();
  tri_edges.resize(tris.size());
  std::vector<std::pair<uint32_t, uint32_t>> edge_tri, vert_tri;
  for (uint32_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = tris[t][k], b = tris[t][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      const uint64_t key64 = (uint64_t(a) << 32) | b;
      auto [it, fresh] = edge_of.emplace(key64, static_cast<uint32_t>(edges.size()));
      if (fresh) edges.push_back({a, b});
      tri_edges[t][k] = it->second;
      edge_tri.push_back({it->second, t});
      vert_tri.push_back({tris[t][k], t});
    }
  build_csr(edges.size(), edge_tri, edge_tri_start, edge_tris);
  build_csr(vertices.size(), vert_tri, vert_tri_start, vert_tris);
  return dropped;
}

}  // namespace dibble::dem
