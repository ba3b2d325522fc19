// Sphere-triangle-mesh contact (dem/mesh_walls.h) against planes and Hertz theory: one contact per
// physical contact at shared edges and vertices, two in a concave crease, identical force history
// on a single triangle, a coarse and a fine triangulation and a plane, restitution on a moving
// plate, and wall loads equal to minus the particle-side forces.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>

#include "helpers.h"
#include "mesh_shapes.h"
#include "material.h"
#include "rng.h"
#include "tri_closest.h"

using namespace dibble;
using namespace dibble::testing;
namespace shapes = dibble::dem::shapes;
using dibble::dem::Quat;

namespace {
const auto soil = material("soil", 2.84e6, 0.42, 1452);
const models::ParamValues law{{"restitution", 0.45}, {"friction", 0.5}};
constexpr double r = 1e-3;

double e_star() { return models::effective_youngs(soil, rigid()); }

dem::MeshBody body(const char* name, dem::TriMesh m, dem::MeshMotion motion = {}, Vec3 ref = Vec3::Zero()) {
  return dem::MeshBody(name, std::move(m), 1, ref, std::move(motion));
}

// Force on one sphere every step: dropped with a horizontal velocity onto whatever `setup` adds.
template <class Setup>
std::vector<Vec3> history(Setup setup, const Vec3& v0, int steps, Vec3 x0 = Vec3(0, 0, r + 2e-6)) {
  auto sys = make_system(soil, hm(), law, 2e-6, Vec3(0, 0, -9.81));
  setup(*sys);
  sys->particles().add(x0, v0, r, 0, soil.density);
  std::vector<Vec3> f;
  for (int k = 0; k < steps; ++k) {
    sys->step();
    const auto& p = sys->particles();
    f.push_back(p.f[0] - p.m[0] * sys->settings().gravity);  // contact force
  }
  return f;
}

double max_rel_diff(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double scale = 0, d = 0;
  for (size_t k = 0; k < a.size(); ++k) scale = std::max(scale, a[k].norm()), d = std::max(d, (a[k] - b[k]).norm());
  return d / scale;
}

auto plane = [](dem::System& s) { s.walls().push_back(floor_wall()); };
auto on_plate = [](int nu, int nv, double size = 0.04) {
  return [=](dem::System& s) { s.mesh_bodies().push_back(body("plate", shapes::plate(size, size, nu, nv))); };
};
}  // namespace

TEST(MeshContact, SphereOnOneTriangleEqualsPlane) {
  auto one_triangle = [](dem::System& s) {
    dem::TriMesh m;
    m.vertices = {{-1, -1, 0}, {2, -1, 0}, {-1, 2, 0}};
    m.tris = {{0, 1, 2}};
    m.finalize();
    s.mesh_bodies().push_back(body("triangle", m));
  };
  const Vec3 v0(0.05, 0.02, -0.1);
  const auto a = history(plane, v0, 20000), b = history(one_triangle, v0, 20000);
  EXPECT_GT(a[100].z(), 0);  // the sphere is in contact
  EXPECT_LT(max_rel_diff(a, b), 1e-9);  // round-off: plane distance vs projection
}

// Rolling and sliding along the diagonal of a square-cell triangulation runs along shared edges
// and through vertices; the oblique path crosses edges at every angle. History must carry over.
TEST(MeshContact, CoarseAndFineTriangulationsGiveThePlaneForceHistory) {
  // Start points and velocities: along y = x (the coarse mesh's diagonal edges, through its centre
  // vertex), and oblique.
  const std::pair<Vec3, Vec3> runs[] = {{Vec3(-0.012, -0.012, r - 1e-6), Vec3(0.06, 0.06, 0)},
                                        {Vec3(-0.012, -0.004, r - 1e-6), Vec3(0.07, 0.025, 0)}};
  for (const auto& [x0, v0] : runs) {
    const int steps = 100000;  // 0.2 s
    const auto ref = history(plane, v0, steps, x0);
    const auto coarse = history(on_plate(2, 2), v0, steps, x0);
    const auto fine = history(on_plate(9, 7), v0, steps, x0);
    EXPECT_NEAR(ref.back().z(), soil.density * 4.18879e-9 * 9.81, 1e-3 * ref.back().z());  // resting on it
    std::printf("v0 = (%g, %g): coarse vs fine %.2e, plane vs fine %.2e\n", v0.x(), v0.y(), max_rel_diff(coarse, fine),
                max_rel_diff(ref, fine));
    EXPECT_LT(max_rel_diff(coarse, fine), 0.01) << "v0 = " << v0.transpose();
    EXPECT_LT(max_rel_diff(ref, fine), 0.01) << "v0 = " << v0.transpose();
  }
}

namespace {
// A static sphere pressed into a mesh by overlap delta at x; returns the system after one evaluation.
std::unique_ptr<dem::System> pressed(dem::TriMesh m, const Vec3& x) {
  auto sys = make_system(soil, hm(), law, 2e-6);
  sys->mesh_bodies().push_back(body("mesh", std::move(m)));
  sys->particles().add(x, Vec3::Zero(), r, 0, soil.density);
  sys->prepare();
  return sys;
}
}  // namespace

