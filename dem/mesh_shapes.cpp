#include "mesh_shapes.h"

#include <algorithm>
#include <cmath>

namespace dibble::dem::shapes {

Registry<ShapeKind>& shape_kinds() {
  static Registry<ShapeKind> r("mesh type");
  return r;
}

// A bilinear patch p(u, v) = (1-u)(1-v) a + u(1-v) b + uv c + (1-u)v d cut into nu x nv quads,
// two triangles each, counter-clockwise seen from (b - a) x (d - a).
static void patch(TriMesh& m, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, int nu, int nv) {
  const auto base = static_cast<uint32_t>(m.vertices.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double u = double(i) / nu, v = double(j) / nv;
      m.vertices.push_back((1 - u) * (1 - v) * a + u * (1 - v) * b + u * v * c + (1 - u) * v * d);
    }
  auto id = [&](int i, int j) { return base + static_cast<uint32_t>(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      m.tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

static int cells(double len, double edge) { return std::max(1, static_cast<int>(std::ceil(len / edge - 1e-9))); }

TriMesh plate(double su, double sv, int nu, int nv) {
  TriMesh m;
  const double u = 0.5 * su, v = 0.5 * sv;
  patch(m, {-u, -v, 0}, {u, -v, 0}, {u, v, 0}, {-u, v, 0}, std::max(1, nu), std::max(1, nv));
  m.finalize();
  return m;
}

TriMesh box(const Vec3& s, double edge, bool open_top, bool open_bottom) {
  TriMesh m;
  const Vec3 h = 0.5 * s;
  const int nx = cells(s.x(), edge), ny = cells(s.y(), edge), nz = cells(s.z(), edge);
  // Normals point out of the box.
  if (!open_bottom)
    patch(m, {-h.x(), -h.y(), -h.z()}, {-h.x(), h.y(), -h.z()}, {h.x(), h.y(), -h.z()}, {h.x(), -h.y(), -h.z()}, ny, nx);
  if (!open_top)
    patch(m, {-h.x(), -h.y(), h.z()}, {h.x(), -h.y(), h.z()}, {h.x(), h.y(), h.z()}, {-h.x(), h.y(), h.z()}, nx, ny);
  patch(m, {-h.x(), -h.y(), -h.z()}, {h.x(), -h.y(), -h.z()}, {h.x(), -h.y(), h.z()}, {-h.x(), -h.y(), h.z()}, nx, nz);
  patch(m, {-h.x(), h.y(), -h.z()}, {-h.x(), h.y(), h.z()}, {h.x(), h.y(), h.z()}, {h.x(), h.y(), -h.z()}, nz, nx);
  patch(m, {-h.x(), -h.y(), -h.z()}, {-h.x(), -h.y(), h.z()}, {-h.x(), h.y(), h.z()}, {-h.x(), h.y(), -h.z()}, nz, ny);
  patch(m, {h.x(), -h.y(), -h.z()}, {h.x(), h.y(), -h.z()}, {h.x(), h.y(), h.z()}, {h.x(), -h.y(), h.z()}, ny, nz);
  m.finalize();
  return m;
}

// A surface of revolution about z between (r0, z0) and (r1, z1), `seg` around, `rings` along.
static void band(TriMesh& m, double r0, double z0, double r1, double z1, int seg, int rings) {
  for (int k = 0; k < seg; ++k) {
    const double a0 = 2 * M_PI * k / seg, a1 = 2 * M_PI * (k + 1) / seg;
    const Vec3 d0(std::cos(a0), std::sin(a0), 0), d1(std::cos(a1), std::sin(a1), 0);
    patch(m, r0 * d0 + Vec3(0, 0, z0), r0 * d1 + Vec3(0, 0, z0), r1 * d1 + Vec3(0, 0, z1), r1 * d0 + Vec3(0, 0, z1), 1,
          rings);
  }
}

static void disc(TriMesh& m, double r, double z, int seg, bool up) {
  const auto c = static_cast<uint32_t>(m.vertices.size());
  m.vertices.push_back({0, 0, z});
  for (int k = 0; k < seg; ++k) m.vertices.push_back({r * std::cos(2 * M_PI * k / seg), r * std::sin(2 * M_PI * k / seg), z});
  for (int k = 0; k < seg; ++k) {
    const uint32_t a = c + 1 + k, b = c + 1 + (k + 1) % seg;
    m.tris.push_back(up ? std::array<uint32_t, 3>{c, a, b} : std::array<uint32_t, 3>{c, b, a});
  }
}

TriMesh cylinder(double r, double h, int seg, bool bottom, bool top) {
  TriMesh m;
  seg = std::max(3, seg);
  const int rings = cells(h, 2 * M_PI * r / seg);
  band(m, r, 0, r, h, seg, rings);
  if (bottom) disc(m, r, 0, seg, false);
  if (top) disc(m, r, h, seg, true);
  m.finalize();
  return m;
}

TriMesh funnel(double rb, double rt, double h, int seg) {
  TriMesh m;
  seg = std::max(3, seg);
  const int rings = cells(std::hypot(h, rt - rb), 2 * M_PI * std::max(rb, rt) / seg);
  band(m, rb, 0, rt, h, seg, rings);
  m.finalize();
  return m;
}

TriMesh duckbill_jaw(const DuckbillSize& s, int side) {
  TriMesh m;
  const double sx = side >= 0 ? 1.0 : -1.0;
  const double D = 0.5 * s.depth, W = 0.5 * s.width, w = 0.5 * s.tip_width, L = s.length;
  const int n = std::max(1, s.divisions);
  // Outer face: from the hinge edge (x = D, z = 0) down to the tip edge (x = 0, z = -L).
  const Vec3 h0(sx * D, -W, 0), h1(sx * D, W, 0), t0(0, -w, -L), t1(0, w, -L);
  // Side faces: from the hinge corner in to the axis plane at the top, down to the tip corner.
  const Vec3 a0(0, -W, 0), a1(0, W, 0);
  if (sx > 0) {
    patch(m, t0, t1, h1, h0, n, n);
    patch(m, a0, t0, h0, h0, n, n);  // y = -W side (a degenerate-corner patch: a triangle)
    patch(m, a1, h1, h1, t1, n, n);
  } else {
    patch(m, h0, h1, t1, t0, n, n);
    patch(m, a0, h0, h0, t0, n, n);
    patch(m, a1, t1, h1, h1, n, n);
  }
  m.finalize();
  return m;
}

namespace {

const ShapeRegistrar plate_reg("plate", {"rectangle in the z = 0 plane centred at the origin", {"size", "edge"}, [](const ShapeKeys& k) {
  const Vec3 sz = k.vec("size");
  const double edge = k.num("edge");
  return plate(sz.x(), sz.y(), int(std::ceil(sz.x() / edge - 1e-9)), int(std::ceil(sz.y() / edge - 1e-9)));
}, [](const ShapeKeys& k) {
  const Vec3 sz = k.vec("size");
  return 2 * std::ceil(sz.x() / k.num("edge")) * std::ceil(sz.y() / k.num("edge"));
}, "edge"});
const ShapeRegistrar box_reg("box", {"closed box centred at the origin", {"size", "edge", "open_top", "open_bottom"},
                                     [](const ShapeKeys& k) {
                                       return box(k.vec("size"), k.num("edge"), k.flag("open_top"), k.flag("open_bottom"));
                                     },
                                     [](const ShapeKeys& k) {
                                       const Vec3 c = (k.vec("size") / k.num("edge")).array().ceil();
                                       return 4 * (c.x() * c.y() + c.x() * c.z() + c.y() * c.z());
                                     },
                                     "edge"});
const ShapeRegistrar cylinder_reg("cylinder", {"wall of radius r from z = 0 to height", {"radius", "height", "segments", "bottom", "top"},
                                               [](const ShapeKeys& k) {
                                                 return cylinder(k.num("radius"), k.num("height"), int(k.integer("segments")),
                                                                 k.flag("bottom"), k.flag("top"));
                                               },
                                               [](const ShapeKeys& k) {  // rings of the segments' width: seg^2
                                                 const double seg = static_cast<double>(k.integer("segments"));
                                                 return 2 * seg * std::ceil(k.num("height") * seg / (2 * M_PI * k.num("radius"))) + 2 * seg;
                                               },
                                               "segments"});
const ShapeRegistrar funnel_reg("funnel", {"cone frustum (radius at z = 0, radius_top at height), open both ends",
                                           {"radius", "radius_top", "height", "segments"}, [](const ShapeKeys& k) {
                                             return funnel(k.num("radius"), k.num("radius_top"), k.num("height"), int(k.integer("segments")));
                                           },
                                           [](const ShapeKeys& k) {
                                             const double seg = static_cast<double>(k.integer("segments"));
                                             const double r = std::max(k.num("radius"), k.num("radius_top"));
                                             return 2 * seg * std::ceil(std::hypot(k.num("height"), k.num("radius_top") - k.num("radius")) * seg / (2 * M_PI * r));
                                           },
                                           "segments"});
const ShapeRegistrar jaw_reg("jaw", {"one jaw of a prism-type duckbill (seed Fig. 5) hinged along its top outer edge at z = 0, the tip "
                                     "at z = -length",
                                     {"side", "length", "depth", "width", "tip_width", "divisions"}, [](const ShapeKeys& k) {
                                       DuckbillSize d;
                                       d.length = k.num("length");
                                       d.depth = k.num("depth");
                                       d.width = k.num("width");
                                       d.tip_width = k.num("tip_width");
                                       d.divisions = int(k.integer("divisions"));
                                       return duckbill_jaw(d, k.str("side") == "rear" ? -1 : +1);
                                     },
                                     [](const ShapeKeys& k) {  // three faces of divisions^2 quads
                                       const double n = static_cast<double>(k.integer("divisions"));
                                       return 6 * n * n;
                                     },
                                     "divisions"});

}  // namespace

}  // namespace dibble::dem::shapes
