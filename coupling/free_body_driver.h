#pragma once
// A free rigid body as a coupling Driver: one mesh (body frame centred at the COM).
#include "driver.h"
#include "free_body.h"

namespace dibble::coupling {

class FreeBodyDriver : public Driver {
 public:
  FreeBodyDriver(mechanism::FreeBody& b, std::string name, dem::TriMesh mesh_about_com, int material)
      : b_(b), name_(std::move(name)), mesh_(std::move(mesh_about_com)), material_(material) {}
  std::vector<CoupledBody> bodies() const override { return {{name_, mesh_, material_}}; }
  BodyState state(int) const override { return {b_.position(), b_.orientation(), b_.velocity(), b_.angular_velocity()}; }
  Vec3 com(int) const override { return b_.position(); }
  void apply_load(int, const Vec3& f, const Vec3& t) override { b_.apply_load(f, t); }
  void step(double dt) override { b_.step(dt); }
  double time() const override { return b_.time(); }
  std::vector<double> save_state() const override { return b_.state(); }
  void load_state(const std::vector<double>& s) override { b_.set_state(s); }

 private:
  mechanism::FreeBody& b_;
  std::string name_;
  dem::TriMesh mesh_;
  int material_;
};

}  // namespace dibble::coupling