TEST(MeshContact, ConcaveCreaseGivesTwoContactsConvexEdgeAndCornerOne) {
  const double delta = 2e-5, fn = hertz_force(r, e_star(), delta);
  // Concave 90-degree crease: a floor z = 0 (x > 0) and a wall x = 0 (z > 0) sharing an edge.
  dem::TriMesh crease = shapes::plate(0.02, 0.02, 3, 3);
  crease.transform(1, Vec3::Zero(), 0, Vec3(0.01, 0, 0));
  dem::TriMesh wall = shapes::plate(0.02, 0.02, 3, 3);
  wall.transform(1, Vec3::UnitY(), M_PI / 2, Vec3(0, 0, 0.01));
  crease.append(wall);
  crease.finalize();
  auto s1 = pressed(crease, Vec3(r - delta, 0.001, r - delta));
  EXPECT_EQ(s1->meshes().contacts(), 2u);
  EXPECT_NEAR(s1->particles().f[0].x(), fn, 1e-9 * fn);
  EXPECT_NEAR(s1->particles().f[0].z(), fn, 1e-9 * fn);
  EXPECT_NEAR(s1->particles().f[0].y(), 0, 1e-9 * fn);

  // Convex edge and corner of a box: one contact along the diagonal.
  const dem::TriMesh box = shapes::box(Vec3(0.02, 0.02, 0.02), 0.004);
  const double h = 0.01, d = r - delta;
  auto s2 = pressed(box, Vec3(h + d / std::sqrt(2.0), 0.0013, h + d / std::sqrt(2.0)));
  EXPECT_EQ(s2->meshes().contacts(), 1u);
  EXPECT_NEAR(s2->particles().f[0].norm(), fn, 1e-9 * fn);
  EXPECT_NEAR(s2->particles().f[0].x(), s2->particles().f[0].z(), 1e-9 * fn);
  auto s3 = pressed(box, Vec3::Constant(h + d / std::sqrt(3.0)));
  EXPECT_EQ(s3->meshes().contacts(), 1u);
  EXPECT_NEAR(s3->particles().f[0].norm(), fn, 1e-9 * fn);

  // Flat: exactly over a vertex shared by six triangles and over a shared edge, one contact.
  const dem::TriMesh flat = shapes::plate(0.02, 0.02, 4, 4);  // vertices every 5 mm
  for (const Vec3& x : {Vec3(0, 0, d), Vec3(0.0025, 0.0025, d), Vec3(0.005, 0.0017, d), Vec3(0.0011, 0.0031, d)}) {
    auto s = pressed(flat, x);
    EXPECT_EQ(s->meshes().contacts(), 1u) << x.transpose();
    EXPECT_NEAR(s->particles().f[0].z(), fn, 1e-9 * fn) << x.transpose();
  }
}

TEST(MeshContact, ThinShellIsTwoSided) {
  const double delta = 2e-5, fn = hertz_force(r, e_star(), delta);
  auto s = pressed(shapes::plate(0.02, 0.02, 2, 2), Vec3(0.001, 0.002, -(r - delta)));
  EXPECT_NEAR(s->particles().f[0].z(), -fn, 1e-9 * fn);
}

// A plate rising at V hit by a sphere falling at v: the relative normal velocity reverses with
// the restitution coefficient (Galilean invariance of the contact law).
TEST(MeshContact, BounceOnTranslatingPlateFollowsRestitution) {
  for (double e : {0.3, 0.6}) {
    auto sys = make_system(soil, hm(), {{"restitution", e}, {"friction", 0.0}}, 2e-7);
    dem::MeshMotion up;
    up.kind = dem::MeshMotion::Kind::Constant;
    up.velocity = Vec3(0, 0, 0.2);
    sys->mesh_bodies().push_back(body("plate", shapes::plate(0.02, 0.02, 3, 3), up));
    sys->particles().add(Vec3(0.001, 0.002, r + 1e-6), Vec3(0, 0, -0.3), r, 0, soil.density);
    for (int k = 0; k < 20000; ++k) sys->step();
    const double rel_out = sys->particles().v[0].z() - 0.2;
    EXPECT_NEAR(rel_out / 0.5, e, 0.02 * e);
    EXPECT_NEAR(sys->mesh_bodies()[0].position().z(), 0.2 * sys->time(), 1e-12);
  }
}

