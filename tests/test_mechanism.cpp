// The planter mechanism (mechanism/planter.h) against closed-form kinematics, statics by hand and
// the power balance, and the Bullet pitfalls it must avoid.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "mesh_io.h"
#include "mesh_shapes.h"
#include "scenario.h"
#include "planter.h"

using namespace dibble;
using namespace dibble::mechanism;

namespace {
// Steel shells 2 mm thick from the procedural geometry (what the scenario layer does).
MassProps shell(const dem::TriMesh& m, double thickness = 0.002) {
  std::vector<Triangle> t;
  for (size_t k = 0; k < m.size(); ++k) t.push_back({m.corner(k, 0), m.corner(k, 1), m.corner(k, 2)});
  return mass_properties(t, 7850, thickness);
}

PlanterSpec seed_spec(double lambda = 1.068, double omega = 1.57) {
  PlanterSpec s;
  s.drive = resolve_drive({0.3, omega, std::nullopt, lambda});  // R = 0.3 m
  s.cups = 3;
  s.axle_height = 0.5;
  const auto fd = default_frame_and_disc(s.drive.radius);
  s.frame = fd.frame;
  s.disc = fd.disc;
  dem::TriMesh cup = dem::shapes::box(Vec3(0.06, 0.05, 0.12), 0.02, true, true);  // an open square tube
  cup.transform(1, Vec3::UnitZ(), 0, Vec3(0, 0, -0.06));
  s.cup = shell(cup);
  dem::shapes::DuckbillSize d;
  dem::TriMesh jaw = dem::shapes::duckbill_jaw(d, +1);
  jaw.transform(1, Vec3::UnitZ(), 0, Vec3(-0.5 * d.depth, 0, 0));  // hinge line through the origin
  s.jaw = shell(jaw);
  s.jaw_length = d.length;
  s.jaw_depth = d.depth;
  s.cup_length = 0.12;
  return s;
}
}  // namespace

TEST(Mechanism, DriveRatioFromAnyTwo) {
  const Drive a = resolve_drive({0.3, 1.57, 0.3 * 1.57 / 1.068, 1.068});  // all four, consistent
  EXPECT_NEAR(a.lambda, 1.068, 1e-15);
  const Drive b = resolve_drive({std::nullopt, 1.57, 0.441, 1.068});
  EXPECT_NEAR(b.radius, 1.068 * 0.441 / 1.57, 1e-15);
  const Drive c = resolve_drive({0.3, std::nullopt, 0.441, 1.068});
  EXPECT_NEAR(c.omega, 1.068 * 0.441 / 0.3, 1e-14);
  try {
    resolve_drive({0.3, 1.57, 0.441, 1.2});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inconsistent input: lambda = 1.2 but R omega / v gives 1.068"),
              std::string::npos) << e.what();
  }
  EXPECT_THROW(resolve_drive({0.3, std::nullopt, std::nullopt, std::nullopt}), std::invalid_argument);
  EXPECT_THROW(resolve_drive({0.3, std::nullopt, std::nullopt, 1.0}), std::invalid_argument);
  EXPECT_THROW(resolve_drive({-0.3, 1.0, 1.0, std::nullopt}), std::invalid_argument);
}

// The closed tip of a cup follows the trochoid x = v t - R sin(omega t), z = -R cos(omega t) - L_d
// (about the axle) over a whole revolution.
TEST(Mechanism, TipFollowsTheTrochoid) {
  PlanterSpec s = seed_spec();
  Planter p(s);
  const double R = s.drive.radius, w = s.drive.omega, v = s.drive.speed, Ld = s.cup_length + s.jaw_length;
  const double dt = 1e-3;
  double worst = 0;
  const int steps = static_cast<int>(std::ceil(2 * M_PI / w / dt));
  for (int k = 0; k <= steps; ++k) {
    const double t = p.time();
    const Vec3 tip = p.tip(0);
    const Vec3 expect(v * t - R * std::sin(w * t), 0, s.axle_height - R * std::cos(w * t) - Ld);
    worst = std::max(worst, (tip - expect).norm());
    // The cup hangs vertical: its orientation stays the identity.
    ASSERT_LT(Eigen::AngleAxisd(p.body_orientation(Planter::cup_link(0))).angle(), 1e-12);
    p.step(dt);
  }
  EXPECT_LT(worst, 1e-6);
  std::printf("trochoid: largest tip deviation over a revolution %.2e m\n", worst);
}

