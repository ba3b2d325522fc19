#include "planter.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace dibble::mechanism {

namespace {
btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 eig(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
Eigen::Matrix3d eig(const btMatrix3x3& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}
btQuaternion bt_quat(const Eigen::Matrix3d& R) {
  const Quat q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}
}  // namespace

// One link: its mass properties in the geometric body frame (origin at the joint pivot, axes
// aligned with the world at q = 0) and the principal frame Bullet needs (diagonal inertia).
struct Planter::Link {
  std::string name;
  int parent = -1;              // -1: the fixed base
  bool prismatic = false;
  Vec3 axis = Vec3::UnitY();    // joint axis, geometric frame
  Vec3 pivot = Vec3::Zero();    // pivot in the parent's geometric frame
  MassProps mass;
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();  // geometric-from-principal rotation
  Vec3 principal = Vec3::Ones();                    // principal moments
};

static void principal_frame(const MassProps& m, const Vec3& axis, const std::string& name, Eigen::Matrix3d& V,
                            Vec3& moments) {
  const Eigen::Matrix3d I = 0.5 * (m.inertia + m.inertia.transpose());
  const double tr = std::max(I.trace(), 1e-300);
  // The joint axis must be a principal axis (true for bodies symmetric about the xz plane); then
  // the principal frame differs from the geometric one by a turn about the axis.
  const Vec3 Ia = I * axis;
  if ((Ia - axis.dot(Ia) * axis).norm() > 1e-9 * tr)
    throw std::invalid_argument("planter: the joint axis of " + name + " is not a principal axis of its inertia");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  V = es.eigenvectors();
  moments = es.eigenvalues();
  if (V.determinant() < 0) V.col(2) = -V.col(2);
}

Planter::Planter(PlanterSpec s) : s_(std::move(s)) {
  if (s_.cups < 1) throw std::invalid_argument("planter: cups must be at least 1");
  if (!(s_.drive.radius > 0 && s_.drive.omega > 0 && s_.drive.speed > 0))
    throw std::invalid_argument("planter: the drive needs R, omega and v > 0 (resolve_drive)");
  build();
}

Planter::~Planter() = default;

std::string Planter::link_name(int l) const { return link_[l].name; }

void Planter::build() {
  const int n = links();
  link_.resize(n);
  link_[0] = {"frame", -1, true, Vec3::UnitX(), Vec3(s_.start_x, 0, s_.axle_height), s_.frame};
  link_[1] = {"disc", 0, false, Vec3::UnitY(), Vec3::Zero(), s_.disc};
  MassProps rear = s_.jaw;  // mirror image in x
  rear.com.x() = -rear.com.x();
  const Eigen::Matrix3d mirror = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  rear.inertia = mirror * s_.jaw.inertia * mirror;
  for (int k = 0; k < s_.cups; ++k) {
    const double a = 2 * M_PI * k / s_.cups;
    const std::string c = "cup" + std::to_string(k);
    link_[cup_link(k)] = {c, 1, false, Vec3::UnitY(), Vec3(-s_.drive.radius * std::sin(a), 0, -s_.drive.radius * std::cos(a)), s_.cup};
    // Opening is positive: the front jaw's tip swings forward (a turn about -y), the rear one's back.
    link_[jaw_link(k, +1)] = {c + "_jaw_front", cup_link(k), false, -Vec3::UnitY(), Vec3(0.5 * s_.jaw_depth, 0, -s_.cup_length), s_.jaw};
    link_[jaw_link(k, -1)] = {c + "_jaw_rear", cup_link(k), false, Vec3::UnitY(), Vec3(-0.5 * s_.jaw_depth, 0, -s_.cup_length), rear};
  }
  for (auto& L : link_) {
    if (!(L.mass.mass > 0)) throw std::invalid_argument("planter: " + L.name + " needs a positive mass");
    principal_frame(L.mass, L.axis, L.name, L.V, L.principal);
  }
  mb_ = std::make_unique<btMultiBody>(n, 1.0, btVector3(1, 1, 1), true, false);
  mb_->setBaseWorldTransform(btTransform::getIdentity());
  for (int i = 0; i < n; ++i) {
    const Link& L = link_[i];
    const Eigen::Matrix3d Vp = L.parent < 0 ? Eigen::Matrix3d::Identity() : link_[L.parent].V;
    const Vec3 parent_com = L.parent < 0 ? Vec3::Zero() : link_[L.parent].mass.com;
    const btQuaternion rot = bt_quat(L.V.transpose() * Vp);  // parent principal -> this principal
    const btVector3 axis = bt(L.V.transpose() * L.axis);
    const btVector3 to_pivot = bt(Vp.transpose() * (L.pivot - parent_com));
    const btVector3 to_com = bt(L.V.transpose() * L.mass.com);
    if (L.prismatic)
      mb_->setupPrismatic(i, L.mass.mass, bt(L.principal), L.parent, rot, axis, to_pivot, to_com, true);
    else
      mb_->setupRevolute(i, L.mass.mass, bt(L.principal), L.parent, rot, axis, to_pivot, to_com, true);
  }
  mb_->finalizeMultiDof();
  mb_->setLinearDamping(s_.bullet_damping);
  mb_->setAngularDamping(s_.bullet_damping);
  mb_->setMaxCoordinateVelocity(s_.bullet_max_velocity);
  mb_->setUseGyroTerm(true);
  q_.setZero(n), qd_.setZero(n), qdd_.setZero(n);
  load_f_.assign(n, Vec3::Zero());
  load_t_.assign(n, Vec3::Zero());
  in_contact_.assign(n, 1);
  prescribe(0.0, q_, qd_, qdd_);
  push_state();
  loads_ = evaluate();
}

double Planter::cup_phase(int k) const { return wrap_angle(q_[1] + 2 * M_PI * k / s_.cups); }

// The imposed motion at time t: frame at v, disc at omega, cups counter-rotating, jaws on the cam.
void Planter::prescribe(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const {
  const double w = s_.drive.omega, phi = w * t + s_.phase0;
  q[0] = s_.drive.speed * t, qd[0] = s_.drive.speed, qdd[0] = 0;
  q[1] = phi, qd[1] = w, qdd[1] = 0;
  for (int k = 0; k < s_.cups; ++k) {
    const int c = cup_link(k);
    q[c] = -phi, qd[c] = -w, qdd[c] = 0;
    const double psi = phi + 2 * M_PI * k / s_.cups;
    for (int side : {+1, -1}) {
      const int j = jaw_link(k, side);
      if (s_.mode == JawMode::Compliant && !in_contact_[j]) continue;  // integrated, not imposed
      q[j] = s_.cam.angle(psi), qd[j] = s_.cam.slope(psi) * w, qdd[j] = s_.cam.curvature(psi) * w * w;
    }
  }
}

void Planter::push_state() const {
  for (int j = 0; j < links(); ++j) mb_->setJointPos(j, q_[j]), mb_->setJointVel(j, qd_[j]);
  btAlignedObjectArray<btQuaternion> w2l;
  btAlignedObjectArray<btVector3> origin;
  w2l.resize(links() + 1);
  origin.resize(links() + 1);
  mb_->forwardKinematics(w2l, origin);
}

// Joint accelerations from Bullet's articulated-body algorithm for joint velocities qd and joint
// torques tau, with or without gravity and the applied loads. ABA adds dt x qdd to the velocities;
// with dt = 1 the change is qdd.
static Eigen::VectorXd aba(btMultiBody& mb, const Eigen::VectorXd& qd, const Eigen::VectorXd& tau,
                           const std::vector<Vec3>* f, const std::vector<Vec3>* t) {
  const int n = mb.getNumLinks();
  mb.clearForcesAndTorques();
  for (int j = 0; j < n; ++j) {
    mb.setJointVel(j, qd[j]);
    mb.addJointTorque(j, tau[j]);
    if (f) mb.addLinkForce(j, bt((*f)[j])), mb.addLinkTorque(j, bt((*t)[j]));
  }
  btAlignedObjectArray<btScalar> r;
  btAlignedObjectArray<btVector3> v;
  btAlignedObjectArray<btMatrix3x3> m;
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(1.0, r, v, m, false, false, false);
  Eigen::VectorXd qdd(n);
  for (int j = 0; j < n; ++j) qdd[j] = mb.getJointVel(j) - qd[j];
  mb.clearForcesAndTorques();
  for (int j = 0; j < n; ++j) mb.setJointVel(j, qd[j]);
  return qdd;
}

Eigen::MatrixXd Planter::mass_matrix() const {
  const int n = links();
  Eigen::MatrixXd Minv(n, n);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < n; ++k) Minv.col(k) = aba(*mb_, zero, Eigen::VectorXd::Unit(n, k), nullptr, nullptr);
  Minv = 0.5 * (Minv + Minv.transpose());
  return Minv.inverse();
}

PlanterLoads Planter::evaluate() {
  const int n = links();
  push_state();
  const Eigen::MatrixXd M = mass_matrix();
  Eigen::VectorXd f_applied(n);
  {
    std::vector<Vec3> f(n), t(n);
    for (int i = 0; i < n; ++i) f[i] = link_[i].mass.mass * s_.gravity + load_f_[i], t[i] = load_t_[i];
    f_applied = aba(*mb_, qd_, Eigen::VectorXd::Zero(n), &f, &t);  // qdd with no joint torques
  }
  const Eigen::VectorXd b = -(M * f_applied);
  // Imposed accelerations; compliant jaws solved from their own row (jaws of one cup are siblings,
  // so M couples each jaw only with its ancestors, whose accelerations are imposed).
  Eigen::VectorXd q = q_, qd = qd_, qdd = qdd_;
  prescribe(t_, q, qd, qdd);
  PlanterLoads L;
  const int jaws = 2 * s_.cups;
  L.cam_torque.assign(jaws, 0.0);
  std::vector<double> spring(n, 0.0);
  auto coulomb = [](double torque, double speed) { return speed > 0 ? torque : speed < 0 ? -torque : 0.0; };
  for (int k = 0; k < s_.cups; ++k) {
    const double psi = q_[1] + 2 * M_PI * k / s_.cups, w = s_.drive.omega;
    for (int side : {+1, -1}) {
      const int j = jaw_link(k, side);
      if (s_.mode != JawMode::Compliant) continue;
      spring[j] = -(s_.spring_preload + s_.spring_stiffness * q_[j]) - coulomb(s_.hinge_friction, qd_[j]);
      double coupled = b[j];
      for (int p = 0; p < n; ++p)
        if (p != j) coupled += M(j, p) * qdd[p];
      const double free_acc = (spring[j] - coupled) / M(j, j);
      const double cam_acc = s_.cam.curvature(psi) * w * w;
      in_contact_[j] = q_[j] <= s_.cam.angle(psi) + 1e-12 && free_acc < cam_acc;
      qdd[j] = in_contact_[j] ? cam_acc : free_acc;
      if (in_contact_[j]) L.cam_torque[2 * k + (side > 0 ? 0 : 1)] = M(j, j) * cam_acc + coupled - spring[j];
    }
  }
  qdd_ = qdd;
  Eigen::VectorXd tau = M * qdd + b;
  // Friction: the disc's bearing and (prescribed jaws) the hinges cost torque against the motion.
  tau[1] += coulomb(s_.spindle_friction, qd_[1]);
  for (int k = 0; k < s_.cups; ++k)
    for (int side : {+1, -1}) {
      const int j = jaw_link(k, side), idx = 2 * k + (side > 0 ? 0 : 1);
      if (s_.mode == JawMode::Prescribed) {
        tau[j] += coulomb(s_.hinge_friction, qd_[j]);
        L.cam_torque[idx] = tau[j];
      }
    }
  L.joint_torque.assign(tau.data(), tau.data() + n);
  // The spindle drives the disc, the cup gear (q_cup = -phi) and the cams (q_jaw = cam(psi)): its
  // torque is the generalised force of the disc angle (virtual work).
  L.drive_torque = tau[1];
  for (int k = 0; k < s_.cups; ++k) {
    L.drive_torque -= tau[cup_link(k)];
    const double psi = q_[1] + 2 * M_PI * k / s_.cups;
    for (int side : {+1, -1})
      if (s_.mode == JawMode::Prescribed || in_contact_[jaw_link(k, side)])
        L.drive_torque += L.cam_torque[2 * k + (side > 0 ? 0 : 1)] * s_.cam.slope(psi);
  }
  L.draft_force = tau[0];
  L.drive_power = L.drive_torque * s_.drive.omega;
  L.total_power = L.drive_power + L.draft_force * qd_[0];
  // Jaw hinge reactions from the jaw's Newton-Euler equations, with its COM and angular
  // accelerations by central differences of the link velocities (h = 1e-5 s, error O(h^2)).
  const double h = 1e-5;
  std::vector<Vec3> vp, wp, vm, wm;
  link_kinematics(q_ + h * qd_ + 0.5 * h * h * qdd, qd_ + h * qdd, vp, wp);
  link_kinematics(q_ - h * qd_ + 0.5 * h * h * qdd, qd_ - h * qdd, vm, wm);
  push_state();
  // The tractor's force on the planter: Newton's second law for all links together.
  for (int l = 0; l < n; ++l)
    L.hitch_force += link_[l].mass.mass * ((vp[l] - vm[l]) / (2 * h) - s_.gravity) - load_f_[l];
  for (int k = 0; k < s_.cups; ++k)
    for (int side : {+1, -1}) {
      const int j = jaw_link(k, side);
      const Link& J = link_[j];
      const Vec3 a = (vp[j] - vm[j]) / (2 * h), alpha = (wp[j] - wm[j]) / (2 * h);
      const Vec3 w = angular_velocity(j), c = com(j), hinge = body_position(j);
      const Eigen::Matrix3d R = body_orientation(j).toRotationMatrix();
      const Eigen::Matrix3d I = R * J.mass.inertia * R.transpose();
      const Vec3 F = J.mass.mass * (a - s_.gravity) - load_f_[j];
      const Vec3 Mc = I * alpha + w.cross(I * w) - load_t_[j];  // moment about the COM on the jaw
      L.hinge_force.push_back(F);
      L.hinge_moment.push_back(Mc + (c - hinge).cross(F));  // about the hinge point
    }
  return L;
}

void Planter::link_kinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, std::vector<Vec3>& v,
                              std::vector<Vec3>& w) const {
  const int n = links();
  for (int j = 0; j < n; ++j) mb_->setJointPos(j, q[j]), mb_->setJointVel(j, qd[j]);
  btAlignedObjectArray<btQuaternion> w2l;
  btAlignedObjectArray<btVector3> origin;
  w2l.resize(n + 1);
  origin.resize(n + 1);
  mb_->forwardKinematics(w2l, origin);
  std::vector<btVector3> om(n + 1), ve(n + 1);
  mb_->compTreeLinkVelocities(om.data(), ve.data());
  v.resize(n), w.resize(n);
  for (int j = 0; j < n; ++j) {
    const Eigen::Matrix3d R = eig(mb_->getLink(j).m_cachedWorldTransform.getBasis());
    v[j] = R * eig(ve[j + 1]), w[j] = R * eig(om[j + 1]);
  }
}

