#include "mesh_body.h"
#include "tri_closest.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dibble::dem {

MeshBody::MeshBody(std::string name, TriMesh mesh, int material, const Vec3& reference, MeshMotion motion)
    : name_(std::move(name)), mesh_(std::move(mesh)), material_(material), motion_(std::move(motion)),
      x0_(reference), x_(reference) {
  for (Vec3& v : mesh_.vertices) v -= reference;
  if (mesh_.edge_tri_start.empty()) mesh_.finalize();
  for (size_t t = 0; t < mesh_.size(); ++t) {
    local_normal_.push_back(mesh_.normal(t));
    area_.push_back(mesh_.area(t));
    const Vec3 c = (mesh_.corner(t, 0) + mesh_.corner(t, 1) + mesh_.corner(t, 2)) / 3.0;
    bound_r_.push_back(std::max({(mesh_.corner(t, 0) - c).norm(), (mesh_.corner(t, 1) - c).norm(),
                                 (mesh_.corner(t, 2) - c).norm()}));
    // Lengths and distances are unchanged by the body's motion: computed once here, so placing a
    // moving mesh each step costs three cross products per triangle, not three square roots.
    std::array<double, 3> scale{}, offset{};
    for (int k = 0; k < 3; ++k) {
      const Vec3 p0 = mesh_.corner(t, k), p1 = mesh_.corner(t, (k + 1) % 3), p2 = mesh_.corner(t, (k + 2) % 3);
      const Vec3 m = (p1 - p0).cross(local_normal_[t]);
      const double len = m.norm();
      if (!(len > 0)) continue;  // degenerate: m_k = 0 rejects nothing
      scale[k] = (p2 - p0).dot(m) > 0 ? -1.0 / len : 1.0 / len;  // outward: the opposite corner inside
      offset[k] = (p0 - c).dot(scale[k] * m);
    }
    edge_scale_.push_back(scale), edge_offset_.push_back(offset);
  }
  if (motion_.kind == MeshMotion::Kind::Table) {
    if (motion_.table.empty()) throw std::invalid_argument("mesh body '" + name_ + "': the motion table is empty");
    for (size_t k = 1; k < motion_.table.size(); ++k)
      if (!(motion_.table[k].t > motion_.table[k - 1].t))
        throw std::invalid_argument("mesh body '" + name_ + "': motion table times must increase (row " +
                                    std::to_string(k) + ")");
  }
  for (const Vec3& v : mesh_.vertices) max_vertex_r_ = std::max(max_vertex_r_, v.norm());
  tri_force.assign(mesh_.size(), Vec3::Zero());
  tri_force_total.assign(mesh_.size(), Vec3::Zero());
  move_to(0.0);
  // An External body stands at its reference pose until its driver first sets it (a fill placed
  // around it reads its world vertices before any step).
  if (!posed_) moved();
}

// Orientation after turning at constant omega for time t: q(t) = exp(omega t) q0 (world-frame spin).
static Quat spin(const Vec3& omega, double t) {
  const double a = omega.norm() * t;
  return a == 0 ? Quat::Identity() : Quat(Eigen::AngleAxisd(a, omega.normalized()));
}

