// A bed (random fill, identical in both) settled in a closed-bottom box mesh (triangles smaller than the particles, so contacts sit
// on faces, edges and vertices) matches the same bed in five planar walls: height within 1 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "scenario.h"

using namespace dibble;

namespace {
const char* kBed = R"(
[run]
end_time = 0.4
frame_interval = 0.0
progress_interval = 0.0
[time]
dt = 4.0e-5
impact_speed = 0.5
min_steps_per_contact = 5.0
[domain]
min = [-0.011, -0.011, -0.001]
max = [0.011, 0.011, 0.06]
skin = 0.0005
[[materials]]
name = "bed"
density = 1452.0
youngs_modulus = 2.84e6
poisson = 0.42
[[pairs]]
materials = ["bed", "bed"]
rolling = "cdt"
restitution = 0.45
friction = 0.4
rolling_friction = 0.3
[[factories]]
name = "fill"
type = "fill"
material = "bed"
region_min = [-0.009, -0.009, 0.001]
region_max = [0.009, 0.009, 0.04]
radius_min = 0.0009
radius_max = 0.0011
packing_fraction = 0.3
seed = 7
)";

const char* kPlanar = R"(
[[walls]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "bed"
[[walls]]
point = [-0.01, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
material = "bed"
[[walls]]
point = [0.01, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
material = "bed"
[[walls]]
point = [0.0, -0.01, 0.0]
normal = [0.0, 1.0, 0.0]
material = "bed"
[[walls]]
point = [0.0, 0.01, 0.0]
normal = [0.0, -1.0, 0.0]
material = "bed"
)";

const char* kMesh = R"(
[[bodies]]
name = "box"
material = "bed"
[[meshes]]
body = "box"
type = "box"
size = [0.02, 0.02, 0.05]
edge = 0.0015
open_top = true
translate = [0.0, 0.0, 0.025]
)";

struct Bed {
  double mean_z, top;
  size_t n;
};

Bed settle(const std::string& walls) {
  auto sc = app::load_scenario_text(std::string(kBed) + walls, "test");
  auto sim = app::build_simulation(sc, 1);
  auto& sys = sim->system();
  while (sys.time() < sc.run.end_time) sys.step();
  const auto& p = sys.particles();
  double z = 0;
  std::vector<double> tops;
  for (size_t i = 0; i < p.size(); ++i) z += p.x[i].z(), tops.push_back(p.x[i].z() + p.r[i]);
  // The surface: the 95th percentile of the particle tops (the single highest particle is one grain
  // perched or still rolling, half a diameter up or down with the packing's chance).
  std::sort(tops.begin(), tops.end());
  return {z / double(p.size()), tops[tops.size() * 95 / 100], p.size()};
}
}  // namespace

TEST(MeshBed, BoxMeshBedMatchesPlanarWalls) {
  const Bed plane = settle(kPlanar), mesh = settle(kMesh);
  ASSERT_EQ(plane.n, mesh.n);  // nothing escaped through the mesh
  std::printf("bed: planar mean z %.5f mm top %.5f mm; mesh mean z %.5f mm top %.5f mm\n", 1e3 * plane.mean_z,
              1e3 * plane.top, 1e3 * mesh.mean_z, 1e3 * mesh.top);
  // Bed height from the centroid (h = 2 z_mean for a uniform bed): a bulk measure. The surface is
  // rough on the grain scale, so it gets a looser bound.
  EXPECT_NEAR(2 * mesh.mean_z, 2 * plane.mean_z, 0.01 * 2 * plane.mean_z);
  EXPECT_NEAR(mesh.top, plane.top, 0.03 * plane.top);
  EXPECT_LT(plane.top, 0.03);  // it has settled (the random fill reached 40 mm)
}

