#pragma once
// The rotary duckbill planter as a Bullet multibody (btMultiBody, float64 build).
//
// Links (all one-degree-of-freedom joints, link index = joint index):
//   0            frame: prismatic along +x (travel) on the fixed world base, spindle axis at
//                height axle_height; driven at the forward speed v.
//   1            disc: revolute about +y on the frame, driven at omega.
//   2 + 3k       cup k: revolute about +y at radius R on the disc (phase 2 pi k / Z), held vertical
//                by a counter-rotation of the disc angle (the hanging-cup gear).
//   3 + 3k       front jaw (x >= 0) of cup k: hinge along its top outer edge at (+D/2, 0, -cup_length)
//   4 + 3k       rear jaw: hinge at (-D/2, 0, -cup_length); opening is positive for both jaws.
// Coordinates: x forward, y lateral (the spindle axis), z up; disc angle phi = omega t + phi0 and a
// cup at phase psi = phi + 2 pi k / Z has its hinge at (-R sin psi, 0, -R cos psi) from the axle, so
// psi = 0 is the lowest point and the tip follows the trochoid x = v t - R sin psi, z = -R cos psi - L.
//
// Dynamics. The frame, disc and cups are driven (their motion is imposed, as by the tractor, the
// drive and the gear); the jaws follow the cam either prescribed (stiff position control) or
// compliant (the cam only pushes them open; a preloaded spring closes them, so soil can push them
// further open). Joint torques come from the equation of motion tau = M(q) qdd + b(q, qd) with M
// and b taken from Bullet's articulated-body algorithm (computeAccelerationsArticulatedBodyAlgorithm:
// unit joint torques at rest give the columns of M^-1; the actual state with gravity and the
// applied loads and no joint torques gives -M^-1 b). Compliant jaws are integrated with
// semi-implicit Euler from M and b. No constraint solver is involved, so imposed motions are exact
// and the loads satisfy the power balance to round-off.
//
// Bullet pitfalls this avoids (tests in tests/test_mechanism.cpp): no btMultiBodyDynamicsWorld
// stepping, so external forces are not cleared by internal substeps (apply_load holds a load for
// one step()); link damping is set to 0 (Bullet's default 0.04 adds drag to the ABA) and the
// coordinate-velocity clamp (100 rad/s by default) raised out of reach; joint feedback (which counts
// user joint torques twice in Bullet 3.24) is not used: jaw hinge reactions come from the jaw's
// Newton-Euler equations.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cam.h"
#include "drive.h"
#include "mass_properties.h"

class btMultiBody;

namespace dibble::mechanism {

using Quat = Eigen::Quaterniond;

enum class JawMode { Prescribed, Compliant };

struct PlanterSpec {
  Drive drive;                 // R, omega, v, lambda (resolve_drive)
  int cups = 3;                // Z
  double axle_height = 0.5;    // spindle axis above z = 0 [m]
  double start_x = 0;          // frame position at t = 0 [m]
  double phase0 = 0;           // disc angle at t = 0 [rad] (0: cup 0 at its lowest point)
  double cup_length = 0.12;    // cup hinge to jaw hinges [m]
  double jaw_length = 0.10;    // jaw hinges to the closed tip [m]
  double jaw_depth = 0.06;     // D: jaw hinges at x = +-D/2 [m]
  Cam cam = Cam::standard();
  JawMode mode = JawMode::Prescribed;
  double spring_stiffness = 2.0;  // compliant: closing spring [N m/rad] ...
  double spring_preload = 0.5;    // ... and its preload at angle 0 [N m]
  double spindle_friction = 0;    // effect spindle_friction: Coulomb torque on the disc joint [N m]
  double hinge_friction = 0;      // effect jaw_hinge_friction: Coulomb torque on each jaw hinge [N m]
  MassProps frame, disc, cup, jaw;  // jaw: the front jaw in its hinge frame (rear = mirror in x)
  Vec3 gravity = Vec3(0, 0, -9.81);
  // Bullet's own defaults, kept only to show what they would do (a test uses them).
  double bullet_damping = 0;       // link linear and angular damping
  double bullet_max_velocity = 1e30;  // coordinate-velocity clamp [rad/s or m/s]
};

// Loads of the last evaluation (at the state before the step, with the loads applied for it).
struct PlanterLoads {
  std::vector<double> joint_torque;  // generalised force of every joint [N m or N]
  double drive_torque = 0;   // spindle: all rotary joint power / omega (disc, cup gear, cam) [N m]
  double draft_force = 0;    // force the tractor applies along +x [N] (the frame joint's force)
  Vec3 hitch_force = Vec3::Zero();  // whole force of the tractor on the planter (x = draft, z = vertical) [N]
  double drive_power = 0;    // drive_torque omega [W]
  double total_power = 0;    // sum of joint torque x joint speed (drive + draft) [W]
  std::vector<double> cam_torque;    // per jaw: the cam's push opening it [N m]
  std::vector<Vec3> hinge_force;     // per jaw: force of the cup on the jaw at the hinge (world) [N]
  std::vector<Vec3> hinge_moment;    // per jaw: moment about the hinge point, incl. the cam torque [N m]
};

class Planter {
 public:
  explicit Planter(PlanterSpec s);
  ~Planter();
  Planter(const Planter&) = delete;
  Planter& operator=(const Planter&) = delete;

