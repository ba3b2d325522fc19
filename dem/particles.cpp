#include "particles.h"
#include "reorder.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace dibble::dem {

size_t Particles::add(const Vec3& pos, const Vec3& vel, double radius, int material, double density) {
  const double mass = density * 4.0 / 3.0 * M_PI * radius * radius * radius;
  x.push_back(pos);
  v.push_back(vel);
  w.push_back(Vec3::Zero());
  f.push_back(Vec3::Zero());
  t.push_back(Vec3::Zero());
  f_ext.push_back(Vec3::Zero());
  r.push_back(radius);
  m.push_back(mass);
  inv_m.push_back(1.0 / mass);
  inv_i.push_back(1.0 / (0.4 * mass * radius * radius));
  mat.push_back(material);
  id.push_back(next_id++);
  wall_hist.resize(wall_hist.size() + wall_stride, 0.0);
  wall_mask.push_back(0);
  mesh_hist.resize(mesh_hist.size() + mesh_stride, 0.0);
  mesh_contacts.push_back(0);
  return x.size() - 1;
}

void Particles::set_wall_stride(int stride) {
  wall_stride = stride;
  wall_hist.assign(size() * stride, 0.0);
  wall_mask.assign(size(), 0);
}

void Particles::set_mesh_stride(int stride) {
  mesh_stride = stride;
  mesh_hist.assign(size() * stride, 0.0);
  mesh_contacts.assign(size(), 0);
}

// The re-ordered copy goes into a scratch vector kept per element type, which then takes the old
// array's storage: re-sorting every few steps reuses memory instead of faulting in fresh pages (a
// profile of a dense bed showed ~15 % of its time in page faults, memmove and memset).
template <class T, int Kind = 0>  // Kind 1: the strided histories (n x stride), apart from the n-long arrays
static std::vector<T>& scratch() {
  static thread_local std::vector<T> s;
  return s;
}

template <class T>
static void apply_order(std::vector<T>& a, const std::vector<uint32_t>& order) {
  std::vector<T>& out = scratch<T>();
  out.resize(order.size());
  for (size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}

static void apply_strided(std::vector<double>& a, int stride, const std::vector<uint32_t>& order) {
  if (stride <= 0) return;
  std::vector<double>& out = scratch<double, 1>();
  out.resize(order.size() * stride);
  for (size_t k = 0; k < order.size(); ++k)
    std::copy_n(a.begin() + static_cast<long>(order[k]) * stride, stride, out.begin() + static_cast<long>(k) * stride);
  a.swap(out);
}

// Each array is moved on its own, so two threads share the arrays out: the same result, bit for bit.
// (At a rebuild the main thread moved them all while the other waited: 1-2 % of a 2-thread dense
// run's samples.) The split balances bytes: positions to forces and the mesh histories (6 x 24 B +
// up to 44 doubles), the scalars and the planar-wall histories (about 60 B + up to 35 doubles).
void Particles::permute(const std::vector<uint32_t>& order, int threads) {
  const int nt = order.size() >= 4096 ? std::min(2, std::max(1, threads)) : 1;
  // A re-ordering of all slots that leaves most in place (a rebuild's re-sort): only the changed
  // slots are rewritten (dem/reorder.h; the full gather moved every particle's 840 bytes,
  // histories included, a millisecond of each rebuild in the planting run). A selection (remove)
  // or a shuffle is gathered whole.
  std::vector<uint32_t> moved;  // (a local: both sections read the caller's list)
  bool few = order.size() == size();
  if (few) {
    changed_positions(order, moved);
    few = moved.size() < order.size() / 2;
  }
  if (few && moved.empty()) return;
  auto mv = [&](auto& a) {
    apply_changed(a, moved, order, scratch<typename std::decay_t<decltype(a)>::value_type>());
  };
  auto mv_strided = [&](std::vector<double>& a, int stride) {  // the histories' own scratch
    if (stride > 0) apply_changed(a, moved, order, scratch<double, 1>(), static_cast<size_t>(stride));
  };
#pragma omp parallel sections num_threads(nt) if (nt > 1)
  {
#pragma omp section
    {
      if (few) {
        mv(x), mv(v), mv(w), mv(f), mv(t), mv(f_ext);
        mv_strided(mesh_hist, mesh_stride);
      } else {
        apply_order(x, order), apply_order(v, order), apply_order(w, order);
        apply_order(f, order), apply_order(t, order), apply_order(f_ext, order);
        apply_strided(mesh_hist, mesh_stride, order);
      }
    }
#pragma omp section
    {
      if (few) {
        mv(r), mv(m), mv(inv_m), mv(inv_i), mv(mat), mv(id), mv(wall_mask), mv(mesh_contacts);
        mv_strided(wall_hist, wall_stride);
      } else {
        apply_order(r, order), apply_order(m, order), apply_order(inv_m, order);
        apply_order(inv_i, order), apply_order(mat, order), apply_order(id, order);
        apply_order(wall_mask, order), apply_order(mesh_contacts, order);
        apply_strided(wall_hist, wall_stride, order);
      }
    }
  }
}

void Particles::remove(const std::vector<uint8_t>& drop) {
  std::vector<uint32_t> keep;
  for (size_t i = 0; i < size(); ++i)
    if (!drop[i]) keep.push_back(static_cast<uint32_t>(i));
  permute(keep);
}

double Particles::mass_total() const {
  double s = 0;
  for (double mi : m) s += mi;
  return s;
}

}  // namespace dibble::dem