// A paddle turning about its reference point sweeps free particles (no particle-particle
// contacts, no gravity): the body's force and torque equal minus the particles' forces and
// torques, taken about the reference point, to round-off - with rolling friction on, whose couple
// goes to the wall as well.
TEST(MeshContact, PaddleLoadsEqualMinusParticleSideSums) {
  auto sys = make_system(soil, hm("cdt"), {{"restitution", 0.45}, {"friction", 0.5}, {"rolling_friction", 0.2}}, 2e-6);
  dem::TriMesh paddle = shapes::plate(0.03, 0.01, 6, 2);
  paddle.transform(1, Vec3::UnitX(), M_PI / 2, Vec3(0.015, 0, 0));  // in the xz plane, x in [0, 0.03]
  dem::MeshMotion spin;
  spin.kind = dem::MeshMotion::Kind::Constant;
  spin.omega = Vec3(0, 0, 3.0);
  const Vec3 ref(0, 0, 0);
  sys->mesh_bodies().push_back(body("paddle", paddle, spin, ref));
  for (int k = 0; k < 6; ++k) {
    const double a = 0.15 + 0.25 * k, rad = 0.004 + 0.0045 * k;
    sys->particles().add(Vec3(rad * std::cos(a), rad * std::sin(a), 0.003 * (k % 3) - 0.003), Vec3::Zero(), r, 0,
                         soil.density);
  }
  int loaded = 0;
  for (int k = 0; k < 100000; ++k) {
    sys->step();
    const auto& p = sys->particles();
    Vec3 F = Vec3::Zero(), T = Vec3::Zero();
    for (size_t i = 0; i < p.size(); ++i) F -= p.f[i], T -= (p.x[i] - ref).cross(p.f[i]) + p.t[i];
    const auto& L = sys->mesh_bodies()[0].load;
    if (L.force.norm() == 0) continue;
    ++loaded;
    ASSERT_LT((L.force - F).norm(), 1e-12 * F.norm()) << "step " << k;
    ASSERT_LT((L.torque - T).norm(), 1e-12 * T.norm() + 1e-18) << "step " << k;
  }
  EXPECT_GT(loaded, 300);
}

// Round-off equality of Sum(tri_force) and the body force, and the table motion.
TEST(MeshContact, TriangleForcesSumToBodyForce) {
  auto sys = make_system(soil, hm(), law, 2e-6, Vec3(0, 0, -9.81));
  sys->mesh_bodies().push_back(body("plate", shapes::plate(0.02, 0.02, 4, 4)));
  for (int k = 0; k < 5; ++k) sys->particles().add(Vec3(-0.006 + 0.0031 * k, 0.0012 * k, r - 1e-6), Vec3::Zero(), r, 0, soil.density);
  for (int k = 0; k < 2000; ++k) sys->step();
  const auto& b = sys->mesh_bodies()[0];
  Vec3 sum = Vec3::Zero();
  for (const Vec3& f : b.tri_force) sum += f;
  EXPECT_LT((sum - b.load.force).norm(), 1e-12 * b.load.force.norm());
  EXPECT_NEAR(b.load.force.z(), -5 * soil.density * 4.0 / 3.0 * M_PI * r * r * r * 9.81, 0.05 * b.load.force.norm());
}

TEST(MeshBody, TableMotionInterpolatesPoseAndVelocity) {
  dem::MeshMotion tb;
  tb.kind = dem::MeshMotion::Kind::Table;
  tb.table = {{0.0, Vec3(0, 0, 0), dem::Quat::Identity()},
              {1.0, Vec3(0.2, 0, 0), dem::Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()))},
              {2.0, Vec3(0.2, 0.1, 0), dem::Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()))}};
  auto b = body("b", shapes::plate(0.02, 0.02, 1, 1), tb);
  b.move_to(0.5);
  EXPECT_NEAR(b.position().x(), 0.1, 1e-15);
  EXPECT_NEAR(b.velocity().x(), 0.2, 1e-12);
  EXPECT_NEAR(b.angular_velocity().z(), M_PI / 2, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(b.orientation()).angle(), M_PI / 4, 1e-12);
  // A corner of the plate at (0.01, 0.01) turned by 45 degrees about the reference point.
  EXPECT_NEAR((b.world_vertices()[3] - b.position()).x(), 0.0, 1e-15);
  b.move_to(1.5);
  EXPECT_NEAR(b.velocity().y(), 0.1, 1e-12);
  EXPECT_NEAR(b.angular_velocity().norm(), 0, 1e-12);
  b.move_to(3.0);
  EXPECT_NEAR(b.position().y(), 0.1, 1e-15);
  EXPECT_EQ(b.velocity().norm(), 0);
  // Wall velocity at a point: v + omega x r.
  b.move_to(0.5);
  EXPECT_NEAR(b.velocity_at(b.position() + Vec3(0.01, 0, 0)).y(), M_PI / 2 * 0.01, 1e-14);
}