void Planter::set_time(double t) {
  if (s_.mode != JawMode::Prescribed) throw std::logic_error("planter: set_time needs prescribed jaws");
  t_ = t;
  prescribe(t, q_, qd_, qdd_);
  push_state();
}

void Planter::apply_load(int link, const Vec3& force, const Vec3& torque) {
  load_f_.at(link) += force;
  load_t_.at(link) += torque;
}

void Planter::step(double dt) {
  loads_ = evaluate();
  const Eigen::VectorXd qdd = qdd_;
  // Compliant jaws: semi-implicit Euler, then the cam as a one-sided stop.
  Eigen::VectorXd qn = q_, qdn = qd_;
  for (int j = 0; j < links(); ++j) qdn[j] += dt * qdd[j], qn[j] += dt * qdn[j];
  const double t1 = t_ + dt;
  Eigen::VectorXd q = qn, qd = qdn, qdd1 = qdd;
  prescribe(t1, q, qd, qdd1);  // imposed joints (and jaws on the cam) exactly at t + dt
  if (s_.mode == JawMode::Compliant)
    for (int k = 0; k < s_.cups; ++k) {
      const double psi = s_.drive.omega * t1 + s_.phase0 + 2 * M_PI * k / s_.cups;
      for (int side : {+1, -1}) {
        const int j = jaw_link(k, side);
        if (in_contact_[j]) continue;
        const double cam = s_.cam.angle(psi), cam_v = s_.cam.slope(psi) * s_.drive.omega;
        if (qn[j] < cam) q[j] = cam, qd[j] = std::max(qdn[j], cam_v), in_contact_[j] = 1;
      }
    }
  q_ = q, qd_ = qd;
  t_ = t1;
  std::fill(load_f_.begin(), load_f_.end(), Vec3::Zero());
  std::fill(load_t_.begin(), load_t_.end(), Vec3::Zero());
  push_state();
}

