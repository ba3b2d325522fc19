// Energy bookkeeping: what the walls, bodies and the mechanism's motors put in equals the change of
// kinetic, potential and elastic energy plus what the effects report as dissipated.
#include <gtest/gtest.h>

#include <cstdio>

#include "coupling.h"
#include "helpers.h"
#include "mesh_shapes.h"

using namespace dibble;
using namespace dibble::testing;

namespace {
const auto soil = material("soil", 2.84e6, 0.42, 1452);

struct Book {
  double ke, pe, stored, work, diss;
  static Book of(const dem::System& s) {
    const auto& e = s.energy();
    return {s.kinetic_energy(), s.potential_energy(), e.stored, e.boundary_work, e.dissipated + e.released};
  }
  // boundary work - (d kinetic + d potential + d stored + dissipated) since `a`
  double residual(const Book& a) const {
    return (work - a.work) - ((ke - a.ke) + (pe - a.pe) + (stored - a.stored) + (diss - a.diss));
  }
};
}  // namespace

// A sphere hits a fixed floor at 1 m/s: the kinetic energy it loses is what the Hertz dashpot
// reports (to 0.2 %; measured 0.06 % with 50 steps per contact), and that is the (1 - e^2) of the
// impact energy that restitution e = 0.5 removes.
TEST(Energy, ImpactLossIsTheReportedDissipation) {
  auto sys = make_system(soil, hm(), {{"restitution", 0.5}, {"friction", 0.5}}, 2e-6);
  sys->set_track_energy(true);
  sys->walls().push_back(floor_wall());
  sys->particles().add(Vec3(0, 0, 1.05e-3), Vec3(0, 0, -1.0), 1e-3, 0, soil.density);
  sys->prepare();
  const Book a = Book::of(*sys);
  for (int k = 0; k < 4000; ++k) sys->step();
  const Book b = Book::of(*sys);
  ASSERT_GT(sys->particles().v[0].z(), 0.3);  // bounced, contact over
  EXPECT_EQ(b.stored, 0.0);
  EXPECT_NEAR(b.diss - a.diss, a.ke - b.ke, 2e-3 * (a.ke - b.ke));
  EXPECT_NEAR((b.diss - a.diss) / a.ke, 1 - 0.25, 0.02);  // e = 0.5 to the 2 % of the restitution tests
}

// A blade (a mesh plate at constant velocity) ploughs through a bonded, frictional bed with
// rolling friction under gravity; bonds break. Over the whole stretch the blade's work on the
// particles equals d(kinetic + potential + stored) + dissipated (+ broken bonds' energy) to 1.5 %
// (measured 0.7 %; the effects' estimates are first order in dt, the chattering rolling torque is
// counted a step late, see rolling_cdt.cpp).
TEST(Energy, BladeWorkOnABondedBedIsBalanced) {
  auto law = hm("cdt");
  law.push_back({models::Role::Bond, "parallel"});
  const models::ParamValues v{{"restitution", 0.4},           {"friction", 0.5},
                              {"rolling_friction", 0.2},      {"bond_normal_stiffness", 5e8},
                              {"bond_shear_stiffness", 3e8},  {"bond_normal_strength", 2e4},
                              {"bond_shear_strength", 2e4},   {"bond_time", 0.0},
                              {"bond_contact_radius", 1.05e-3}, {"bond_disc_radius", 5e-4}};
  auto sys = make_system(soil, law, v, 5e-6, Vec3(0, 0, -9.81), rigid(), 2, false, 0.1);
  sys->set_track_energy(true);
  for (const auto& [p, n] : std::vector<std::pair<Vec3, Vec3>>{{Vec3(0, 0, 0), Vec3::UnitZ()},
                                                               {Vec3(-0.012, 0, 0), Vec3::UnitX()},
                                                               {Vec3(0.012, 0, 0), -Vec3::UnitX()},
                                                               {Vec3(0, -0.006, 0), Vec3::UnitY()},
                                                               {Vec3(0, 0.006, 0), -Vec3::UnitY()},
                                                               {Vec3(0, 0, 0.02), -Vec3::UnitZ()}}) {  // a lid: breaking
                                                                                   // bonds fling particles
    dem::PlaneWall w;
    w.point = p, w.normal = n, w.material = 1;
    sys->walls().push_back(w);
  }
  for (int i = 0; i < 11; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k)
        sys->particles().add(Vec3(-0.01 + 2e-3 * i, -0.004 + 2e-3 * j, 1.0e-3 + 2e-3 * k), Vec3::Zero(), 1e-3, 0,
                             soil.density);
  dem::TriMesh blade = dem::shapes::box(Vec3(0.003, 0.02, 0.012), 0.004, false, false);  // a 3 mm thick blade
  blade.transform(1, Vec3::UnitZ(), 0, Vec3(-0.0125, 0, 0.0095));  // behind the bed, 3.5 mm above the floor
  dem::MeshMotion mo;
  mo.kind = dem::MeshMotion::Kind::Constant;
  mo.velocity = Vec3(0.2, 0, 0);
  sys->mesh_bodies().emplace_back("blade", blade, 1, Vec3(-0.0125, 0, 0.0095), mo);
  sys->prepare();
  const Book a = Book::of(*sys);
  for (int k = 0; k < 8000; ++k) sys->step();  // 40 ms: 8 mm of travel
  const Book b = Book::of(*sys);
  const double work = b.work - a.work;
  std::printf("blade work %.4e J = dKE %.3e + dPE %.3e + dstored %.3e + dissipated %.4e (bonds broken %ld, %.2e J); "
              "residual %.2e J\n",
              work, b.ke - a.ke, b.pe - a.pe, b.stored - a.stored, b.diss - a.diss, sys->bonds().broken(),
              sys->energy().released, b.residual(a));
  ASSERT_GT(work, 1e-5);
  ASSERT_GT(sys->bonds().broken(), 10);
  ASSERT_EQ(sys->lost(), 0);
  EXPECT_LT(std::fabs(b.residual(a)), 0.015 * work);
}