// The interface the mechanism coupling drives: a body whose pose and velocity are set from outside
// before every step gives the same forces as the same motion prescribed in the scenario. The lift
// (20 mm, 40 Verlet skins) also exercises the re-binning of a moving mesh: a sphere resting on the
// plate rides up with it.
TEST(MeshBody, ExternalDrivingMatchesPrescribedMotionAndRebins) {
  const Vec3 v(0.01, 0.0, 0.05), w(0, 0, 0.5);
  auto run = [&](bool external) {
    auto sys = make_system(soil, hm(), law, 2e-6, Vec3(0, 0, -9.81), rigid(), 1, false, 0.1);
    dem::MeshMotion m;
    m.kind = external ? dem::MeshMotion::Kind::External : dem::MeshMotion::Kind::Constant;
    m.velocity = v;
    m.omega = w;
    sys->mesh_bodies().push_back(body("lift", shapes::plate(0.04, 0.04, 8, 8), m));
    sys->particles().add(Vec3(0.003, 0.001, r - 1e-6), Vec3::Zero(), r, 0, soil.density);
    std::vector<Vec3> f;
    if (external) {  // the first force evaluation happens at t = 0: set the pose for it, then evaluate
      sys->mesh_bodies()[0].set_state(Vec3::Zero(), dem::Quat::Identity(), v, w);
      sys->prepare();
    }
    for (int k = 0; k < 200000; ++k) {  // 0.4 s
      if (external) {
        // Pose at the time of the coming force evaluation, time() + dt.
        const double t = sys->time() + sys->settings().dt;
        sys->mesh_bodies()[0].set_state(v * t, dem::Quat(Eigen::AngleAxisd(w.norm() * t, w.normalized())), v, w);
      }
      sys->step();
      f.push_back(sys->particles().f[0]);
    }
    return std::make_pair(f, sys->particles().x[0]);
  };
  const auto [fp, xp] = run(false);
  const auto [fe, xe] = run(true);
  EXPECT_LT(max_rel_diff(fp, fe), 1e-9);
  // Carried up 20 mm and round by the spinning plate: still resting on it (overlap ~ 1 um).
  EXPECT_NEAR(xe.z(), 0.05 * 0.4 + r, 5e-6);
  EXPECT_GT(std::hypot(xe.x(), xe.y()), 0.002);
}

// An External body (driven from outside: coupling, Python) stands where placed until first set:
// a fill around it reads its world vertices before any step (this segfaulted before).
TEST(MeshContact, ExternalBodyHasItsWorldPoseBeforeItsDriverSetsIt) {
  dem::MeshMotion m;
  m.kind = dem::MeshMotion::Kind::External;
  dem::TriMesh t = dem::shapes::plate(0.02, 0.02, 2, 2);
  for (auto& v : t.vertices) v += Vec3(0.1, 0.0, 0.05);
  const size_t nv = t.vertices.size();
  const dem::MeshBody b("plate", t, 1, Vec3(0.1, 0.0, 0.05), m);
  ASSERT_EQ(b.world_vertices().size(), nv);
  for (size_t k = 0; k < nv; ++k) EXPECT_NEAR((b.world_vertices()[k] - t.vertices[k]).norm(), 0.0, 1e-15);
  EXPECT_NEAR(b.world_centroid(0).z(), 0.05, 1e-15);
}

// The near lists (dem/mesh_walls.h) miss no contact: a paddle spinning at 40 rad/s (tip 1.2 m/s)
// and drifting sweeps through a cloud of 400 free particles moving at up to 0.5 m/s; after every
// step, the particles with a mesh contact are exactly those within r of some triangle by a search
// of all triangles at their present pose (over 20,000 steps: many neighbour rebuilds and re-binnings),
// on 1 and on 2 threads (each lists the triangles near its share of the slots).
// Also holds the rejections before closest_on_triangle (plane, bounding sphere, edge planes) to the
// brute-force answer: a 30 % too eager edge-plane rejection fails it.
TEST(MeshContact, NearListsMissNoContact) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(std::to_string(threads) + " thread(s)");
    auto sys = make_system(soil, hm("cdt"), {{"restitution", 0.45}, {"friction", 0.5}, {"rolling_friction", 0.2}}, 2e-6,
                           Vec3::Zero(), rigid(), threads);
    dem::TriMesh paddle = shapes::plate(0.03, 0.01, 3, 2);
    paddle.transform(1, Vec3::UnitX(), M_PI / 2, Vec3(0.0, 0, 0));  // in the xz plane, x in [-0.015, 0.015]
    dem::MeshMotion spin;
    spin.kind = dem::MeshMotion::Kind::Constant;
    spin.omega = Vec3(0, 0, 40.0);
    spin.velocity = Vec3(0.1, 0, 0);
    sys->mesh_bodies().push_back(body("paddle", paddle, spin));
    dem::Rng rng(11);
    for (int k = 0; k < 400; ++k) {
      const Vec3 x(rng.uniform(-0.016, 0.016), rng.uniform(-0.016, 0.016), rng.uniform(-0.006, 0.006));
      const Vec3 v(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.1, 0.1));
      sys->particles().add(x, v, r * rng.uniform(0.8, 1.0), 0, soil.density);
    }
    long touching = 0;
    for (int s = 0; s < 20000; ++s) {
      sys->step();
      const auto& p = sys->particles();
      const auto& b = sys->mesh_bodies()[0];
      const auto& W = b.world_vertices();
      for (size_t i = 0; i < p.size(); ++i) {
        bool near = false;
        for (const auto& t : b.mesh().tris) near = near || dem::closest_on_triangle(p.x[i], W[t[0]], W[t[1]], W[t[2]]).dist2 < p.r[i] * p.r[i];
        ASSERT_EQ(near, p.mesh_contacts[i] > 0) << "step " << s << ", particle " << i;
        touching += near;
      }
    }
    EXPECT_GT(touching, 10000);  // particle-steps in contact with the paddle (17,576)
    EXPECT_GT(sys->rebuilds(), 20);
  }
}

