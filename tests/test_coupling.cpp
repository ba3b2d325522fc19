// Mechanism-DEM coupling (coupling/): the coupled path reproduces a DEM-only prescribed motion,
// Newton's third law holds across it, and results converge as the coupling interval shrinks.
#include <gtest/gtest.h>

#include "coupling.h"
#include "helpers.h"
#include "mesh_shapes.h"
#include "free_body_driver.h"
#include "planter_driver.h"
#include "factories.h"
#include "tri_closest.h"

using namespace dibble;
using namespace dibble::testing;

namespace {
const auto soil = material("soil", 2.84e6, 0.42, 1452);
const models::ParamValues law{{"restitution", 0.45}, {"friction", 0.5}};

// A plate translating at constant velocity, as a mechanism.
class BladeDriver : public coupling::Driver {
 public:
  BladeDriver(Vec3 x0, Vec3 v) : x0_(x0), v_(v) {}
  std::vector<coupling::CoupledBody> bodies() const override {
    dem::TriMesh m = dem::shapes::plate(0.02, 0.02, 4, 4);
    m.transform(1, Vec3::UnitY(), M_PI / 2, Vec3::Zero());  // normal along x
    return {{"blade", m, 1}};
  }
  coupling::BodyState state(int) const override { return {x0_ + v_ * t_, coupling::Quat::Identity(), v_, Vec3::Zero()}; }
  Vec3 com(int) const override { return x0_ + v_ * t_; }
  void apply_load(int, const Vec3& f, const Vec3&) override { applied_ += f; }
  void step(double dt) override { t_ += dt; }
  double time() const override { return t_; }
  std::vector<double> save_state() const override { return {t_, applied_.x(), applied_.y(), applied_.z()}; }
  void load_state(const std::vector<double>& s) override { t_ = s[0], applied_ = Vec3(s[1], s[2], s[3]); }
  Vec3 applied_ = Vec3::Zero();

 private:
  Vec3 x0_, v_;
  double t_ = 0;
};

void cloud(dem::System& sys, Vec3 centre, int n, double r) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        sys.particles().add(centre + 2.2 * r * Vec3(i - 0.5 * (n - 1), j - 0.5 * (n - 1), k - 0.5 * (n - 1)), Vec3::Zero(), r,
                            0, soil.density);
}
}  // namespace

// The same blade motion through the coupled path (External body, poses interpolated over N DEM
// steps) and as a DEM-only constant motion: the same forces on the particles.
TEST(Coupling, PrescribedBladeMatchesDemOnlyRun) {
  const Vec3 x0(-0.02, 0, 0), v(0.3, 0, 0.02);
  auto run_dem = [&] {
    auto sys = make_system(soil, hm(), law, 2e-6, Vec3::Zero(), rigid(), 1, false, 0.1);
    dem::TriMesh m = BladeDriver(x0, v).bodies()[0].mesh;
    for (Vec3& p : m.vertices) p += x0;
    dem::MeshMotion mo;
    mo.kind = dem::MeshMotion::Kind::Constant;
    mo.velocity = v;
    sys->mesh_bodies().emplace_back("blade", m, 1, x0, mo);
    cloud(*sys, Vec3(0, 0, 0), 4, 1e-3);
    std::vector<Vec3> f;
    sys->prepare();
    for (int k = 0; k < 60000; ++k) sys->step(), f.push_back(sys->mesh_bodies()[0].load.force);
    return f;
  };
  auto run_coupled = [&](int N) {
    auto sys = make_system(soil, hm(), law, 2e-6, Vec3::Zero(), rigid(), 1, false, 0.1);
    BladeDriver d(x0, v);
    coupling::Coupling c(*sys, d, {N, 0.0, false, 1.0});
    cloud(*sys, Vec3(0, 0, 0), 4, 1e-3);
    std::vector<Vec3> f;
    c.before_step(*sys);
    sys->prepare();
    for (int k = 0; k < 60000; ++k) {
      c.before_step(*sys);
      sys->step();
      c.after_step(*sys);
      f.push_back(sys->mesh_bodies()[0].load.force);
    }
    return f;
  };
  const auto ref = run_dem();
  double peak = 0;
  for (const Vec3& x : ref) peak = std::max(peak, x.norm());
  ASSERT_GT(peak, 1e-3);  // the blade hit the cloud
  for (int N : {1, 5}) {
    const auto f = run_coupled(N);
    double d = 0;
    for (size_t k = 0; k < ref.size(); ++k) d = std::max(d, (f[k] - ref[k]).norm());
    EXPECT_LT(d, 1e-7 * peak) << "N = " << N;  // round-off of interpolated poses, grown by the contact cascade
  }
}

