#pragma once
// A free rigid body (6 degrees of freedom) under gravity and applied loads: the simplest mechanism,
// for objects dropped into or pushed by the soil. Newton-Euler equations about the centre of mass,
// integrated with semi-implicit (symplectic) Euler; the orientation advances by the exact rotation
// of the angular velocity over the step (Hairer, Lubich & Wanner 2006, ch. VII).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mass_properties.h"

namespace dibble::mechanism {

class FreeBody {
 public:
  // props.com is where the body frame's origin sits relative to the mesh; the body frame is
  // centred at the COM with the mesh's axes.
  FreeBody(const MassProps& props, const Vec3& com_position, const Vec3& gravity)
      : m_(props), x_(com_position), g_(gravity) {}
  void apply_load(const Vec3& force, const Vec3& torque_about_com) { f_ += force, t_ += torque_about_com; }
  void step(double dt) {
    const Eigen::Matrix3d R = q_.toRotationMatrix();
    const Eigen::Matrix3d I = R * m_.inertia * R.transpose();
    v_ += dt * (f_ / m_.mass + g_);
    w_ += dt * I.ldlt().solve(t_ - w_.cross(I * w_));
    x_ += dt * v_;
    const double a = w_.norm() * dt;
    if (a > 0) q_ = (Eigen::Quaterniond(Eigen::AngleAxisd(a, w_.normalized())) * q_).normalized();
    f_.setZero(), t_.setZero();
    time_ += dt;
  }
  const Vec3& position() const { return x_; }  // COM
  const Eigen::Quaterniond& orientation() const { return q_; }
  const Vec3& velocity() const { return v_; }
  const Vec3& angular_velocity() const { return w_; }
  double mass() const { return m_.mass; }
  double time() const { return time_; }

 private:
  MassProps m_;
  Vec3 x_, v_ = Vec3::Zero(), w_ = Vec3::Zero(), g_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Vec3 f_ = Vec3::Zero(), t_ = Vec3::Zero();
  double time_ = 0;
};

}  // namespace dibble::mechanism