Vec3 Planter::com(int l) const { return eig(mb_->getLink(l).m_cachedWorldTransform.getOrigin()); }

Quat Planter::body_orientation(int l) const {
  const Eigen::Matrix3d R = eig(mb_->getLink(l).m_cachedWorldTransform.getBasis());
  return Quat(R * link_[l].V.transpose());
}

Vec3 Planter::body_position(int l) const { return com(l) - body_orientation(l) * link_[l].mass.com; }

Vec3 Planter::com_velocity(int l) const {
  std::vector<btVector3> om(links() + 1), ve(links() + 1);
  mb_->compTreeLinkVelocities(om.data(), ve.data());
  return eig(mb_->getLink(l).m_cachedWorldTransform.getBasis()) * eig(ve[l + 1]);
}

Vec3 Planter::angular_velocity(int l) const {
  std::vector<btVector3> om(links() + 1), ve(links() + 1);
  mb_->compTreeLinkVelocities(om.data(), ve.data());
  return eig(mb_->getLink(l).m_cachedWorldTransform.getBasis()) * eig(om[l + 1]);
}

Vec3 Planter::tip(int k) const {
  const int c = cup_link(k);
  return body_position(c) + body_orientation(c) * Vec3(0, 0, -(s_.cup_length + s_.jaw_length));
}