namespace {
dem::TriMesh cup_mesh() {
  dem::TriMesh m = dem::shapes::box(Vec3(0.06, 0.05, 0.12), 0.02, true, true);
  m.transform(1, Vec3::UnitZ(), 0, Vec3(0, 0, -0.06));
  return m;
}
dem::TriMesh jaw_mesh() {
  dem::TriMesh m = dem::shapes::duckbill_jaw(dem::shapes::DuckbillSize{}, +1);
  m.transform(1, Vec3::UnitZ(), 0, Vec3(-0.03, 0, 0));
  return m;
}
std::vector<mechanism::Triangle> tris(const dem::TriMesh& m) {
  std::vector<mechanism::Triangle> t;
  for (size_t k = 0; k < m.size(); ++k) t.push_back({m.corner(k, 0), m.corner(k, 1), m.corner(k, 2)});
  return t;
}
// One cup, R = 0.15 m, the tip lowest at z = 0, starting 14 deg before the lowest point.
mechanism::PlanterSpec small_planter() {
  mechanism::PlanterSpec s;
  s.drive = mechanism::resolve_drive({0.15, 1.57, std::nullopt, 1.068});
  s.cups = 1;
  s.axle_height = 0.15 + 0.12 + 0.1;
  s.phase0 = -0.25;
  const auto fd = mechanism::default_frame_and_disc(s.drive.radius);
  s.frame = fd.frame, s.disc = fd.disc;
  s.cup = mechanism::mass_properties(tris(cup_mesh()), 7850, 0.002);
  s.jaw = mechanism::mass_properties(tris(jaw_mesh()), 7850, 0.002);
  s.gravity = Vec3::Zero();
  return s;
}

struct PlanterRun {
  Vec3 particle_momentum, dem_impulse, applied_impulse, pending;
  Vec3 final_force;      // on the bodies, at the last step
  double drive_impulse;  // integral of the drive torque over the run [N m s]
  double motor_work = 0;   // integral of the drive and draft power [J]
  double mech_ke0 = 0, mech_ke1 = 0, soil_ke0 = 0, soil_ke1 = 0;
  dem::System::EnergyBook soil0, soil1;
};

// The planter's tip descends into a free cloud of particles (no gravity) and passes its lowest point.
PlanterRun planter_through_cloud(int N, double end = 0.2) {
  auto sys = make_system(soil, hm(), law, 1e-5, Vec3::Zero(), rigid(), 1, false, 1.0);
  sys->set_track_energy(true);
  mechanism::Planter planter(small_planter());
  coupling::PlanterDriver driver(planter, cup_mesh(), jaw_mesh(), 1);
  coupling::Coupling c(*sys, driver, {N, 0.0, false, 1.0});
  cloud(*sys, Vec3(0.036, 0, -0.006), 5, 1.5e-3);  // under the descending tip
  c.before_step(*sys);
  sys->prepare();
  PlanterRun r{};
  r.mech_ke0 = planter.kinetic_energy(), r.soil_ke0 = sys->kinetic_energy(), r.soil0 = sys->energy();
  double p_prev = planter.loads().total_power;
  const int steps = static_cast<int>(end / 1e-5 / N) * N;
  for (int k = 0; k < steps; ++k) {
    c.before_step(*sys);
    sys->step();
    c.after_step(*sys);
    if (k % N == 0) {
      r.drive_impulse += planter.loads().drive_torque * N * 1e-5;
      r.motor_work += 0.5 * (p_prev + planter.loads().total_power) * N * 1e-5;  // trapezoid between interval starts
      p_prev = planter.loads().total_power;
    }
  }
  r.motor_work += 0.5 * (p_prev + planter.evaluate().total_power) * N * 1e-5;  // up to the final state
  r.mech_ke1 = planter.kinetic_energy(), r.soil_ke1 = sys->kinetic_energy(), r.soil1 = sys->energy();
  const auto& p = sys->particles();
  r.particle_momentum = Vec3::Zero();
  for (size_t i = 0; i < p.size(); ++i) r.particle_momentum += p.m[i] * p.v[i];
  r.dem_impulse = r.applied_impulse = r.pending = r.final_force = Vec3::Zero();
  for (int b = 0; b < 3; ++b) {
    r.final_force += sys->mesh_bodies()[c.body_index(b)].load.force;
    r.dem_impulse += c.dem_impulse()[b];
    r.applied_impulse += c.applied_impulse()[b];
    r.pending += c.interval_loads()[b].force * N * 1e-5;
  }
  return r;
}
}  // namespace