// Horizontal tip speed v (1 - lambda) at the lowest point; travel in soil of depth H
// 2R |sin(phi0) - phi0 / lambda| with phi0 = acos(1 - H/R); plant spacing 2 pi R / (Z lambda).
TEST(Mechanism, LowestPointSpeedTravelInSoilAndSpacing) {
  for (double lambda : {1.0, 1.068, 1.3}) {
    PlanterSpec s = seed_spec(lambda);
    Planter p(s);
    const int cup = Planter::cup_link(0);
    const Vec3 vt = p.point_velocity(cup, p.tip(0));
    EXPECT_NEAR(vt.x(), s.drive.speed * (1 - lambda), 1e-12) << lambda;
    EXPECT_NEAR(vt.z(), 0, 1e-12);
    // Travel in soil: the soil surface H above the lowest tip point; cross it going down and up.
    const double R = s.drive.radius, H = 0.08;
    const double z_surface = p.tip(0).z() + H;
    Planter q(s);
    double z_prev = 0, x_prev = 0, x_in = 0, x_out = 0;
    const double dt = 1e-4;
    q.set_time(-0.8);
    for (int k = 0; k < 16000; ++k) {
      const Vec3 tip = q.tip(0);
      if (k > 0 && z_prev > z_surface && tip.z() <= z_surface)
        x_in = x_prev + (tip.x() - x_prev) * (z_prev - z_surface) / (z_prev - tip.z());
      if (k > 0 && z_prev < z_surface && tip.z() >= z_surface)
        x_out = x_prev + (tip.x() - x_prev) * (z_surface - z_prev) / (tip.z() - z_prev);
      z_prev = tip.z(), x_prev = tip.x();
      q.set_time(q.time() + dt);
    }
    const double phi0 = std::acos(1 - H / R);
    EXPECT_NEAR(std::fabs(x_out - x_in), 2 * R * std::fabs(std::sin(phi0) - phi0 / lambda), 1e-5) << lambda;
    // Spacing: where successive cups reach their lowest points.
    const double t1 = 2 * M_PI / s.drive.omega * (1.0 - 2.0 / 3.0);  // cup 2 (phase 240 deg) is next
    q.set_time(t1);
    EXPECT_NEAR(q.tip(2).x() - p.tip(0).x(), 2 * M_PI * R / (s.cups * lambda), 1e-12) << lambda;
  }
}

TEST(Mechanism, PrescribedJawsFollowTheCam) {
  PlanterSpec s = seed_spec();
  Planter p(s);
  double largest = 0;
  for (int k = 0; k < 4000; ++k) {
    for (int c = 0; c < s.cups; ++c)
      for (int side : {+1, -1}) ASSERT_NEAR(p.jaw_angle(c, side), s.cam.angle(p.cup_phase(c)), 1e-12);
    largest = std::max(largest, p.jaw_angle(0, +1));
    p.step(1e-3);
  }
  EXPECT_NEAR(largest, 25 * M_PI / 180, 1e-9);  // the standard cam's full opening
}

