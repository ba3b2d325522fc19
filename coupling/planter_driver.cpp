#include "planter_driver.h"

#include <cmath>

namespace dibble::coupling {

PlanterDriver::PlanterDriver(mechanism::Planter& p, const dem::TriMesh& cup, const dem::TriMesh& jaw, int material)
    : p_(p), cup_(cup), front_(jaw), rear_(jaw), material_(material) {
  for (Vec3& v : rear_.vertices) v.x() = -v.x();
  for (auto& t : rear_.tris) std::swap(t[1], t[2]);  // keep the winding outward after mirroring
  rear_.finalize();
  for (int k = 0; k < p_.spec().cups; ++k)
    for (int l : {mechanism::Planter::cup_link(k), mechanism::Planter::jaw_link(k, +1), mechanism::Planter::jaw_link(k, -1)})
      link_.push_back(l);
}

std::vector<CoupledBody> PlanterDriver::bodies() const {
  std::vector<CoupledBody> b;
  for (size_t i = 0; i < link_.size(); ++i) {
    const int l = link_[i];
    const dem::TriMesh& m = i % 3 == 0 ? cup_ : i % 3 == 1 ? front_ : rear_;
    b.push_back({p_.link_name(l), m, material_});
  }
  return b;
}

BodyState PlanterDriver::state(int body) const {
  const int l = link_[body];
  BodyState s;
  s.x = p_.body_position(l);
  s.q = p_.body_orientation(l);
  s.v = p_.point_velocity(l, s.x);
  s.w = p_.angular_velocity(l);
  return s;
}

std::vector<std::pair<std::string, double>> PlanterDriver::events(double t0, double t1) const {
  const auto& s = p_.spec();
  double psi_open = 0, best = -1;
  for (const auto& c : s.cam.table())
    if (c.angle > best + 1e-12) best = c.angle, psi_open = c.psi;
  std::vector<std::pair<std::string, double>> ev;
  for (const auto& [name, psi] : {std::pair{std::string("lowest point"), 0.0}, std::pair{std::string("max opening"), psi_open}}) {
    // Times when cup 0's phase omega t + phi0 equals psi + 2 pi n.
    const double w = s.drive.omega;
    const double n0 = std::ceil((w * t0 + s.phase0 - psi) / (2 * M_PI) - 1e-12);
    for (double n = n0;; ++n) {
      const double t = (psi + 2 * M_PI * n - s.phase0) / w;
      if (t > t1) break;
      if (t > t0) ev.push_back({name, t});
    }
  }
  return ev;
}

std::vector<std::string> PlanterDriver::columns() const {
  std::vector<std::string> c{"frame x [m]", "disc angle [rad]", "drive torque [N m]", "draft force [N]",
                             "vertical force [N]", "drive power [W]", "total power [W]"};
  for (int k = 0; k < p_.spec().cups; ++k) {
    c.push_back("cup" + std::to_string(k) + " tip x [m]");
    c.push_back("cup" + std::to_string(k) + " tip z [m]");
    for (const char* side : {"front", "rear"}) {
      const std::string j = "cup" + std::to_string(k) + " " + side;
      for (const char* x : {" opening [rad]", " cam torque [N m]", " hinge fx [N]", " hinge fy [N]", " hinge fz [N]",
                            " hinge mx [N m]", " hinge my [N m]", " hinge mz [N m]"})
        c.push_back(j + x);
    }
  }
  return c;
}

std::vector<double> PlanterDriver::row() const {
  const auto& L = p_.loads();
  std::vector<double> r{p_.joint_position(0), p_.disc_angle(), L.drive_torque, L.draft_force, L.hitch_force.z(),
                        L.drive_power, L.total_power};
  for (int k = 0; k < p_.spec().cups; ++k) {
    const Vec3 tip = p_.tip(k);
    r.push_back(tip.x()), r.push_back(tip.z());
    for (int side : {+1, -1}) {
      const int idx = 2 * k + (side > 0 ? 0 : 1);
      r.push_back(p_.jaw_angle(k, side));
      r.push_back(L.cam_torque[idx]);
      for (int d = 0; d < 3; ++d) r.push_back(L.hinge_force[idx][d]);
      for (int d = 0; d < 3; ++d) r.push_back(L.hinge_moment[idx][d]);
    }
  }
  return r;
}

}  // namespace dibble::coupling
