#include "particles.h"

#include <cmath>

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
  return x.size() - 1;
}

void Particles::set_wall_stride(int stride) {
  wall_stride = stride;
  wall_hist.assign(size() * stride, 0.0);
  wall_mask.assign(size(), 0);
}

template <class T>
static void apply_order(std::vector<T>& a, const std::vector<uint32_t>& order) {
  std::vector<T> out(order.size());
  for (size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}

void Particles::permute(const std::vector<uint32_t>& order) {
  apply_order(x, order);
  apply_order(v, order);
  apply_order(w, order);
  apply_order(f, order);
  apply_order(t, order);
  apply_order(f_ext, order);
  apply_order(r, order);
  apply_order(m, order);
  apply_order(inv_m, order);
  apply_order(inv_i, order);
  apply_order(mat, order);
  apply_order(id, order);
  apply_order(wall_mask, order);
  if (wall_stride > 0) {
    std::vector<double> h(order.size() * wall_stride);
    for (size_t k = 0; k < order.size(); ++k)
      for (int s = 0; s < wall_stride; ++s) h[k * wall_stride + s] = wall_hist[order[k] * wall_stride + s];
    wall_hist.swap(h);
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