void MeshBody::move_to(double t, int threads) {
  switch (motion_.kind) {
    case MeshMotion::Kind::External:
      return;
    case MeshMotion::Kind::Servo: {
      if (world_.empty()) x_ = x0_, q_ = Quat::Identity();
      w_.setZero();
      if (t + 1e-12 < motion_.servo_start) {
        v_.setZero();
        break;
      }
      const Vec3 a = motion_.servo_axis.normalized();
      if (servo_t_ >= 0) x_ += v_ * (t - servo_t_);  // the speed set at the previous update
      const double push = -load.force.dot(a);
      const double speed = std::clamp(motion_.servo_gain * (motion_.servo_force - push), -motion_.servo_max_speed,
                                      motion_.servo_max_speed);
      v_ = speed * a;
      servo_t_ = t;
      break;
    }
    case MeshMotion::Kind::Fixed:
      if (posed_) return;  // placed once: nothing to recompute each step
      x_ = x0_, q_ = Quat::Identity(), v_.setZero(), w_.setZero();
      break;
    case MeshMotion::Kind::Constant:
      x_ = x0_ + motion_.velocity * t;
      q_ = spin(motion_.omega, t);
      v_ = motion_.velocity;
      w_ = motion_.omega;
      break;
    case MeshMotion::Kind::Table: {
      const auto& tb = motion_.table;
      if (t <= tb.front().t || tb.size() == 1) {
        x_ = tb.front().x, q_ = tb.front().q, v_.setZero(), w_.setZero();
        break;
      }
      if (t >= tb.back().t) {
        x_ = tb.back().x, q_ = tb.back().q, v_.setZero(), w_.setZero();
        break;
      }
      const auto it = std::upper_bound(tb.begin(), tb.end(), t, [](double s, const PoseKey& k) { return s < k.t; });
      const PoseKey& k1 = *it;
      const PoseKey& k0 = *(it - 1);
      const double h = k1.t - k0.t, s = (t - k0.t) / h;
      // Linear position, slerp orientation (constant speed within a segment).
      x_ = k0.x + s * (k1.x - k0.x);
      q_ = k0.q.slerp(s, k1.q);
      v_ = (k1.x - k0.x) / h;
      const Eigen::AngleAxisd rel(k1.q * k0.q.inverse());
      w_ = rel.axis() * (rel.angle() > M_PI ? rel.angle() - 2 * M_PI : rel.angle()) / h;
      break;
    }
  }
  moved();
}

void MeshBody::set_state(const Vec3& x, const Quat& q, const Vec3& v, const Vec3& w) {
  x_ = x, q_ = q.normalized(), v_ = v, w_ = w;
  moved();
}

void MeshBody::moved() {
  R_ = q_.toRotationMatrix();
  posed_ = true;
  stale_ = true;
}

double MeshBody::max_displacement_since(const Vec3& x, const Quat& q) const {
  // |(x_ + R v) - (x + R0 v)| <= |x_ - x| + |(R R0^T - I)(R0 v)| <= |x_ - x| + 2 sin(a/2) |v| for the
  // rotation R R0^T by the angle a; sin(a/2) is the vector part's length of the unit quaternion
  // q_ q^-1 (either sign, and a or 2 pi - a alike).
  const double chord = 2.0 * (q_ * q.conjugate()).vec().norm();
  return (x_ - x).norm() + chord * max_vertex_r_;
}

double MeshBody::surface_distance(const Vec3& x, double reach) const {
  place();
  double best = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t < mesh_.size(); ++t) {
    const double r = std::min(reach, best) + bound_r_[t];
    if ((x - world_centroid_[t]).squaredNorm() > r * r) continue;
    const auto& tri = mesh_.tris[t];
    best = std::min(best, std::sqrt(closest_on_triangle(x, world_[tri[0]], world_[tri[1]], world_[tri[2]]).dist2));
  }
  return best < reach ? best : std::numeric_limits<double>::infinity();
}

Vec3 MeshBody::vertex_at(size_t k) const { return x_ + R_ * mesh_.vertices[k]; }

Vec3 MeshBody::normal_at(size_t t) const { return R_ * local_normal_[t]; }

MeshBody::PlacedTriangle MeshBody::placed_triangle(size_t t) const {
  const auto& tri = mesh_.tris[t];
  PlacedTriangle p{vertex_at(tri[0]), vertex_at(tri[1]), vertex_at(tri[2]), normal_at(t), Vec3::Zero()};
  p.centroid = (p.a + p.b + p.c) / 3.0;  // as place() sums the placed corners
  return p;
}

void MeshBody::place(int threads) const {
  if (!stale_) return;
  // Each vertex and triangle on its own: the same values on any number of threads.
  const int nt = mesh_.size() >= kParallelTriangles ? std::max(1, threads) : 1;
  const long nv = static_cast<long>(mesh_.vertices.size()), ntri = static_cast<long>(mesh_.size());
  world_.resize(nv);
  world_normal_.resize(ntri);
  world_centroid_.resize(ntri);
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
#pragma omp for schedule(static)
  for (long k = 0; k < nv; ++k) world_[k] = vertex_at(k);
  // Per-triangle normal and centroid, for the cheap rejection tests of the contact search.
#pragma omp for schedule(static)
  for (long t = 0; t < ntri; ++t) {
    const auto& tri = mesh_.tris[t];
    world_normal_[t] = normal_at(t);
    world_centroid_[t] = (world_[tri[0]] + world_[tri[1]] + world_[tri[2]]) / 3.0;
  }
  }
  stale_ = false;
}

}  // namespace dibble::dem
