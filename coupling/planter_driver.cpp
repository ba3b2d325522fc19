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

}  // namespace dibble::coupling