double Planter::mass(int l) const { return link_[l].mass.mass; }

std::vector<std::string> Planter::record_columns() const {
  std::vector<std::string> c{"frame x [m]",         "disc angle [rad]", "drive torque [N m]", "draft force [N]",
                             "vertical force [N]",  "drive power [W]",  "total power [W]",    "kinetic energy [J]"};
  for (int k = 0; k < s_.cups; ++k) {
    const std::string cup = "cup" + std::to_string(k);
    c.push_back(cup + " tip x [m]");
    c.push_back(cup + " tip z [m]");
    for (const char* side : {" front", " rear"})
      for (const char* x : {" opening [rad]", " cam torque [N m]", " hinge fx [N]", " hinge fy [N]", " hinge fz [N]",
                            " hinge mx [N m]", " hinge my [N m]", " hinge mz [N m]"})
        c.push_back(cup + side + x);
  }
  return c;
}

std::vector<double> Planter::record_row() const {
  const PlanterLoads& L = loads_;
  std::vector<double> r{q_[0],         q_[1],         L.drive_torque, L.draft_force, L.hitch_force.z(),
                        L.drive_power, L.total_power, kinetic_energy()};
  for (int k = 0; k < s_.cups; ++k) {
    const Vec3 t = tip(k);
    r.push_back(t.x()), r.push_back(t.z());
    for (int side : {+1, -1}) {
      const int idx = 2 * k + (side > 0 ? 0 : 1);
      r.push_back(jaw_angle(k, side));
      r.push_back(L.cam_torque[idx]);
      for (int d = 0; d < 3; ++d) r.push_back(L.hinge_force[idx][d]);
      for (int d = 0; d < 3; ++d) r.push_back(L.hinge_moment[idx][d]);
    }
  }
  return r;
}