// A large moving mesh places, each step, only the triangles near a particle (the rest when the near
// lists are made again or it is binned again): the contacts are still exactly those of a search of
// all its triangles at their present pose. A plate of 2,048 triangles spins and slides under and
// over 300 particles thrown at it; placing no triangle between binnings fails it. (near() also
// places a body's other triangles before it lists them: a triangle listed anew is placed at the next
// step, so without that it could be read once at an older pose; too rare to be caught here.)
TEST(MeshContact, LargeMovingMeshPlacesOnlyItsNearTrianglesAndMissesNoContact) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(std::to_string(threads) + " thread(s)");
    auto sys = make_system(soil, hm(), law, 2e-6, Vec3::Zero(), rigid(), threads);
    dem::MeshMotion spin;
    spin.kind = dem::MeshMotion::Kind::Constant;
    spin.omega = Vec3(4.0, 0, 10.0);  // tilting as it turns: the triangles move along their normals too
    spin.velocity = Vec3(0.03, 0, 0.02);
    sys->mesh_bodies().push_back(body("plate", shapes::plate(0.06, 0.06, 32, 32), spin));
    dem::Rng rng(5);
    for (int k = 0; k < 300; ++k) {
      const double side = k % 2 ? 1.0 : -1.0;  // above and below the plate
      const Vec3 x(rng.uniform(-0.012, 0.012), rng.uniform(-0.012, 0.012), side * rng.uniform(0.0012, 0.004));
      const Vec3 v(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), -side * rng.uniform(0.0, 0.1));
      sys->particles().add(x, v, r * rng.uniform(0.8, 1.0), 0, soil.density);
    }
    long touching = 0;
    for (int s = 0; s < 15000; ++s) {
      sys->step();
      if (s % 10) continue;
      const auto& p = sys->particles();
      const auto& b = sys->mesh_bodies()[0];
      const auto& W = b.world_vertices();
      for (size_t i = 0; i < p.size(); ++i) {
        bool near = false;
        for (size_t t = 0; t < b.triangles() && !near; ++t) {
          const double reach = p.r[i] + b.bounding_radius(t);
          if ((p.x[i] - b.world_centroid(t)).squaredNorm() >= reach * reach) continue;
          const auto& tri = b.mesh().tris[t];
          near = dem::closest_on_triangle(p.x[i], W[tri[0]], W[tri[1]], W[tri[2]]).dist2 < p.r[i] * p.r[i];
        }
        ASSERT_EQ(near, p.mesh_contacts[i] > 0) << "step " << s << ", particle " << i;
        touching += near;
      }
    }
    EXPECT_GT(touching, 1500);  // particle-steps in contact with the plate, of those checked (2,833)
    EXPECT_GT(sys->rebuilds(), 10);
  }
}

// A mesh of at least kParallelTriangles is placed and binned by all threads: the world geometry and
// the bins are those of one thread, bit for bit (a spinning, translating cylinder of 1,600
// triangles, binned again as it moves; the bins also hold every triangle somewhere).
TEST(MeshWalls, LargeMovingMeshPlacedAndBinnedTheSameOnAnyThreadCount) {
  dem::MeshMotion motion;
  motion.kind = dem::MeshMotion::Kind::Constant;
  motion.velocity = Vec3(0.05, -0.02, -0.15);
  motion.omega = Vec3(0.3, 0.0, 2.0);
  const dem::TriMesh cyl = shapes::cylinder(0.008, 0.02, 400, true, true);
  ASSERT_GE(cyl.size(), dem::kParallelTriangles);
  dem::CellGrid grid;
  grid.setup(Vec3(-0.03, -0.03, -0.03), Vec3(0.03, 0.03, 0.03), 2.9e-3, 10000);
  dem::MeshWalls one, two;
  one.bodies().push_back(body("punch", cyl, motion, Vec3(0, 0, 0.01)));
  two.bodies().push_back(body("punch", cyl, motion, Vec3(0, 0, 0.01)));
  int rebinned = 0;
  for (double t = 0; t < 0.05; t += 1e-3) {
    const bool a = one.update(t, 2e-4, grid, 1), b = two.update(t, 2e-4, grid, 2);
    ASSERT_EQ(a, b) << "t = " << t;
    if (a) one.bin(grid, 1.65e-3, 1), two.bin(grid, 1.65e-3, 2), ++rebinned;
    const dem::MeshBody &p = one.bodies()[0], &q = two.bodies()[0];
    ASSERT_EQ(p.world_vertices(), q.world_vertices()) << "t = " << t;
    for (size_t k = 0; k < p.triangles(); ++k) {
      ASSERT_EQ(p.world_normal(k), q.world_normal(k)) << "triangle " << k;
      ASSERT_EQ(p.world_centroid(k), q.world_centroid(k)) << "triangle " << k;
    }
    ASSERT_EQ(one.bin_start(), two.bin_start()) << "t = " << t;
    ASSERT_EQ(one.bin_items(), two.bin_items()) << "t = " << t;
  }
  EXPECT_GT(rebinned, 10);  // 0.16 m/s: 8 mm in 50 ms, a 0.2 mm drift every 1.25 ms or sooner
  std::vector<bool> binned(cyl.size(), false);
  for (uint32_t g : one.bin_items()) binned[g] = true;
  EXPECT_EQ(std::count(binned.begin(), binned.end(), true), static_cast<long>(cyl.size()));
}

