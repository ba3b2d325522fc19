#pragma once
// What the coupling needs from a mechanism: rigid bodies with a mesh (in the body frame, origin
// at the body's reference point), their pose and velocity, a way to apply soil loads, and a step.
// The planter (planter_driver.h) is one; tests use simpler ones.
#include <string>
#include <vector>

#include "mesh_body.h"

namespace dibble::coupling {

using Vec3 = dibble::Vec3;
using Quat = Eigen::Quaterniond;

struct BodyState {
  Vec3 x = Vec3::Zero();           // reference point [m]
  Quat q = Quat::Identity();       // orientation of the body frame
  Vec3 v = Vec3::Zero();           // velocity of the reference point [m/s]
  Vec3 w = Vec3::Zero();           // angular velocity [rad/s]
};

struct CoupledBody {
  std::string name;
  dem::TriMesh mesh;  // body frame
  int material = 0;   // DEM material index
};

class Driver {
 public:
  virtual ~Driver() = default;
  virtual std::vector<CoupledBody> bodies() const = 0;
  virtual BodyState state(int body) const = 0;
  virtual Vec3 com(int body) const = 0;  // world
  // Soil load for the coming step: world force and torque about the body's centre of mass.
  virtual void apply_load(int body, const Vec3& force, const Vec3& torque_about_com) = 0;
  virtual void step(double dt) = 0;
  virtual double time() const = 0;
  // Named instants of the motion in (t0, t1] (mechanism time), e.g. a cup's lowest point; the
  // coupling writes a particle frame and the soil's speed around focus() at each.
  virtual std::vector<std::pair<std::string, double>> events(double t0, double t1) const { return {}; }
  virtual Vec3 focus() const { return Vec3::Zero(); }
  // One row of the mechanism's own outputs (drive torque, jaw loads...), with its column names.
  virtual std::vector<std::string> columns() const { return {}; }
  virtual std::vector<double> row() const { return {}; }
  // Checkpoints: the mechanism's whole dynamic state as numbers, restored exactly by set_state.
  virtual std::vector<double> save_state() const = 0;
  virtual void load_state(const std::vector<double>& s) = 0;
};

}  // namespace dibble::coupling