// Compliant jaw, gravity off, disc nearly still with the jaw in the closed dwell: a constant
// opening torque tau about the hinge swings the jaw about theta_eq = (tau - preload) / k, from 0 to
// 2 theta_eq (an undamped spring), with the period 2 pi sqrt(I_hinge / k).
TEST(Mechanism, CompliantJawOpensByTheSpringLaw) {
  PlanterSpec s = seed_spec();
  s.drive = resolve_drive({0.3, 1e-6, std::nullopt, 1.0});
  s.gravity = Vec3::Zero();
  s.mode = JawMode::Compliant;
  s.spring_stiffness = 2.0;
  s.spring_preload = 0.5;
  s.phase0 = M_PI;  // cup 0 at the top: cam closed
  Planter p(s);
  const int jaw = Planter::jaw_link(0, +1);
  const double tau = 0.9, theta_eq = (tau - s.spring_preload) / s.spring_stiffness;
  // A couple tau about the hinge axis (-y for the front jaw: opening is a turn about -y).
  const Vec3 couple = -tau * Vec3::UnitY();
  double max_theta = 0;
  const double I_h = [&] {  // inertia about the hinge axis
    const MassProps& m = s.jaw;
    const Vec3 r = m.com - m.com.dot(Vec3::UnitY()) * Vec3::UnitY();
    return m.inertia(1, 1) + m.mass * r.squaredNorm();
  }();
  const double period = 2 * M_PI * std::sqrt(I_h / s.spring_stiffness), dt = period / 2000;
  for (int k = 0; k < 2000; ++k) {  // one period
    p.apply_load(jaw, Vec3::Zero(), couple);
    p.step(dt);
    max_theta = std::max(max_theta, p.jaw_angle(0, +1));
  }
  EXPECT_NEAR(max_theta, 2 * theta_eq, 0.01 * theta_eq);
  EXPECT_LT(p.jaw_angle(0, +1), 0.02 * theta_eq);  // back on the cam after one period
}

TEST(Mechanism, MassPropertiesOfABox) {
  // Solid 0.2 x 0.1 x 0.05 box, steel: m = rho V, I_xx = m (b^2 + c^2) / 12 ...
  const dem::TriMesh box = dem::shapes::box(Vec3(0.2, 0.1, 0.05), 0.02);
  std::vector<Triangle> t;
  for (size_t k = 0; k < box.size(); ++k) t.push_back({box.corner(k, 0), box.corner(k, 1), box.corner(k, 2)});
  for (auto& tri : t)
    for (auto& v : tri) v += Vec3(1, 2, 3);  // away from the origin: the parallel-axis shift is exercised
  const MassProps m = mass_properties(t, 7850, 0);
  const double mass = 7850 * 0.2 * 0.1 * 0.05;
  EXPECT_NEAR(m.mass, mass, 1e-10 * mass);  // round-off: tetrahedra from an origin 3.7 m away
  EXPECT_NEAR((m.com - Vec3(1, 2, 3)).norm(), 0, 1e-10);
  EXPECT_NEAR(m.inertia(0, 0), mass * (0.01 + 0.0025) / 12, 1e-10 * mass);
  EXPECT_NEAR(m.inertia(2, 2), mass * (0.04 + 0.01) / 12, 1e-10 * mass);
  EXPECT_NEAR(m.inertia(0, 1), 0, 1e-12 * mass);
  // A closed surface as a 1 mm shell: the area x thickness.
  const MassProps s = mass_properties(t, 7850, 0.001);
  EXPECT_NEAR(s.mass, 7850 * 0.001 * 2 * (0.02 + 0.01 + 0.005), 1e-12);
  // An open shell cannot be a solid.
  const dem::TriMesh open = dem::shapes::box(Vec3(0.2, 0.1, 0.05), 0.02, true);
  std::vector<Triangle> o;
  for (size_t k = 0; k < open.size(); ++k) o.push_back({open.corner(k, 0), open.corner(k, 1), open.corner(k, 2)});
  for (auto& tri : o) std::swap(tri[1], tri[2]);  // inward-facing
  EXPECT_THROW(mass_properties(o, 7850, 0), std::invalid_argument);
}