// Mesh contacts keep the solver deterministic: two runs on 2 threads are bitwise identical.
TEST(MeshBed, TwoThreadRunsAreBitwiseIdentical) {
  auto run = [] {
    auto sc = app::load_scenario_text(std::string(kBed) + kMesh, "test", {"run.end_time=0.08"});
    auto sim = app::build_simulation(sc, 2);
    auto& sys = sim->system();
    while (sys.time() < sc.run.end_time) sys.step();
    std::vector<double> state;
    const auto& p = sys.particles();
    for (size_t i = 0; i < p.size(); ++i)
      for (int d = 0; d < 3; ++d) state.push_back(p.x[i][d]), state.push_back(p.w[i][d]);
    const auto& b = sys.mesh_bodies()[0];
    for (int d = 0; d < 3; ++d) state.push_back(b.load.force[d]), state.push_back(b.load_total.torque[d]);
    return state;
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
}

// The mesh and planar-wall contacts of a law with a lane form wait in a batch and are evaluated as
// vector instructions (MeshWalls::Batch, System::WallBatch); with the energy bookkeeping on, every
// contact is evaluated at once, contact by contact, through the law's apply(). Both give the same
// bits: the particles, the body's load, every triangle's force and the planar walls' loads, on 1 and
// on 2 threads, over a fall onto faces, edges and corners of the box and onto a tilted plate and a
// plane inside it.
const char* kPlate = R"(
[[walls]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "bed"
[[walls]]
point = [0.002, 0.001, 0.02]
normal = [0.3, 0.2, 1.0]
half_size = [0.004, 0.003]
material = "bed"
)";

TEST(MeshBed, BatchedWallContactsEqualContactByContact) {
  for (int threads : {1, 2}) {
    auto run = [threads](bool one_by_one, size_t& contacts, int& plate_steps) {
      auto sc = app::load_scenario_text(std::string(kBed) + kMesh + kPlate, "test", {"run.end_time=0.12"});
      auto sim = app::build_simulation(sc, threads);
      auto& sys = sim->system();
      sys.set_track_energy(one_by_one);
      contacts = 0;
      plate_steps = 0;
      while (sys.time() < sc.run.end_time) {
        sys.step();
        contacts += sys.wall_contacts();
        plate_steps += sys.wall_loads()[1].force.norm() > 0;
      }
      EXPECT_EQ(sys.lost(), 0) << "particles escaped";
      std::vector<double> state;
      const auto& p = sys.particles();
      for (size_t i = 0; i < p.size(); ++i)
        for (int d = 0; d < 3; ++d) state.push_back(p.x[i][d]), state.push_back(p.v[i][d]), state.push_back(p.w[i][d]);
      const auto& b = sys.mesh_bodies()[0];
      for (int d = 0; d < 3; ++d) state.push_back(b.load.force[d]), state.push_back(b.load_total.torque[d]);
      for (const auto& f : b.tri_force_total)
        for (int d = 0; d < 3; ++d) state.push_back(f[d]);
      for (size_t w = 0; w < sys.walls().size(); ++w)
        for (int d = 0; d < 3; ++d) state.push_back(sys.wall_loads()[w].force[d]), state.push_back(sys.wall_loads()[w].torque[d]);
      return state;
    };
    size_t ca = 0, cb = 0;
    int pa = 0, pb = 0;
    const auto a = run(true, ca, pa), b = run(false, cb, pb);
    EXPECT_GT(pa, 1000) << "the plate is hardly touched";
    EXPECT_GT(ca, 20000u) << "too few wall contacts to test anything";  // particle-steps in contact
    EXPECT_EQ(ca, cb);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double))) << threads << " thread(s)";
  }
}

// The pair loop's two ways (dem/loop_tuner.h: a branch per listed pair, or each row's touching
// pairs found first) over the fill falling into the planar box and settling (contacts start and
// end, about half of the listed pairs touch): the positions, velocities and spins after 0.1 s with
// each way forced and with the tuner choosing, on 1 and on 2 threads, are the same bits.
TEST(PairLoop, WaysGiveTheSameBits) {
  for (int threads : {1, 2}) {
    auto run = [&](int way, double& coordination) {
      auto sc = app::load_scenario_text(std::string(kBed) + kPlanar, "test", {"run.end_time=0.1"});
      auto sim = app::build_simulation(sc, threads);
      auto& sys = sim->system();
      sys.fix_pair_way(way);
      while (sys.time() < sc.run.end_time) sys.step();
      coordination = sys.coordination_number();
      std::vector<double> state;
      const auto& p = sys.particles();
      for (size_t i = 0; i < p.size(); ++i)
        for (int d = 0; d < 3; ++d) state.push_back(p.x[i][d]), state.push_back(p.v[i][d]), state.push_back(p.w[i][d]);
      return state;
    };
    double c0 = 0, c1 = 0, ct = 0;
    const auto a = run(0, c0), b = run(1, c1), t = run(-1, ct);
    EXPECT_GT(c0, 2.0) << "a bed with contacts";
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.size(), t.size());
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double))) << threads << " thread(s)";
    EXPECT_EQ(0, std::memcmp(a.data(), t.data(), a.size() * sizeof(double))) << threads << " thread(s)";
  }
}
