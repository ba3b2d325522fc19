#pragma once
// A rigid body made of triangle meshes, with a reference point about which its torque is
// reported. Its pose follows a prescribed motion (fixed, constant velocity and spin, or a table of
// time vs pose) or is set from outside every step (the coupling to the mechanism does this).
#include <array>
#include <string>
#include <vector>

#include "trimesh.h"

namespace dibble::dem {

class StateArchive;

using Quat = Eigen::Quaterniond;

struct PoseKey {
  double t = 0;                  // [s]
  Vec3 x = Vec3::Zero();         // reference-point position [m]
  Quat q = Quat::Identity();     // orientation relative to the mesh as loaded
};

struct MeshMotion {
  enum class Kind { Fixed, Constant, Table, External, Servo };
  Kind kind = Kind::Fixed;
  // Servo: a force-controlled press (the lid of a shear box). From servo_start the body translates
  // along `servo_axis` at v = clamp(servo_gain (F_target - N), -servo_max_speed, servo_max_speed),
  // N = -load . axis the particles' push against the axis at the previous evaluation; before it,
  // it stays where placed. A first-order controller: the force settles to the target within a
  // few 1 / (gain k) of the bed's stiffness k.
  Vec3 servo_axis = -Vec3::UnitZ();
  double servo_force = 0;        // target [N]
  double servo_gain = 1e-4;      // [m/s per N]
  double servo_max_speed = 0.05; // [m/s]
  double servo_start = 0;        // [s]
  Vec3 velocity = Vec3::Zero();  // Constant: the reference point moves at v [m/s] ...
  Vec3 omega = Vec3::Zero();     // ... and the body turns at omega about it [rad/s]
  std::vector<PoseKey> table;    // Table: position linear, orientation slerp between keys; the
                                 // first/last pose is held before/after the table
};

// Force and torque on a body [N, N m]; torque about the body's reference point.
struct BodyLoad {
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
};

// A mesh of at least this many triangles shares its per-step work (placing it, its contact
// geometry, its binning) among the threads; a smaller one is not worth waking them for.
inline constexpr size_t kParallelTriangles = 1024;

class MeshBody {
 public:
  // `mesh` in world coordinates at t = 0; `reference` is the reference point at t = 0.
  MeshBody(std::string name, TriMesh mesh, int material, const Vec3& reference, MeshMotion motion = {});

  const std::string& name() const { return name_; }
  int material() const { return material_; }
  const TriMesh& mesh() const { return mesh_; }  // body frame: coordinates relative to the reference point
  const MeshMotion& motion() const { return motion_; }
  size_t triangles() const { return mesh_.size(); }

  // Pose and velocity at time t from the prescribed motion (no-op for External). `threads` share
  // the world vertices of a large mesh (the same values on any number).
  void move_to(double t, int threads = 1);
  // External driving: pose and velocity for the coming step (angular velocity in the world frame).
  void set_state(const Vec3& x, const Quat& q, const Vec3& v, const Vec3& w);

  // Whether the body takes contacts. A body without them is still moved and written, but the
  // particles pass through it (the coupled planter before it starts: coupling.idle_planter).
  bool contacts() const { return contacts_; }
  void set_contacts(bool on) { contacts_ = on; }

  const Vec3& position() const { return x_; }
  const Quat& orientation() const { return q_; }
  const Vec3& velocity() const { return v_; }
  const Vec3& angular_velocity() const { return w_; }
  // Rigid-body velocity of the material point at world position p: v + omega x (p - x_ref).
  Vec3 velocity_at(const Vec3& p) const { return v_ + w_.cross(p - x_); }
  // The mesh at its present pose. A body is placed when first read after it moved, not when it
  // moves: a moving mesh's contacts read only the triangles near a particle (placed_triangle), so
  // placing all of it every step was wasted (the dense benchmark's punch: 17 us of a 600 us step).
  // Readers on several threads at once call place() first, from one.
  const std::vector<Vec3>& world_vertices() const { return place(), world_; }
  const Vec3& world_normal(size_t t) const { return place(), world_normal_[t]; }
  const Vec3& world_centroid(size_t t) const { return place(), world_centroid_[t]; }
  // Places the whole mesh if it moved since it was last placed; `threads` share a large mesh (the
  // same values on any number).
  void place(int threads = 1) const;
  // Triangle t at the present pose without placing the rest: the values place() gives it, to the bit
  // (the same functions compute both).
  struct PlacedTriangle {
    Vec3 a, b, c, n, centroid;
  };
  PlacedTriangle placed_triangle(size_t t) const;
  // An upper bound of how far any vertex is now from where it was at the pose (x, q): the
  // translation plus the chord 2 sin(angle / 2) of the rotation between them times the farthest
  // vertex's distance from the reference point.
  double max_displacement_since(const Vec3& x, const Quat& q) const;
  double bounding_radius(size_t t) const { return bound_r_[t]; }  // about the centroid
  double area(size_t t) const { return area_[t]; }
  // Triangle t's edge planes, which move with it: edge k (corner k to k + 1) has the outward
  // in-plane unit normal m_k = (corner k+1 - corner k) x n * edge_scale(t)[k] (a signed inverse
  // length; 0 for a degenerate edge) at the distance edge_offset(t)[k] from the centroid.
  const std::array<double, 3>& edge_scale(size_t t) const { return edge_scale_[t]; }
  const std::array<double, 3>& edge_offset(size_t t) const { return edge_offset_[t]; }
  // Distance from x to the body's surface (its nearest triangle) when below `reach`, else +inf;
  // triangles whose bounding sphere lies beyond reach are not looked at.
  double surface_distance(const Vec3& x, double reach) const;

  // Loads of the last force evaluation, and their running sums over all steps. A consumer that
  // wants an average over an interval keeps the sums and step count at its start and takes
  // differences (several consumers, each with its own interval, share one set of sums).
  BodyLoad load;
  std::vector<Vec3> tri_force;        // force on each triangle [N]
  BodyLoad load_total;
  std::vector<Vec3> tri_force_total;
  long steps_total = 0;

  // Checkpoints (checkpoint.cpp): pose, velocity and loads, exactly (no re-normalisation).
  void save_state(StateArchive& a, const std::string& key) const;
  void load_state(const StateArchive& a, const std::string& key);

 private:
  void moved();                              // the pose changed: the mesh is placed when next read
  Vec3 vertex_at(size_t k) const;            // vertex k at the present pose
  Vec3 normal_at(size_t t) const;            // triangle t's normal at the present pose
  double servo_t_ = -1;  // time of the last servo update (-1: not started)
  bool contacts_ = true;
  std::string name_;
  TriMesh mesh_;
  int material_;
  MeshMotion motion_;
  Vec3 x0_;
  Vec3 x_, v_ = Vec3::Zero(), w_ = Vec3::Zero();
  Quat q_ = Quat::Identity();
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();  // q_ as a rotation matrix
  bool posed_ = false;                                // a pose was set (an External body's driver may not have yet)
  // The placed mesh (world coordinates), written by the const place(): a cache of what the pose
  // determines; stale_ says the pose changed since.
  mutable std::vector<Vec3> world_, world_normal_, world_centroid_;
  mutable bool stale_ = true;
  std::vector<Vec3> local_normal_;
  std::vector<double> area_, bound_r_;
  double max_vertex_r_ = 0;  // the farthest vertex's distance from the reference point
  std::vector<std::array<double, 3>> edge_scale_, edge_offset_;
};

}  // namespace dibble::dem
