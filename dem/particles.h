#pragma once
// Spheres stored as a structure of arrays: one contiguous array per quantity, indexed by the
// particle's current slot. Slots are re-ordered by spatial sorting; `id` is the stable identity.
#include <cstdint>
#include <string>
#include <vector>

#include "vec.h"

namespace dibble::dem {

class StateArchive;

struct Particles {
  std::vector<Vec3> x, v, w;     // position [m], velocity [m/s], angular velocity [rad/s]
  std::vector<Vec3> f, t;        // force [N], torque [N m] of the current step
  std::vector<Vec3> f_ext;       // applied external force, added every step [N] (loads, drivers)
  std::vector<double> r, m;      // radius [m], mass [kg]
  std::vector<double> inv_m, inv_i;  // 1/m, 1/I with I = 2/5 m r^2 (solid sphere); set both to 0 to
                                     // drive a particle kinematically (its v, w then stay as set)
  std::vector<int> mat;          // material index
  std::vector<int64_t> id;       // stable id, never reused
  std::vector<double> wall_hist; // wall-contact history, `wall_stride` doubles per particle
  std::vector<uint32_t> wall_mask; // bit w set while touching wall w (walls beyond 32 share bit 31)
  int wall_stride = 0;
  std::vector<double> mesh_hist; // mesh-contact slots (mesh_walls.h), `mesh_stride` doubles per particle
  int mesh_stride = 0;
  std::vector<uint8_t> mesh_contacts;  // mesh-contact slots in use
  int64_t next_id = 0;

  size_t size() const { return x.size(); }
  size_t add(const Vec3& pos, const Vec3& vel, double radius, int material, double density);
  void set_wall_stride(int stride);
  void set_mesh_stride(int stride);  // clears the mesh-contact slots
  // Re-orders slots: new slot k holds what old slot order[k] held (up to 2 threads share the arrays).
  void permute(const std::vector<uint32_t>& order, int threads = 1);
  // Removes the slots whose flag is set, keeping the others' relative order.
  void remove(const std::vector<uint8_t>& drop);
  double mass_total() const;
  void save(StateArchive& a, const std::string& key) const;  // checkpoint.cpp
  void load(const StateArchive& a, const std::string& key);
};

}  // namespace dibble::dem
