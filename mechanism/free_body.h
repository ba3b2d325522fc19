#pragma once
// A free rigid body (6 degrees of freedom) under gravity and applied loads: the simplest mechanism,
// for objects dropped into or pushed by the soil. Newton-Euler equations about the centre of mass,
// integrated with semi-implicit (symplectic) Euler; the orientation advances by the exact rotation
// of the angular velocity over the step (Hairer, Lubich & Wanner 2006, ch. VII).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <vector>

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
  // Checkpoints: t, x, v, w, q (w x y z), pending f and torque.
  std::vector<double> state() const {
    return {time_, x_.x(), x_.y(), x_.z(), v_.x(), v_.y(), v_.z(), w_.x(), w_.y(), w_.z(), q_.w(), q_.x(), q_.y(), q_.z(),
            f_.x(), f_.y(), f_.z(), t_.x(), t_.y(), t_.z()};
  }
  void set_state(const std::vector<double>& s) {
    if (s.size() != 20) throw std::invalid_argument("free body state needs 20 numbers");
    time_ = s[0], x_ = Vec3(s[1], s[2], s[3]), v_ = Vec3(s[4], s[5], s[6]), w_ = Vec3(s[7], s[8], s[9]);
    q_ = Eigen::Quaterniond(s[10], s[11], s[12], s[13]), f_ = Vec3(s[14], s[15], s[16]), t_ = Vec3(s[17], s[18], s[19]);
  }

 private:
  MassProps m_;
  Vec3 x_, v_ = Vec3::Zero(), w_ = Vec3::Zero(), g_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Vec3 f_ = Vec3::Zero(), t_ = Vec3::Zero();
  double time_ = 0;
};

}  // namespace dibble::mechanism