double Planter::kinetic_energy() const {
  double e = 0;
  for (int l = 0; l < links(); ++l) {
    const Vec3 v = com_velocity(l), w = angular_velocity(l);
    const Eigen::Matrix3d R = body_orientation(l).toRotationMatrix();
    e += 0.5 * link_[l].mass.mass * v.squaredNorm() + 0.5 * w.dot(R * link_[l].mass.inertia * R.transpose() * w);
  }
  return e;
}

double Planter::potential_energy() const {
  double e = 0;
  for (int l = 0; l < links(); ++l) e -= link_[l].mass.mass * s_.gravity.dot(com(l));
  return e;
}

DefaultMasses default_frame_and_disc(double R) {
  DefaultMasses d;
  d.frame.mass = 10;
  d.frame.inertia = Eigen::Vector3d(0.5, 0.5, 0.5).asDiagonal();
  d.disc.mass = 4;
  d.disc.inertia = Eigen::Vector3d(0.25 * 4 * R * R, 0.5 * 4 * R * R, 0.25 * 4 * R * R).asDiagonal();
  return d;
}

}  // namespace dibble::mechanism

namespace dibble::mechanism {

// Layout: t, then q, qd, qdd (n each), load_f, load_t (3n each), in_contact (n), then the loads:
// joint_torque (n), drive_torque, draft_force, hitch_force (3), drive_power, total_power,
// cam_torque (J), hinge_force and hinge_moment (3J each), J = 2 cups.
std::vector<double> Planter::state() const {
  const int n = links();
  std::vector<double> s{t_};
  auto vec = [&](const Eigen::VectorXd& v) { s.insert(s.end(), v.data(), v.data() + v.size()); };
  auto v3 = [&](const Vec3& v) { s.insert(s.end(), {v.x(), v.y(), v.z()}); };
  vec(q_), vec(qd_), vec(qdd_);
  for (int l = 0; l < n; ++l) v3(load_f_[l]);
  for (int l = 0; l < n; ++l) v3(load_t_[l]);
  for (int l = 0; l < n; ++l) s.push_back(in_contact_[l]);
  const PlanterLoads& L = loads_;
  const size_t jaws = 2 * s_.cups;
  for (int l = 0; l < n; ++l) s.push_back(l < int(L.joint_torque.size()) ? L.joint_torque[l] : 0.0);
  s.insert(s.end(), {L.drive_torque, L.draft_force});
  v3(L.hitch_force);
  s.insert(s.end(), {L.drive_power, L.total_power});
  for (size_t j = 0; j < jaws; ++j) s.push_back(j < L.cam_torque.size() ? L.cam_torque[j] : 0.0);
  for (size_t j = 0; j < jaws; ++j) v3(j < L.hinge_force.size() ? L.hinge_force[j] : Vec3::Zero());
  for (size_t j = 0; j < jaws; ++j) v3(j < L.hinge_moment.size() ? L.hinge_moment[j] : Vec3::Zero());
  s.push_back(L.hinge_force.empty() ? 0.0 : 1.0);
  return s;
}

void Planter::set_state(const std::vector<double>& s) {
  const int n = links();
  const size_t jaws = 2 * s_.cups;
  const size_t expect = 1 + 3 * n + 6 * n + n + n + 2 + 3 + 2 + jaws + 6 * jaws + 1;
  if (s.size() != expect)
    throw std::invalid_argument("planter state of " + std::to_string(s.size()) + " numbers, expected " +
                                std::to_string(expect) + " (another number of cups?)");
  size_t k = 0;
  t_ = s[k++];
  auto vec = [&](Eigen::VectorXd& v) { for (int l = 0; l < n; ++l) v[l] = s[k++]; };
  auto v3 = [&]() { const Vec3 v(s[k], s[k + 1], s[k + 2]); k += 3; return v; };
  vec(q_), vec(qd_), vec(qdd_);
  for (int l = 0; l < n; ++l) load_f_[l] = v3();
  for (int l = 0; l < n; ++l) load_t_[l] = v3();
  for (int l = 0; l < n; ++l) in_contact_[l] = static_cast<uint8_t>(s[k++]);
  PlanterLoads L;
  L.joint_torque.assign(s.begin() + k, s.begin() + k + n), k += n;
  L.drive_torque = s[k++], L.draft_force = s[k++];
  L.hitch_force = v3();
  L.drive_power = s[k++], L.total_power = s[k++];
  L.cam_torque.assign(s.begin() + k, s.begin() + k + jaws), k += jaws;
  for (size_t j = 0; j < jaws; ++j) L.hinge_force.push_back(v3());
  for (size_t j = 0; j < jaws; ++j) L.hinge_moment.push_back(v3());
  if (s[k++] == 0.0) L.hinge_force.clear(), L.hinge_moment.clear(), L.joint_torque.clear(), L.cam_torque.clear();
  loads_ = L;
  push_state();
}

}  // namespace dibble::mechanism