// Newton's third law across the coupling: what the particles gained is minus what the bodies got
// from the DEM, and that is what was passed to the mechanism (plus the last interval, pending).
// Velocity Verlet gives the particles p_n = dt sum_1^n F_k - dt/2 F_n (F_0 = 0): the last force
// counts half.
TEST(Coupling, ImpulseBalanceAcrossTheCoupling) {
  const PlanterRun r = planter_through_cloud(5);
  ASSERT_GT(r.particle_momentum.norm(), 1e-5);  // the jaws hit the cloud
  const Vec3 expect = -r.dem_impulse + 0.5 * 1e-5 * r.final_force;
  EXPECT_LT((r.particle_momentum - expect).norm(), 1e-9 * r.particle_momentum.norm());
  EXPECT_LT((r.applied_impulse + r.pending - r.dem_impulse).norm(), 1e-12 * r.dem_impulse.norm());
}

// Energy across the coupling: the motors' work (spindle drive and draft) equals the change of the
// planter's and the soil's kinetic energy plus the soil's stored and dissipated energy. The soil's
// own balance holds to 1 %. The mechanism feels the soil one coupling interval late, so its view
// of the jaws' work on the soil converges with the interval: measured 1.0 % off at N = 1, 5 % at
// N = 5, 22 % at N = 20 (asserted: 2 % at N = 1, and N = 5 worse than N = 1).
TEST(Coupling, MotorWorkIsKineticChangePlusDissipation) {
  double gap_n5 = 0;
  for (int n : {5, 1}) {
    const PlanterRun r = planter_through_cloud(n);
    const double jaws_on_soil = r.soil1.boundary_work - r.soil0.boundary_work;  // DEM side
    const double soil_gain = (r.soil_ke1 - r.soil_ke0) + (r.soil1.stored - r.soil0.stored) +
                             (r.soil1.dissipated - r.soil0.dissipated) + (r.soil1.released - r.soil0.released);
    const double mech_gain = r.mech_ke1 - r.mech_ke0;
    const double gap = r.motor_work - (mech_gain + soil_gain);
    std::printf("N = %d: motor work %.6e J = planter dKE %.6e + soil dKE %.3e + stored %.3e + dissipated %.4e "
                "%+.3e (jaws on soil %.4e J)\n",
                n, r.motor_work, mech_gain, r.soil_ke1 - r.soil_ke0, r.soil1.stored - r.soil0.stored,
                r.soil1.dissipated - r.soil0.dissipated, gap, jaws_on_soil);
    ASSERT_GT(jaws_on_soil, 1e-5);
    EXPECT_NEAR(jaws_on_soil, soil_gain, 0.01 * jaws_on_soil);
    if (n == 5) gap_n5 = gap;
    else {
      EXPECT_LT(std::fabs(gap), 0.02 * jaws_on_soil);
      EXPECT_LT(std::fabs(gap), std::fabs(gap_n5));
    }
  }
}

