#include "surface_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dibble::dem {

SurfaceMap SurfaceMap::of(const Particles& p, const Vec3& lo, const Vec3& hi, double column, bool skip_on_meshes) {
  SurfaceMap m;
  m.lo = lo, m.h = column;
  m.nx = std::max(1, int(std::ceil((hi.x() - lo.x()) / column)));
  m.ny = std::max(1, int(std::ceil((hi.y() - lo.y()) / column)));
  m.top.assign(size_t(m.nx) * m.ny, -std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < p.size(); ++i) {
    if (skip_on_meshes && i < p.mesh_contacts.size() && p.mesh_contacts[i]) continue;
    const int ix = int((p.x[i].x() - lo.x()) / column), iy = int((p.x[i].y() - lo.y()) / column);
    if (ix < 0 || iy < 0 || ix >= m.nx || iy >= m.ny) continue;
    double& t = m.top[size_t(iy) * m.nx + ix];
    t = std::max(t, p.x[i].z() + p.r[i]);
  }
  return m;
}

HoleGeometry hole_between(const SurfaceMap& a, const SurfaceMap& b, double threshold) {
  HoleGeometry g;
  const int nx = a.nx, ny = a.ny;
  std::vector<double> drop(a.top.size(), 0.0);
  int deepest = -1;
  for (size_t k = 0; k < drop.size(); ++k) {
    // A column empty afterwards is skipped: at the bin's edges a column holds few particle
    // centres, and one that moved out would read as a hole down to the floor. (A hole that
    // reaches the floor shows as its deepest occupied columns.)
    if (!std::isfinite(a.top[k]) || !std::isfinite(b.top[k])) continue;
    drop[k] = a.top[k] - b.top[k];
    if (deepest < 0 || drop[k] > drop[deepest]) deepest = int(k);
  }
  if (deepest < 0 || drop[deepest] <= threshold) return g;
  // Flood fill from the deepest column over columns deeper than the threshold.
  std::vector<uint8_t> in(drop.size(), 0);
  std::vector<int> stack{deepest};
  in[deepest] = 1;
  int x0 = nx, x1 = -1, y0 = ny, y1 = -1;
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    const int ix = k % nx, iy = k / nx;
    x0 = std::min(x0, ix), x1 = std::max(x1, ix), y0 = std::min(y0, iy), y1 = std::max(y1, iy);
    ++g.columns;
    for (auto [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      const int jx = ix + dx, jy = iy + dy;
      if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
      const int j = jy * nx + jx;
      if (!in[j] && drop[j] > threshold) in[j] = 1, stack.push_back(j);
    }
  }
  g.depth = drop[deepest];
  g.length = (x1 - x0 + 1) * a.h;
  g.width = (y1 - y0 + 1) * a.h;
  return g;
}

}  // namespace dibble::dem