// Statics with the mechanism (almost) at rest: a known force at a point of a jaw gives the hinge
// reaction and moment by hand, the spindle torque by virtual work (the disc turns the cups' hinges
// about the axle while the gear keeps the cups upright), and the draft.
TEST(Mechanism, StaticsByHand) {
  PlanterSpec s = seed_spec();
  s.drive = resolve_drive({0.3, 1e-9, std::nullopt, 1.0});
  s.phase0 = M_PI * 0.9;  // every cup in a cam dwell (slope 0)
  Planter p(s);
  const int jaw = Planter::jaw_link(0, +1);
  const Vec3 F(-35.0, 4.0, 60.0);                                   // soil on the jaw [N]
  const Vec3 point = p.body_position(jaw) + Vec3(-0.01, 0.005, -0.07);  // where it acts
  p.apply_load(jaw, F, (point - p.com(jaw)).cross(F));
  const PlanterLoads L = p.evaluate();
  const Vec3 g = s.gravity, hinge = p.body_position(jaw), c = p.com(jaw);
  const double mj = s.jaw.mass;
  const Vec3 Fh = -F - mj * g;
  const Vec3 Mh = -(point - hinge).cross(F) - (c - hinge).cross(mj * g);
  EXPECT_LT((L.hinge_force[0] - Fh).norm(), 1e-6 * Fh.norm());
  EXPECT_LT((L.hinge_moment[0] - Mh).norm(), 1e-6 * Mh.norm());
  // The hinge's own axis carries the cam torque: the joint torque, a second, independent value.
  EXPECT_NEAR(L.hinge_moment[0].dot(-Vec3::UnitY()), L.joint_torque[jaw], 1e-6 * Mh.norm());
  // Spindle torque: Q = sum over cups of y . ((hinge_k - axle) x load_k), plus the disc's weight.
  const Vec3 axle = p.body_position(1);
  double Q = Vec3::UnitY().dot((p.com(1) - axle).cross(s.disc.mass * g));
  for (int k = 0; k < s.cups; ++k) {
    Vec3 load = (s.cup.mass + 2 * mj) * g;
    if (k == 0) load += F;
    Q += Vec3::UnitY().dot((p.body_position(Planter::cup_link(k)) - axle).cross(load));
  }
  EXPECT_NEAR(L.drive_torque, -Q, 1e-6 * std::fabs(Q));
  EXPECT_NEAR(L.draft_force, -F.x(), 1e-6 * std::fabs(F.x()));
  // The hitch carries the weight of the whole planter minus the soil's push.
  double weight = 0;
  for (int l = 0; l < p.links(); ++l) weight += p.mass(l) * 9.81;
  EXPECT_NEAR(L.hitch_force.x(), L.draft_force, 1e-6 * std::fabs(F.x()));
  EXPECT_NEAR(L.hitch_force.z(), weight - F.z(), 1e-6 * weight);
  std::printf("statics: hinge force %.6f %.6f %.6f N, spindle torque %.6f N m\n", L.hinge_force[0].x(),
              L.hinge_force[0].y(), L.hinge_force[0].z(), L.drive_torque);
}

// Power balance while the planter runs with gravity, a soil-like load on a jaw, the jaws opening
// on the cam and spindle friction: drive + draft power = dKE/dt + dPE/dt - external power +
// friction loss, with dKE/dt and dPE/dt by central differences of the energies.
TEST(Mechanism, PowerBalance) {
  PlanterSpec s = seed_spec();
  s.spindle_friction = 0.3;
  s.hinge_friction = 0.05;
  Planter p(s);
  const int jaw = Planter::jaw_link(0, +1);
  const Vec3 F(-20, 3, 40), T(0.1, -0.2, 0.05);
  for (double t : {0.0, 0.05, 0.12, 0.3, 0.45}) {  // cup 0 at psi = 0 ... 40 deg: the cam rises and dwells
    const double h = 1e-5;
    auto energy = [&](double tt) {
      p.set_time(tt);
      return p.kinetic_energy() + p.potential_energy();
    };
    const double dE = (energy(t + h) - energy(t - h)) / (2 * h);
    p.set_time(t);
    p.apply_load(jaw, F, T);
    const PlanterLoads L = p.evaluate();
    const double P_ext = F.dot(p.com_velocity(jaw)) + T.dot(p.angular_velocity(jaw));
    double P_fric = s.spindle_friction * std::fabs(p.joint_velocity(1));
    for (int k = 0; k < s.cups; ++k)
      for (int side : {+1, -1}) P_fric += s.hinge_friction * std::fabs(p.joint_velocity(Planter::jaw_link(k, side)));
    const double lhs = L.total_power, rhs = dE - P_ext + P_fric;
    EXPECT_NEAR(lhs, rhs, 1e-6 * (std::fabs(lhs) + std::fabs(P_ext))) << "t = " << t;
    p.apply_load(jaw, -F, -T);  // evaluate() keeps loads until step(); take them off again
  }
}