// The drive's torque impulse converges as the coupling interval shrinks: N = 5 is closer to
// N = 1 than N = 20 is.
TEST(Coupling, ResultsConvergeAsTheIntervalShrinks) {
  const PlanterRun a = planter_through_cloud(1), b = planter_through_cloud(5), c = planter_through_cloud(20);
  std::printf("drive torque impulse: N=1 %.6e, N=5 %.6e, N=20 %.6e N m s\n", a.drive_impulse, b.drive_impulse,
              c.drive_impulse);
  ASSERT_GT(std::fabs(a.drive_impulse), 0);
  EXPECT_LT(std::fabs(b.drive_impulse - a.drive_impulse), std::fabs(c.drive_impulse - a.drive_impulse));
  EXPECT_LT(std::fabs(b.drive_impulse - a.drive_impulse), 0.05 * std::fabs(a.drive_impulse));
}

// A free rigid body (a closed 24 mm steel-free "soil-density" cube) dropped onto a particle bed
// comes to rest, and the bed then carries exactly its weight.
TEST(Coupling, FreeBodyComesToRestOnTheBed) {
  auto sys = make_system(soil, hm(), {{"restitution", 0.3}, {"friction", 0.5}}, 2e-5, Vec3(0, 0, -9.81), rigid(), 1,
                         false, 0.1);
  // A bed: 3 layers of a 2 mm lattice in a 30 mm box of planar walls.
  for (const auto& [p, n] : std::vector<std::pair<Vec3, Vec3>>{{Vec3(0, 0, 0), Vec3::UnitZ()},
                                                               {Vec3(-0.015, 0, 0), Vec3::UnitX()},
                                                               {Vec3(0.015, 0, 0), -Vec3::UnitX()},
                                                               {Vec3(0, -0.015, 0), Vec3::UnitY()},
                                                               {Vec3(0, 0.015, 0), -Vec3::UnitY()}}) {
    dem::PlaneWall w;
    w.point = p, w.normal = n, w.material = 1;
    sys->walls().push_back(w);
  }
  for (int i = 0; i < 14; ++i)
    for (int j = 0; j < 14; ++j)
      for (int k = 0; k < 3; ++k)
        sys->particles().add(Vec3(-0.013 + 0.002 * i, -0.013 + 0.002 * j, 0.001 + 0.002 * k), Vec3::Zero(), 0.00099, 0,
                             soil.density);
  dem::TriMesh cube = dem::shapes::box(Vec3(0.024, 0.024, 0.012), 0.004);
  std::vector<mechanism::Triangle> t;
  for (size_t k = 0; k < cube.size(); ++k) t.push_back({cube.corner(k, 0), cube.corner(k, 1), cube.corner(k, 2)});
  const mechanism::MassProps mp = mechanism::mass_properties(t, 2000, 0);  // solid, 2000 kg/m^3
  mechanism::FreeBody body(mp, Vec3(0.0005, 0.0003, 0.006 + 0.006 + 0.003), Vec3(0, 0, -9.81));
  coupling::FreeBodyDriver driver(body, "cube", cube, 1);
  coupling::Coupling c(*sys, driver, {5, 0.0, false, 1.0});
  c.before_step(*sys);
  sys->prepare();
  for (int k = 0; k < 30000; ++k) {  // 0.6 s
    c.before_step(*sys);
    sys->step();
    c.after_step(*sys);
  }
  const double weight = mp.mass * 9.81;
  EXPECT_LT(body.velocity().norm(), 1e-3);
  EXPECT_NEAR(c.interval_loads()[0].force.z(), weight, 0.02 * weight);
  EXPECT_LT(std::hypot(c.interval_loads()[0].force.x(), c.interval_loads()[0].force.y()), 0.02 * weight);
  std::printf("free body: support %.6f N, weight %.6f N, speed %.2e m/s, COM z %.5f m\n", c.interval_loads()[0].force.z(),
              weight, body.velocity().norm(), body.position().z());
}

