#pragma once
// Procedural meshes, so no example needs a CAD file. All in metres, in the shape's own frame
// (described per shape); place them with TriMesh::transform. Faces are subdivided into triangles
// no longer than `edge` where a size is given, so pressure maps have resolution.
#include <functional>
#include <string>
#include <vector>

#include "registry.h"
#include "trimesh.h"

namespace dibble::dem::shapes {

// Rectangle size_u x size_v in the z = 0 plane, centred at the origin, normal +z; nu x nv quads.
TriMesh plate(double size_u, double size_v, int nu, int nv);
// Closed box [-s/2, s/2] (or open at the top face z = +s.z/2, and the bottom one: a tube), each face
// cut into cells of about `edge`.
TriMesh box(const Vec3& size, double edge, bool open_top = false, bool open_bottom = false);
// Cylinder wall of radius r from z = 0 to z = h, `segments` around, optional bottom and top discs.
TriMesh cylinder(double r, double h, int segments, bool bottom, bool top);
// Cone frustum (open both ends): radius r_bottom at z = 0, r_top at z = h.
TriMesh funnel(double r_bottom, double r_top, double h, int segments);

// A prism-type duckbill (seed Fig. 5): a beak of length L below its hinge line z = 0, open at the
// top (depth D along x, the travel direction, and width W along y), closing to a tip edge of
// width w_tip at z = -L. It is split in the plane x = 0 into two jaws, each an open shell (an
// inclined outer face and two side faces) hinged along its top outer edge x = +-D/2, z = 0,
// axis y. side = +1: the jaw at x >= 0 (front), -1: the jaw at x <= 0 (rear).
struct DuckbillSize {
  double length = 0.10;    // L [m], from the hinges to the tip (the seed's planting depth is 60-100 mm)
  double depth = 0.06;     // D [m], along the travel direction at the top
  double width = 0.05;     // W [m], across at the top
  double tip_width = 0.01; // w_tip [m]
  int divisions = 6;       // subdivisions along each face direction
};
TriMesh duckbill_jaw(const DuckbillSize& s, int side);

// The procedural mesh types of [[meshes]] entries, each registered beside its builder in
// mesh_shapes.cpp: adding one is its function and its registrar. The scenario schema takes the
// names, docs and keys from here (a CAD file, type = "file", is the scenario layer's own).
// What a type reads from its entry: the scenario's values, or the schema's defaults.
class ShapeKeys {
 public:
  virtual ~ShapeKeys() = default;
  virtual double num(const std::string& key) const = 0;
  virtual long long integer(const std::string& key) const = 0;
  virtual bool flag(const std::string& key) const = 0;
  virtual std::string str(const std::string& key) const = 0;
  virtual Vec3 vec(const std::string& key) const = 0;
};
struct ShapeKind {
  std::string doc;                // what it is and where its frame is (one line)
  std::vector<std::string> keys;  // the [[meshes]] keys it reads
  std::function<TriMesh(const ShapeKeys&)> build;
  // The triangles build() would make, computed without building (checked against
  // kMaxShapeTriangles before anything is allocated); the key that sets the resolution.
  std::function<double(const ShapeKeys&)> triangles = {};
  std::string resolution_key = {};
};
// A procedural mesh's largest size: 0.62 KB per triangle in a run, mesh and contact search
// (measured: a plate of 204,800 triangles took 127 MB more than the same run with 128), so 1.2 GB.
// A finer one is nearly always a typo (edge = 1e-6); a CAD file is not limited.
constexpr double kMaxShapeTriangles = 2e6;
Registry<ShapeKind>& shape_kinds();
struct ShapeRegistrar {
  ShapeRegistrar(const std::string& name, ShapeKind k) { shape_kinds().add(name, std::move(k)); }
};

}  // namespace dibble::dem::shapes
