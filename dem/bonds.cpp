#include "bonds.h"
#include "reorder.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "neighbor.h"

namespace dibble::dem {

double bond_omega2_bound(const models::BondStiffness& k, double m, double r) {
  const double inertia = 0.4 * m * r * r, l = r;
  const double coupling = 2.0 * k.shear * l / std::sqrt(m * inertia);
  const double translation = 2.0 * std::max(k.normal, k.shear) / m + coupling;
  const double rotation = 2.0 * (k.shear * l * l + std::max(k.bending, k.torsion)) / inertia + coupling;
  return std::max(translation, rotation);
}

std::pair<double, int> BondList::max_omega_dt(const Particles& p, double dt) const {
  std::vector<double> w2(p.size(), 0.0);
  std::vector<int> count(p.size(), 0);
  for (size_t b = 0; b < size(); ++b) {
    if (!law[b]) continue;  // retired
    const auto k = law[b]->bond()->stiffness();
    // The lighter partner bounds both rows (conservative for unequal sizes).
    const size_t lo = p.m[si[b]] <= p.m[sj[b]] ? si[b] : sj[b];
    const double x = bond_omega2_bound(k, p.m[lo], p.r[lo]);
    w2[si[b]] += x, w2[sj[b]] += x;
    ++count[si[b]], ++count[sj[b]];
  }
  double best = 0;
  int nb = 0;
  for (size_t i = 0; i < p.size(); ++i)
    if (std::sqrt(w2[i]) * dt > best) best = std::sqrt(w2[i]) * dt, nb = count[i];
  return {best, nb};
}

void BondList::form(const Particles& p, const models::ContactModel& model, double time, double dt) {
  // Which laws form now?
  const int nm = static_cast<int>(model.materials().size());
  std::vector<const models::PairLaw*> now;
  for (int a = 0; a < nm; ++a)
    for (int b = a; b < nm; ++b) {
      const models::PairLaw* l = model.law(a, b);
      if (!l || !l->bond() || std::find(done_.begin(), done_.end(), l) != done_.end()) continue;
      if (time + 0.5 * dt < l->bond()->formation_time()) continue;
      if (std::find(now.begin(), now.end(), l) == now.end()) now.push_back(l);
    }
  if (now.empty()) return;
  compact_retired();
  done_.insert(done_.end(), now.begin(), now.end());
  const size_t n = p.size();
  if (n == 0) return;
  const int old_stride = stride_;
  for (const auto* l : now) stride_ = std::max(stride_, l->bond_slots());

  // Cell search with cells as wide as the largest bonding reach.
  double reach = 0;
  Vec3 lo = p.x[0], hi = p.x[0];
  for (size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(p.x[i]);
    hi = hi.cwiseMax(p.x[i]);
    for (const auto* l : now) reach = std::max(reach, 2.0 * l->bond()->contact_radius(p.r[i]));
  }
  CellGrid g;
  g.setup(lo, hi + Vec3::Constant(1e-9), reach, n);
  std::vector<int> cell(n);
  std::vector<uint32_t> start(g.ncells() + 1, 0), order(n);
  for (size_t i = 0; i < n; ++i) ++start[(cell[i] = g.cell_of(p.x[i])) + 1];
  for (int c = 0; c < g.ncells(); ++c) start[c + 1] += start[c];
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = static_cast<uint32_t>(i);
  }
  const size_t before = size();
  for (size_t i = 0; i < n; ++i) {
    const int c = cell[i];
    const int cx = c % g.nx, cy = (c / g.nx) % g.ny, cz = c / (g.nx * g.ny);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy, z = cz + dz;
          if (x < 0 || y < 0 || z < 0 || x >= g.nx || y >= g.ny || z >= g.nz) continue;
          const int cc = (z * g.ny + y) * g.nx + x;
          for (uint32_t k = start[cc]; k < start[cc + 1]; ++k) {
            const uint32_t j = order[k];
            if (p.id[j] <= p.id[i]) continue;  // each pair once, i the lower id
            const models::PairLaw* l = model.law(p.mat[i], p.mat[j]);
            if (std::find(now.begin(), now.end(), l) == now.end()) continue;
            const double reach_ij = l->bond()->contact_radius(p.r[i]) + l->bond()->contact_radius(p.r[j]);
            if ((p.x[i] - p.x[j]).squaredNorm() > reach_ij * reach_ij) continue;
            si.push_back(static_cast<uint32_t>(i));
            sj.push_back(j);
            id_i.push_back(p.id[i]);
            id_j.push_back(p.id[j]);
            law.push_back(l);
          }
        }
  }
  // State starts at zero (no force at formation); existing bonds keep theirs in a possibly wider stride.
  std::vector<double> st(size() * stride_, 0.0);
  for (size_t b = 0; b < before; ++b)
    std::copy_n(state.begin() + b * old_stride, old_stride, st.begin() + b * stride_);
  state.swap(st);
  breaking.assign(size(), 0);
  formed_ += static_cast<long>(size() - before);
  sort_by_slot();
}