namespace {
// A horizontal 20 mm plate standing still at height z, as an idle mechanism.
class ShelfDriver : public coupling::Driver {
 public:
  explicit ShelfDriver(double z) : x_(0, 0, z) {}
  std::vector<coupling::CoupledBody> bodies() const override { return {{"shelf", dem::shapes::plate(0.02, 0.02, 2, 2), 1}}; }
  coupling::BodyState state(int) const override { return {x_, coupling::Quat::Identity(), Vec3::Zero(), Vec3::Zero()}; }
  Vec3 com(int) const override { return x_; }
  void apply_load(int, const Vec3&, const Vec3&) override {}
  void step(double dt) override { t_ += dt; }
  double time() const override { return t_; }
  std::vector<double> save_state() const override { return {t_}; }
  void load_state(const std::vector<double>& s) override { t_ = s[0]; }

 private:
  Vec3 x_;
  double t_ = 0;
};

struct ShelfRun {
  std::vector<double> z;       // the particle's height after each step
  double max_load = 0;         // largest |force| on the shelf before the start [N]
  double load_z_before = 0;    // the shelf's vertical load just before the start [N]
  long overlapping = -1;
  std::string summary;
};

// One 1 mm particle released at rest at z0 over a floor, the shelf at height zs; the planter
// starts at 0.1 s; `steps` steps of 2e-5 s.
ShelfRun shelf_run(double z0, double zs, bool idle_contacts, int steps) {
  auto sys = make_system(soil, hm(), {{"restitution", 0.3}, {"friction", 0.5}}, 2e-5, Vec3(0, 0, -9.81), rigid(), 1,
                         false, 0.1);
  sys->walls().push_back(floor_wall());
  ShelfDriver d(zs);
  coupling::CouplingSettings s{5, 0.1, false, 1.0};
  s.idle_contacts = idle_contacts;
  coupling::Coupling c(*sys, d, s);
  sys->particles().add(Vec3(0.001, 0.002, z0), Vec3::Zero(), 0.001, 0, soil.density);
  ShelfRun r;
  c.before_step(*sys);
  sys->prepare();
  for (int k = 0; k < steps; ++k) {
    c.before_step(*sys);
    sys->step();
    c.after_step(*sys);
    r.z.push_back(sys->particles().x[0].z());
    if (sys->time() < 0.1 - 1e-9) {
      r.max_load = std::max(r.max_load, sys->mesh_bodies()[0].load.force.norm());
      r.load_z_before = sys->mesh_bodies()[0].load.force.z();
    }
  }
  r.overlapping = c.overlapping_at_start();
  r.summary = c.summary();
  return r;
}
}  // namespace

// Before coupling.start_time the planter's bodies take no contacts (coupling.idle_planter =
// "absent", the default): a particle released over the idle shelf falls through it in free fall,
// z = z0 - g t^2 / 2, and the shelf feels nothing; from the start the bodies take contacts and the
// particles overlapping them then are counted. With "present" the shelf carries the particle's weight.
TEST(Coupling, IdlePlanterTakesNoContactsUntilItStarts) {
  const double g = 9.81, dt = 2e-5, z0 = 0.03, zs = 0.02, m = soil.density * 4.0 / 3.0 * M_PI * 1e-9;
  const ShelfRun absent = shelf_run(z0, zs, false, 3000);  // 0.06 s: past the shelf (0.045 s), above the floor
  for (int k : {1000, 2249, 2999}) {  // t = 0.02, 0.045, 0.06 s
    const double t = (k + 1) * dt;
    EXPECT_NEAR(absent.z[k], z0 - 0.5 * g * t * t, 1e-6 * z0) << "t = " << t;
  }
  EXPECT_LT(absent.z.back(), zs - 0.002);  // a diameter below the shelf
  EXPECT_EQ(absent.max_load, 0.0);
  EXPECT_EQ(absent.overlapping, -1);       // not started yet

  const ShelfRun started = shelf_run(z0, zs, false, 10000);  // 0.2 s: resting on the floor at the start
  EXPECT_NEAR(started.z.back(), 0.001, 1e-5);
  EXPECT_EQ(started.overlapping, 0);
  EXPECT_NE(started.summary.find("take contacts from t = 0.1"), std::string::npos) << started.summary;

  const ShelfRun present = shelf_run(z0, zs, true, 4900);  // resting on the shelf just before the start
  EXPECT_NEAR(present.z.back(), zs + 0.001, 1e-5);
  EXPECT_NEAR(present.load_z_before, -m * g, 0.02 * m * g);
  EXPECT_EQ(present.overlapping, -1);      // never switched: on from t = 0

  // The shelf cut through the resting particle's middle when it switches on: one particle overlaps.
  const ShelfRun inside = shelf_run(0.001, 0.001, false, 5100);
  EXPECT_EQ(inside.overlapping, 1);
  EXPECT_NE(inside.summary.find("1 particles overlap them"), std::string::npos) << inside.summary;
}

