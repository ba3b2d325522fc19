#pragma once
// The soil's free surface as a height map: on a grid of square columns over the domain's x-y
// extent, the highest particle top in each column. Two maps (before and after) give a hole's
// depth, length and width.
#include <string>
#include <vector>

#include "particles.h"

namespace dibble::dem {

struct SurfaceMap {
  Vec3 lo = Vec3::Zero();
  double h = 0.006;   // column width [m]
  int nx = 0, ny = 0;
  std::vector<double> top;  // [m]; -inf where a column is empty

  // skip_on_meshes: particles touching a mesh body do not count (soil resting on a tool that
  // hangs over the bed is not the bed's surface).
  static SurfaceMap of(const Particles& p, const Vec3& lo, const Vec3& hi, double column, bool skip_on_meshes = false);
};

struct HoleGeometry {
  double depth = 0, length = 0, width = 0;  // [m]; length along x, width along y
  int columns = 0;                          // columns deeper than the threshold
};

// Columns whose surface dropped by more than `threshold` (e.g. a particle diameter), taking the
// connected region around the deepest column.
HoleGeometry hole_between(const SurfaceMap& before, const SurfaceMap& after, double threshold);

}  // namespace dibble::dem
