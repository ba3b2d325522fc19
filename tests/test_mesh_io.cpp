// Mesh files through assimp (dem/mesh_io.h): every supported format written and read back with a
// unit scale and placement, topology (welded STL triangle soups), degenerate triangles counted,
// and errors that name the file and the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "mesh_io.h"
#include "mesh_shapes.h"

using namespace dibble;
using namespace dibble::dem;

namespace {
std::string tmp(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "dibble_mesh_io";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}
double total_area(const TriMesh& m) {
  double a = 0;
  for (size_t t = 0; t < m.size(); ++t) a += m.area(t);
  return a;
}
std::string error_of(const std::string& path) {
  try {
    load_mesh(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(MeshIo, EveryFormatRoundTripsWithScaleAndPlacement) {
  TriMesh box_mm = shapes::box(Vec3(100, 60, 40), 10);  // a CAD part in mm
  const size_t n = box_mm.size();
  ASSERT_EQ(n, 2u * (10 * 6 + 10 * 4 + 6 * 4) * 2);
  for (const auto& [name, binary] : std::vector<std::pair<std::string, bool>>{
           {"box.stl", false}, {"box_b.stl", true}, {"box.obj", false}, {"box.ply", false}, {"box_b.ply", true},
           {"box.gltf", false}, {"box.glb", false}}) {
    const std::string path = tmp(name);
    save_mesh(box_mm, path, binary);
    MeshPlacement pl;
    pl.scale = 1e-3;
    pl.axis = Vec3::UnitZ();
    pl.angle = M_PI / 2;
    pl.translate = Vec3(1, 2, 3);
    MeshLoadReport rep;
    const TriMesh m = load_mesh(path, pl, &rep);
    EXPECT_EQ(m.size(), n) << name;
    EXPECT_EQ(rep.dropped, 0u) << name;
    // Turned 90 degrees about z: 0.1 m along x becomes y.
    EXPECT_NEAR(rep.lo.y(), 2 - 0.05, 1e-6) << name;
    EXPECT_NEAR(rep.hi.x(), 1 + 0.03, 1e-6) << name;
    EXPECT_NEAR(rep.hi.z(), 3 + 0.02, 1e-6) << name;
    EXPECT_NEAR(total_area(m), 2 * (0.1 * 0.06 + 0.1 * 0.04 + 0.06 * 0.04), 1e-8) << name;
    // Closed and welded: every edge shared by exactly two triangles (Euler: E = 3F/2).
    EXPECT_EQ(m.edges.size(), 3 * n / 2) << name;
  }
}

TEST(MeshIo, DegenerateTrianglesAreDroppedAndCounted) {
  const std::string path = tmp("degenerate.stl");
  std::ofstream f(path);
  auto facet = [&](Vec3 a, Vec3 b, Vec3 c) {
    f << "facet normal 0 0 1\n outer loop\n";
    for (const Vec3& v : {a, b, c}) f << "  vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    f << " endloop\nendfacet\n";
  };
  f << "solid t\n";
  facet({0, 0, 0}, {1, 0, 0}, {1, 1, 0});
  facet({0, 0, 0}, {1, 1, 0}, {0, 1, 0});
  facet({0, 0, 0}, {0.5, 0.5, 0}, {1, 1, 0});  // collinear: zero area
  facet({1, 0, 0}, {1, 0, 0}, {1, 1, 0});      // repeated vertex
  f << "endsolid t\n";
  f.close();
  MeshLoadReport rep;
  const TriMesh m = load_mesh(path, {}, &rep);
  EXPECT_EQ(rep.triangles, 2u);
  EXPECT_EQ(rep.dropped, 2u);
  EXPECT_EQ(m.edges.size(), 5u);  // two triangles sharing the diagonal
}

TEST(MeshIo, ErrorsNameTheFileAndTheReason) {
  const std::string missing = tmp("no_such.stl");
  EXPECT_NE(error_of(missing).find(missing + ": mesh file not found"), std::string::npos);
  const std::string empty = tmp("empty.stl");
  std::ofstream(empty).close();
  EXPECT_NE(error_of(empty).find(empty + ": the mesh file is empty"), std::string::npos);
  const std::string junk = tmp("junk.stl");
  std::ofstream(junk) << "this is not a mesh\n";
  const std::string e = error_of(junk);
  EXPECT_EQ(e.rfind(junk + ":", 0), 0u) << e;
  const std::string bad = tmp("box.xyz");
  try {
    save_mesh(shapes::plate(1, 1, 1, 1), bad);
    FAIL();
  } catch (const std::runtime_error& ex) {
    EXPECT_NE(std::string(ex.what()).find("unknown mesh format '.xyz'"), std::string::npos);
  }
}

TEST(MeshShapes, SizesAndTopology) {
  // Closed box: 2 triangles per cell; the cylinder with caps and the funnel.
  const TriMesh box = shapes::box(Vec3(0.1, 0.1, 0.1), 0.01);
  EXPECT_EQ(box.size(), 1200u);
  EXPECT_EQ(box.edges.size(), 1800u);
  const TriMesh cyl = shapes::cylinder(0.05, 0.1, 48, true, false);
  Vec3 lo, hi;
  cyl.bounds(lo, hi);
  EXPECT_NEAR(hi.z(), 0.1, 1e-15);
  EXPECT_NEAR(hi.x(), 0.05, 1e-15);
  double side = 0;
  for (size_t t = 0; t < cyl.size(); ++t) side += cyl.area(t);
  // Area of the inscribed 48-gon prism + bottom 48-gon.
  const double poly = 0.5 * 48 * 0.05 * 0.05 * std::sin(2 * M_PI / 48);
  EXPECT_NEAR(side, 48 * 2 * 0.05 * std::sin(M_PI / 48) * 0.1 + poly, 1e-12);
  const TriMesh fun = shapes::funnel(0.01, 0.05, 0.06, 32);
  fun.bounds(lo, hi);
  EXPECT_NEAR(hi.x(), 0.05, 1e-15);
  // Jaws: mirror images; together they close the beak at the tip.
  shapes::DuckbillSize d;
  const TriMesh front = shapes::duckbill_jaw(d, +1), rear = shapes::duckbill_jaw(d, -1);
  front.bounds(lo, hi);
  EXPECT_NEAR(lo.z(), -d.length, 1e-15);
  EXPECT_NEAR(hi.x(), d.depth / 2, 1e-15);
  EXPECT_NEAR(lo.x(), 0, 1e-15);
  double af = 0, ar = 0;
  for (size_t t = 0; t < front.size(); ++t) af += front.area(t);
  for (size_t t = 0; t < rear.size(); ++t) ar += rear.area(t);
  EXPECT_NEAR(af, ar, 1e-15);
  const double outer = 0.5 * (d.width + d.tip_width) * std::hypot(d.length, d.depth / 2);
  EXPECT_GT(af, outer);
}

// `dibble mesh export` writes procedural shapes as STL that reads back with the same triangles.
TEST(MeshIo, CliExportsShapesAsStl) {
  const std::string dir = tmp("cli");
  std::filesystem::remove_all(dir);
  const std::string cmd = std::string(DIBBLE_CLI) + " mesh export --shape jaws --out " + dir + " > " + dir + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const TriMesh expect = shapes::duckbill_jaw(shapes::DuckbillSize{}, +1);
  MeshLoadReport rep;
  const TriMesh front = load_mesh(dir + "/jaw_front.stl", {}, &rep);
  EXPECT_EQ(front.size(), expect.size());
  EXPECT_NEAR(rep.lo.z(), -0.1, 1e-7);  // float precision of STL
  EXPECT_EQ(load_mesh(dir + "/jaw_rear.stl").size(), expect.size());
  const std::string bad = std::string(DIBBLE_CLI) + " mesh export --shape box --set meshes.0.edge=-1 --out " + dir +
                          " > " + dir + ".log 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);  // a scenario error: the key, value and range
}