// Bullet's defaults would distort the model: link damping 0.04 drags the links (a steady
// gravity-free rotation then needs drive torque), and the 100 rad/s coordinate-velocity clamp
// caps a fast disc. dibble sets damping 0 and lifts the clamp, so the torque is zero.
TEST(Mechanism, BulletDefaultsAreNeutralised) {
  for (double omega : {1.57, 150.0}) {
    PlanterSpec s = seed_spec(1.068, omega);
    s.gravity = Vec3::Zero();
    s.phase0 = M_PI;  // jaws of cup 0 in the closed dwell; check a moment when all cams dwell
    s.cam = Cam({{-0.1, 0.0}, {0.1, 0.0}});
    Planter ours(s);
    EXPECT_NEAR(ours.loads().drive_torque, 0, 1e-9) << omega;
    s.bullet_damping = 0.04;
    s.bullet_max_velocity = 100;
    Planter bullet(s);
    EXPECT_GT(std::fabs(bullet.loads().drive_torque), 1e-4) << omega;
  }
}

// A load applied for a step acts in that step only, whatever the step (no substep clearing).
TEST(Mechanism, AppliedLoadActsForExactlyOneStep) {
  PlanterSpec s = seed_spec();
  s.gravity = Vec3::Zero();
  Planter p(s);
  const double draft0 = p.loads().draft_force;
  p.apply_load(Planter::cup_link(1), Vec3(-50, 0, 0), Vec3::Zero());
  p.step(0.01);
  EXPECT_NEAR(p.loads().draft_force - draft0, 50, 1e-6);
  p.step(0.01);
  EXPECT_NEAR(p.loads().draft_force, draft0, 1e-6);
}

// CAD geometry: a jaw exported as STL and loaded as jaw_mesh gives the procedural jaw's mass,
// centre of mass and inertia (an open shell: area x thickness x density).
TEST(Mechanism, CadJawMeshGivesTheProceduralMassProperties) {
  const std::string dir = std::filesystem::temp_directory_path() / "dibble_mech_cad";
  std::filesystem::create_directories(dir);
  const std::string base = "[mechanism]\nlambda = 1.068\nomega = 1.57\nradius = 0.3\n";
  auto proc = dibble::app::load_scenario_text(base, "p.toml");
  dem::TriMesh jaw_mm = proc.mechanism->jaw_mesh;
  jaw_mm.transform(1000, Vec3::UnitZ(), 0, Vec3::Zero());  // as a CAD file in mm
  dem::save_mesh(jaw_mm, dir + "/jaw.stl", true);
  auto cad = dibble::app::load_scenario_text(base + "jaw_mesh = \"jaw.stl\"\nmesh_scale = 0.001\n", dir + "/c.toml", {}, dir);
  const MassProps &a = proc.mechanism->planter.jaw, &b = cad.mechanism->planter.jaw;
  EXPECT_NEAR(b.mass, a.mass, 1e-6 * a.mass);
  EXPECT_LT((b.com - a.com).norm(), 1e-8);
  EXPECT_LT((b.inertia - a.inertia).norm(), 1e-6 * a.inertia.norm());
  // And the planter built from it has the same drive torque.
  Planter pa(proc.mechanism->planter), pb(cad.mechanism->planter);
  EXPECT_NEAR(pb.loads().drive_torque, pa.loads().drive_torque, 1e-6 * std::fabs(pa.loads().drive_torque) + 1e-12);
}