void BondList::sort_by_slot() {
  // A counting sort by si, then each particle's few bonds by sj: the order std::sort on (si, sj)
  // gives (no pair is bonded twice), in linear time; it runs at every neighbour rebuild. The
  // gathers go into kept scratch arrays (swapped in): no allocation and no page faults per rebuild.
  const size_t nb = size();
  if (nb == 0) return;
  const uint32_t top = *std::max_element(si.begin(), si.end()) + 1;
  std::vector<uint32_t>& ord = sort_.ord;
  std::vector<uint32_t>& start = sort_.start;
  start.assign(size_t(top) + 1, 0);
  ord.resize(nb);
  for (uint32_t i : si) ++start[i + 1];
  for (uint32_t i = 0; i < top; ++i) start[i + 1] += start[i];
  sort_.fill.assign(start.begin(), start.end() - 1);
  for (uint32_t b = 0; b < nb; ++b) ord[sort_.fill[si[b]]++] = b;
  bool sorted = true;
  for (uint32_t i = 0; i < top; ++i) {
    auto first = ord.begin() + start[i], last = ord.begin() + start[i + 1];
    if (last - first > 1) std::sort(first, last, [&](uint32_t a, uint32_t b) { return sj[a] < sj[b]; });
    for (auto it = first; sorted && it != last; ++it) sorted = *it == static_cast<uint32_t>(it - ord.begin());
  }
  breaking.assign(nb, 0);
  if (sorted) return;  // (nothing moved since the last sort)
  // Only the bonds that change place are rewritten (dem/reorder.h): after a rebuild's re-sort of the
  // particles about a fifth move, and moving all 99k bonds' 100 bytes was most of a serial
  // millisecond per rebuild in the planting run.
  changed_positions(ord, sort_.moved);
  apply_changed(si, sort_.moved, ord, sort_.u32);
  apply_changed(sj, sort_.moved, ord, sort_.u32);
  apply_changed(id_i, sort_.moved, ord, sort_.i64);
  apply_changed(id_j, sort_.moved, ord, sort_.i64);
  apply_changed(law, sort_.moved, ord, sort_.law);
  apply_changed(state, sort_.moved, ord, sort_.state, static_cast<size_t>(stride_));
}

void BondList::compact(const std::vector<uint8_t>& drop) {
  // The kept runs between dropped bonds move down as blocks, from the first dropped bond on (a
  // step breaks a few of 1e5 bonds: moving each bond's fields one by one from the start cost a
  // serial millisecond a step in a planting run).
  const size_t nb = size();
  size_t out = static_cast<size_t>(std::find_if(drop.begin(), drop.begin() + nb, [](uint8_t d) { return d != 0; }) -
                                   drop.begin());
  const size_t sw = static_cast<size_t>(stride_);
  for (size_t b = out; b < nb;) {
    while (b < nb && drop[b]) ++b;
    size_t e = b;
    while (e < nb && !drop[e]) ++e;
    if (e > b && out != b) {  // [b, e) to [out, out + e - b): forward, out < b
      auto move = [&](auto& v) { std::copy(v.begin() + b, v.begin() + e, v.begin() + out); };
      move(si), move(sj), move(id_i), move(id_j), move(law);
      std::copy(state.begin() + b * sw, state.begin() + e * sw, state.begin() + out * sw);
    }
    out += e - b;
    b = e;
  }
  si.resize(out), sj.resize(out), id_i.resize(out), id_j.resize(out), law.resize(out);
  state.resize(out * sw);
  breaking.assign(out, 0);
  retired_ = 0;  // (a retired bond is dropped by every compaction: remap's and compact_retired()'s)
}

void BondList::remap(const Particles& p) {
  if (size() == 0) return;
  std::vector<int32_t> slot(p.next_id, -1);
  for (size_t k = 0; k < p.size(); ++k) slot[p.id[k]] = static_cast<int32_t>(k);
  std::vector<uint8_t> gone(size(), 0);
  for (size_t b = 0; b < size(); ++b) {
    si[b] = static_cast<uint32_t>(slot[id_i[b]]), sj[b] = static_cast<uint32_t>(slot[id_j[b]]);
    if (law[b] == nullptr) gone[b] = 1;  // retired (broken) since the last rebuild
    else if (slot[id_i[b]] < 0 || slot[id_j[b]] < 0) gone[b] = 1, ++lost_;  // a partner left the domain
  }
  compact(gone);
  sort_by_slot();
}

void BondList::record_break(const Particles& p, double time, size_t b) {
  const Vec3 d = p.x[si[b]] - p.x[sj[b]];
  const double dist = d.norm();
  const double li = bond_lever_arms(p.r[si[b]], p.r[sj[b]], dist).first;
  const auto mode = static_cast<models::BondBreak>(breaking[b]);
  events_.push_back({time, p.x[si[b]] - li * d / dist, id_i[b], id_j[b], mode});
  ++broken_;
  if (mode == models::BondBreak::Tension) ++broken_tension_;
}

void BondList::remove_broken(const Particles& p, double time) {
  compact_retired();
  for (size_t b = 0; b < size(); ++b)
    if (breaking[b]) record_break(p, time, b);
  compact(breaking);
}

void BondList::retire(const Particles& p, double time, const std::vector<uint32_t>& broken) {
  for (uint32_t b : broken) {
    record_break(p, time, b);
    breaking[b] = 0;
    law[b] = nullptr;
  }
  retired_ += broken.size();
}

void BondList::compact_retired() {
  if (retired_ == 0) return;
  std::vector<uint8_t> drop(size(), 0);
  for (size_t b = 0; b < size(); ++b) drop[b] = law[b] == nullptr;
  compact(drop);
}

std::vector<BrokenBond> BondList::take_events() {
  std::vector<BrokenBond> e;
  e.swap(events_);
  return e;
}

std::vector<int32_t> BondList::count_per_particle(size_t n) const {
  std::vector<int32_t> c(n, 0);
  for (size_t b = 0; b < size(); ++b)
    if (law[b]) ++c[si[b]], ++c[sj[b]];
  return c;
}

}  // namespace dibble::dem