  const PlanterSpec& spec() const { return s_; }
  int links() const { return 2 + 3 * s_.cups; }
  static int cup_link(int k) { return 2 + 3 * k; }
  static int jaw_link(int k, int side) { return 3 + 3 * k + (side > 0 ? 0 : 1); }  // side +1 front, -1 rear
  std::string link_name(int link) const;

  // Load on a link for the coming step (world frame; torque about the link's COM). Cleared by step().
  void apply_load(int link, const Vec3& force, const Vec3& torque);
  // Evaluates loads at the current state, then advances by dt.
  void step(double dt);
  const PlanterLoads& loads() const { return loads_; }
  PlanterLoads evaluate();  // loads at the current state with the applied loads (no advance)
  // Prescribed jaws only: jump to the imposed state at time t (what-if studies, tests).
  void set_time(double t);

  double time() const { return t_; }
  double joint_position(int j) const { return q_[j]; }
  double joint_velocity(int j) const { return qd_[j]; }
  double disc_angle() const { return q_[1]; }
  double jaw_angle(int k, int side) const { return q_[jaw_link(k, side)]; }
  double cup_phase(int k) const;  // psi of cup k (wrapped)

  // Body frames: the joint pivot, with the body's geometric orientation (meshes attach here).
  Vec3 body_position(int link) const;
  Quat body_orientation(int link) const;
  Vec3 com(int link) const;
  Vec3 com_velocity(int link) const;
  Vec3 angular_velocity(int link) const;
  // Velocity of a material point of the link at world position p.
  Vec3 point_velocity(int link, const Vec3& p) const { return com_velocity(link) + angular_velocity(link).cross(p - com(link)); }
  Vec3 tip(int k) const;  // the closed-jaw tip of cup k (on the cup axis, cup_length + jaw_length below its hinge)
  double kinetic_energy() const;
  double potential_energy() const;  // -sum m g . x_com
  double mass(int link) const;
  // One output row of the state and the last loads (both `dibble mechanism` and the coupled run
  // write it as /series/mechanism): frame x, disc angle, drive torque, draft, vertical hitch force,
  // powers, kinetic energy, then per cup the tip (x, z) and per jaw opening, cam torque, hinge
  // force and moment.
  std::vector<std::string> record_columns() const;
  // The whole dynamic state (time, q, qd, qdd, pending loads, cam contacts, last loads) as numbers,
  // for checkpoints; set_state() restores it exactly (a planter of the same spec).
  std::vector<double> state() const;
  void set_state(const std::vector<double>& s);
  std::vector<double> record_row() const;

 private:
  struct Link;
  void build();
  void push_state() const;             // q, qd into Bullet and forward kinematics
  void prescribe(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const;
  Eigen::MatrixXd mass_matrix() const;
  void link_kinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, std::vector<Vec3>& v,
                       std::vector<Vec3>& w) const;

  PlanterSpec s_;
  std::unique_ptr<btMultiBody> mb_;
  std::vector<Link> link_;
  Eigen::VectorXd q_, qd_, qdd_;
  std::vector<Vec3> load_f_, load_t_;
  std::vector<uint8_t> in_contact_;  // compliant jaws: on the cam
  PlanterLoads loads_;
  double t_ = 0;
};

// Default masses from the procedural geometry: steel shells of 2 mm (cup: an open square tube of
// the jaws' top section, cup_length long; jaws: the prism duckbill of mesh_shapes), a 10 kg frame
// and a 4 kg disc of radius R. Geometry is passed in by the caller (mechanism/ knows no meshes).
struct DefaultMasses {
  MassProps frame, disc;
};
DefaultMasses default_frame_and_disc(double radius);

}  // namespace dibble::mechanism