// A moving body is placed when read, not when it moves (MeshBody::place), and a triangle placed on
// its own (placed_triangle) holds the placed mesh's values to the bit, at any pose.
TEST(MeshBody, ATrianglePlacedOnItsOwnIsTheSameAsInThePlacedMesh) {
  const dem::TriMesh cyl = shapes::cylinder(0.008, 0.02, 64, true, true);
  dem::MeshBody b = body("punch", cyl, {}, Vec3(0.001, -0.002, 0.01));
  Rng rng(7);
  for (int pose = 0; pose < 20; ++pose) {
    const Vec3 x(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
    const Quat q = Quat(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    b.set_state(x, q, Vec3::Zero(), Vec3::Zero());
    std::vector<dem::MeshBody::PlacedTriangle> alone;
    for (size_t t = 0; t < b.triangles(); ++t) alone.push_back(b.placed_triangle(t));  // before it is placed
    const auto& W = b.world_vertices();
    for (size_t t = 0; t < b.triangles(); ++t) {
      const auto& tri = b.mesh().tris[t];
      ASSERT_EQ(alone[t].a, W[tri[0]]) << "pose " << pose << " triangle " << t;
      ASSERT_EQ(alone[t].b, W[tri[1]]);
      ASSERT_EQ(alone[t].c, W[tri[2]]);
      ASSERT_EQ(alone[t].n, b.world_normal(t));
      ASSERT_EQ(alone[t].centroid, b.world_centroid(t));
      // and both where the pose puts the body frame, rotated by the quaternion itself (Eigen's
      // q * v, not the matrix both placements use): corners, normal and centroid.
      const auto& m = b.mesh();
      const Vec3 a = x + q * m.vertices[tri[0]], bb = x + q * m.vertices[tri[1]], c = x + q * m.vertices[tri[2]];
      EXPECT_NEAR((alone[t].a - a).norm(), 0.0, 1e-15);
      EXPECT_NEAR((alone[t].b - bb).norm(), 0.0, 1e-15);
      EXPECT_NEAR((alone[t].c - c).norm(), 0.0, 1e-15);
      EXPECT_NEAR((alone[t].n - q * m.normal(t)).norm(), 0.0, 1e-14);
      EXPECT_NEAR((alone[t].centroid - (a + bb + c) / 3.0).norm(), 0.0, 1e-15);
    }
  }
}

// max_displacement_since against every vertex's displacement: never below it, equal to it for a
// translation, and for a turn about the reference point equal to the chord 2 sin(a/2) |v| of the
// farthest vertex when that vertex lies in the plane of the turn (a plate turning about its normal
// through its centre); a cylinder's farthest vertices lie off the plane, and its rim's chord is less.
TEST(MeshBody, MaxDisplacementBoundsEveryVertexAndIsExactForTranslationAndPlanarTurns) {
  const dem::TriMesh cyl = shapes::cylinder(0.008, 0.02, 64, true, true);
  dem::MeshBody b = body("punch", cyl, {}, Vec3(0, 0, 0.01));
  auto actual = [&](const std::vector<Vec3>& W0) {
    double m = 0;
    for (size_t k = 0; k < W0.size(); ++k) m = std::max(m, (b.world_vertices()[k] - W0[k]).norm());
    return m;
  };
  Rng rng(11);
  for (int pose = 0; pose < 50; ++pose) {
    const Vec3 x0(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
    const Quat q0 = Quat(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    b.set_state(x0, q0, Vec3::Zero(), Vec3::Zero());
    const std::vector<Vec3> W0 = b.world_vertices();
    // a small and a large move, q and -q alike
    const double step = pose % 2 ? 1e-4 : 2.0;
    const Vec3 dx(rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3));
    const Quat dq = Quat(Eigen::AngleAxisd(rng.uniform(0, step), Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 1).normalized()));
    Quat q1 = (dq * q0).normalized();
    if (pose % 3 == 0) q1.coeffs() = -q1.coeffs();
    b.set_state(x0 + dx, q1, Vec3::Zero(), Vec3::Zero());
    EXPECT_GE(b.max_displacement_since(x0, q0), actual(W0) * (1 - 1e-12)) << "pose " << pose;
    // translation only
    b.set_state(x0 + dx, q0, Vec3::Zero(), Vec3::Zero());
    EXPECT_NEAR(b.max_displacement_since(x0, q0), dx.norm(), 1e-15);
    EXPECT_NEAR(actual(W0), dx.norm(), 1e-15);
  }
  // A turn by a about z: the cylinder's rim (radius 8 mm) at height +-10 mm about the reference:
  // the farthest vertices lie off the plane of the turn, so the bound is 2 sin(a/2) |v| against
  // the rim's chord 2 sin(a/2) 8 mm.
  b.set_state(Vec3(0, 0, 0.01), Quat::Identity(), Vec3::Zero(), Vec3::Zero());
  const std::vector<Vec3> W0 = b.world_vertices();
  const double a = 0.3, vmax = std::hypot(0.008, 0.01);
  b.set_state(Vec3(0, 0, 0.01), Quat(Eigen::AngleAxisd(a, Vec3::UnitZ())), Vec3::Zero(), Vec3::Zero());
  EXPECT_NEAR(b.max_displacement_since(Vec3(0, 0, 0.01), Quat::Identity()), 2 * std::sin(a / 2) * vmax, 1e-15);
  EXPECT_NEAR(actual(W0), 2 * std::sin(a / 2) * 0.008, 1e-15);
  // A 40 x 20 mm plate about its centre: the corners, sqrt(20^2 + 10^2) mm out, move by the bound.
  dem::MeshBody p = body("plate", shapes::plate(0.04, 0.02, 4, 2), {}, Vec3::Zero());
  p.set_state(Vec3::Zero(), Quat::Identity(), Vec3::Zero(), Vec3::Zero());
  const std::vector<Vec3> P0 = p.world_vertices();
  p.set_state(Vec3::Zero(), Quat(Eigen::AngleAxisd(a, Vec3::UnitZ())), Vec3::Zero(), Vec3::Zero());
  double moved = 0;
  for (size_t k = 0; k < P0.size(); ++k) moved = std::max(moved, (p.world_vertices()[k] - P0[k]).norm());
  EXPECT_NEAR(moved, 2 * std::sin(a / 2) * std::hypot(0.02, 0.01), 1e-15);
  EXPECT_NEAR(p.max_displacement_since(Vec3::Zero(), Quat::Identity()), moved, 1e-15);
}

// MeshWalls::update asks for a new binning exactly when some vertex has moved more than the drift
// since the last one: checked against that definition step by step (every vertex against its binned
// place) for a punch that translates, turns and tumbles, the bound deciding most steps without
// placing the body.
TEST(MeshWalls, MovingMeshRebinnedExactlyWhenAVertexDriftedTooFar) {
  for (const Vec3 omega : {Vec3(0, 0, 0), Vec3(0, 0, 3.0), Vec3(2.0, -1.0, 0.5)}) {
    dem::MeshMotion motion;
    motion.kind = dem::MeshMotion::Kind::Constant;
    motion.velocity = Vec3(0.02, -0.01, -0.15);
    motion.omega = omega;
    const dem::TriMesh cyl = shapes::cylinder(0.008, 0.02, 64, true, true);
    dem::CellGrid grid;
    grid.setup(Vec3(-0.05, -0.05, -0.05), Vec3(0.05, 0.05, 0.05), 2.9e-3, 100000);
    dem::MeshWalls walls;
    walls.bodies().push_back(body("punch", cyl, motion, Vec3(0, 0, 0.01)));
    const double drift = 2e-4;
    std::vector<Vec3> at_bin;
    int rebinned = 0;
    for (int k = 0; k < 3000; ++k) {
      const double t = k * 1e-5;
      const bool need = walls.update(t, drift, grid, 1);
      const auto& W = walls.bodies()[0].world_vertices();
      bool expect = at_bin.empty();
      for (size_t v = 0; v < at_bin.size() && !expect; ++v) expect = (W[v] - at_bin[v]).squaredNorm() > drift * drift;
      ASSERT_EQ(need, expect) << "step " << k << " omega " << omega.transpose();
      if (need) walls.bin(grid, 1.65e-3, 1), at_bin = W, ++rebinned;
    }
    // 0.15 m/s for 30 ms: 4.5 mm, a 0.2 mm drift every 1.3 ms or sooner
    EXPECT_GE(rebinned, 22) << "omega " << omega.transpose();
  }
}

// The bins against their definition, cell by cell: triangle g is in every cell of its bounding box
// grown by the margin whose centre lies within margin + half the cell diagonal of it, by the exact
// closest-point test alone (bin() decides most cells by the triangle's bounding sphere, which must
// not change a single bin). A turning cylinder at several poses and a soup of random triangles,
// large ones across many cells and slivers among them.
TEST(MeshWalls, BinsAreTheExactTestsCells) {
  dem::CellGrid grid;
  grid.setup(Vec3(-0.03, -0.03, -0.03), Vec3(0.03, 0.03, 0.03), 2.9e-3, 10000);
  const double margin = 1.65e-3, reach = margin + 0.5 * std::sqrt(3.0) * grid.h;
  // How the cells of the bounding boxes lie about each triangle's bounding sphere (centroid q,
  // radius rb): within reach of q, beyond reach + rb, or in the shell between (the exact test's).
  size_t inside = 0, outside = 0, shell = 0;
  // Cell by cell over the whole grid, every triangle in order: its bounding box in cell indices
  // (grown by the margin, clamped to the grid), then the exact test.
  auto exact_bins = [&](const dem::MeshBody& b) {
    const auto& W = b.world_vertices();
    const int n[3] = {grid.nx, grid.ny, grid.nz};
    std::vector<std::array<int, 6>> box(b.triangles());
    for (size_t g = 0; g < b.triangles(); ++g)
      for (int d = 0; d < 3; ++d) {
        const auto& tri = b.mesh().tris[g];
        const double lo = std::min({W[tri[0]][d], W[tri[1]][d], W[tri[2]][d]}) - margin;
        const double hi = std::max({W[tri[0]][d], W[tri[1]][d], W[tri[2]][d]}) + margin;
        box[g][d] = std::clamp(static_cast<int>(std::floor((lo - grid.lo[d]) / grid.h)), 0, n[d] - 1);
        box[g][3 + d] = std::clamp(static_cast<int>(std::floor((hi - grid.lo[d]) / grid.h)), 0, n[d] - 1);
      }
    std::vector<std::vector<uint32_t>> layer(grid.nz);  // the triangles whose box spans layer iz, in order
    for (uint32_t g = 0; g < b.triangles(); ++g)
      for (int iz = box[g][2]; iz <= box[g][5]; ++iz) layer[iz].push_back(g);
    std::vector<uint32_t> start(1, 0), items;
    for (int iz = 0; iz < grid.nz; ++iz)
      for (int iy = 0; iy < grid.ny; ++iy)
        for (int ix = 0; ix < grid.nx; ++ix) {
          const int at[3] = {ix, iy, iz};
          const Vec3 centre = grid.lo + grid.h * Vec3(ix + 0.5, iy + 0.5, iz + 0.5);
          for (uint32_t g : layer[iz]) {
            bool in_box = true;
            for (int d = 0; d < 3; ++d) in_box &= at[d] >= box[g][d] && at[d] <= box[g][3 + d];
            if (!in_box) continue;
            const double to_q = (centre - b.world_centroid(g)).norm();
            ++(to_q <= reach ? inside : to_q > reach + b.bounding_radius(g) ? outside : shell);
            const auto& tri = b.mesh().tris[g];
            if (dem::closest_on_triangle(centre, W[tri[0]], W[tri[1]], W[tri[2]]).dist2 <= reach * reach)
              items.push_back(g);
          }
          start.push_back(static_cast<uint32_t>(items.size()));
        }
    return std::make_pair(start, items);
  };
  auto check = [&](dem::MeshWalls& w, const char* what) {
    inside = outside = shell = 0;
    for (int threads : {1, 2}) {
      w.bin(grid, margin, threads);
      const auto [start, items] = exact_bins(w.bodies()[0]);
      ASSERT_EQ(w.bin_start(), start) << what << ", " << threads << " threads";
      ASSERT_EQ(w.bin_items(), items) << what << ", " << threads << " threads";
    }
    // All three kinds of cell occur, so each of bin()'s branches was held to the exact test.
    EXPECT_GT(inside, 0u) << what;
    EXPECT_GT(outside, 0u) << what;
    EXPECT_GT(shell, 0u) << what;
    std::printf("%s: %zu cells within reach of the centroid, %zu beyond reach + radius, %zu between\n", what, inside / 2,
                outside / 2, shell / 2);
  };

  dem::MeshMotion turning;
  turning.kind = dem::MeshMotion::Kind::Constant;
  turning.velocity = Vec3(0.05, -0.02, -0.15);
  turning.omega = Vec3(0.3, 0.0, 2.0);
  dem::MeshWalls cyl;
  cyl.bodies().push_back(body("punch", shapes::cylinder(0.008, 0.02, 400, true, true), turning, Vec3(0, 0, 0.01)));
  for (double t : {0.0, 0.013, 0.037}) {
    cyl.update(t, 2e-4, grid, 1);
    check(cyl, "cylinder");
  }

  dem::TriMesh soup;
  Rng rng(7);
  for (int k = 0; k < 600; ++k) {
    const Vec3 c(rng.uniform(-0.025, 0.025), rng.uniform(-0.025, 0.025), rng.uniform(-0.025, 0.025));
    const double size = k % 3 == 0 ? 0.02 : k % 3 == 1 ? 0.004 : 0.001;
    const uint32_t v = static_cast<uint32_t>(soup.vertices.size());
    for (int i = 0; i < 3; ++i)
      soup.vertices.push_back(c + size * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
    if (k % 5 == 0) soup.vertices.back() = soup.vertices[v] + 1e-3 * (soup.vertices[v + 1] - soup.vertices[v]);  // a sliver
    soup.tris.push_back({v, v + 1, v + 2});
  }
  soup.finalize();
  dem::MeshWalls w;
  w.bodies().push_back(body("soup", soup));
  w.update(0.0, 2e-4, grid, 1);
  check(w, "random triangles");
}
