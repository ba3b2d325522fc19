#pragma once
// The planter as a coupling Driver: its cups and jaws are the coupled bodies (reference point =
// the joint pivot, body frame = the body's geometric frame); meshes in those frames.
#include "driver.h"
#include "planter.h"

namespace dibble::coupling {

class PlanterDriver : public Driver {
 public:
  // cup and jaw meshes in their hinge frames (the front jaw; the rear is mirrored in x).
  PlanterDriver(mechanism::Planter& p, const dem::TriMesh& cup, const dem::TriMesh& jaw, int material);
  std::vector<CoupledBody> bodies() const override;
  BodyState state(int body) const override;
  Vec3 com(int body) const override { return p_.com(link_[body]); }
  void apply_load(int body, const Vec3& f, const Vec3& t) override { p_.apply_load(link_[body], f, t); }
  void step(double dt) override { p_.step(dt); }
  double time() const override { return p_.time(); }
  std::vector<std::string> columns() const override { return p_.record_columns(); }
  std::vector<double> row() const override { return p_.record_row(); }
  int link(int body) const { return link_[body]; }
  std::vector<double> save_state() const override { return p_.state(); }
  void load_state(const std::vector<double>& s) override { p_.set_state(s); }
  // Cup 0's lowest point (phase 0) and the start of its maximum opening (the cam's first maximum).
  std::vector<std::pair<std::string, double>> events(double t0, double t1) const override;
  Vec3 focus() const override { return p_.tip(0); }

 private:
  mechanism::Planter& p_;
  dem::TriMesh cup_, front_, rear_;
  int material_;
  std::vector<int> link_;
};

}  // namespace dibble::coupling