// The fill factory places soil where an idle (contact-free) body stands, and no particle on the
// surface of one that takes contacts: a 40 mm box filled around a 20 mm closed cube.
TEST(Coupling, FillGoesThroughAnIdleBodyOnly) {
  auto fill = [](bool contacts) {
    auto sys = make_system(soil, hm(), law, 2e-5, Vec3::Zero(), rigid(), 1, false, 0.1);
    sys->mesh_bodies().emplace_back("cube", dem::shapes::box(Vec3(0.02, 0.02, 0.02), 0.005), 1, Vec3::Zero());
    sys->mesh_bodies().back().set_contacts(contacts);
    dem::FactorySpec f;
    f.name = "soil", f.type = "fill", f.lo = Vec3::Constant(-0.02), f.hi = Vec3::Constant(0.02);
    f.packing_fraction = 0.3, f.radius.r_min = f.radius.r_max = 0.001;
    dem::Factory(f).insert(*sys);
    const dem::MeshBody& b = sys->mesh_bodies()[0];
    long on_surface = 0;  // centres within a radius of the cube's faces
    for (const Vec3& x : sys->particles().x) {
      double d2 = 1;
      for (const auto& t : b.mesh().tris)
        d2 = std::min(d2, dem::closest_on_triangle(x, b.world_vertices()[t[0]], b.world_vertices()[t[1]], b.world_vertices()[t[2]]).dist2);
      on_surface += d2 < 1e-6;
    }
    return std::pair{on_surface, static_cast<long>(sys->particles().size())};
  };
  const auto [idle, all_idle] = fill(false);
  const auto [on, all_on] = fill(true);
  // The shell within 1 mm of the cube's surface: inside 20^3 - 18^3 mm^3, outside the faces 6 x 20^2 x 1,
  // the edges 12 x 20 x pi / 4, the corners pi / 6 mm^3: 4,761 mm^3, 7.44 % of the 64,000 mm^3 region.
  EXPECT_NEAR(double(idle) / all_idle, 0.0744, 0.015);
  EXPECT_EQ(on, 0);
  std::printf("fill: %ld of %ld on the idle cube's surface, %ld of %ld with contacts\n", idle, all_idle, on, all_on);
}

// The distance to a body's surface (dem::MeshBody::surface_distance, which the overlap count at the
// start and the planting observer share): to a 20 mm plate in z = 0, above its face, beyond its edge
// (to the edge, by Pythagoras) and out of reach (+inf).
TEST(Coupling, SurfaceDistanceIsTheDistanceToTheNearestTriangle) {
  const dem::MeshBody b("plate", dem::shapes::plate(0.02, 0.02, 2, 2), 1, Vec3::Zero());
  EXPECT_NEAR(b.surface_distance(Vec3(0.003, -0.002, 0.005), 0.01), 0.005, 1e-15);
  EXPECT_NEAR(b.surface_distance(Vec3(0.013, 0.0, 0.004), 0.01), 0.005, 1e-15);  // (3, 4) mm from the edge x = 10 mm
  EXPECT_TRUE(std::isinf(b.surface_distance(Vec3(0.0, 0.0, 0.005), 0.005)));    // exactly at reach: not below it
  EXPECT_TRUE(std::isinf(b.surface_distance(Vec3(0.0, 0.0, 0.05), 0.01)));
}
