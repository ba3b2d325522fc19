#pragma once
// Re-ordering arrays in place when most elements stay where they are (a rebuild's re-sort by cell:
// a particle that enters another cell shifts the slots between by one, about a fifth of them in the
// planting run). Only the changed positions are rewritten, their elements gathered into a scratch
// buffer first and then stored, so the result is a full gather's, element for element. Used by
// Particles::permute and BondList::sort_by_slot.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dibble::dem {

// The positions k that receive another element (order[k] != k), ascending, into `changed`.
inline void changed_positions(const std::vector<uint32_t>& order, std::vector<uint32_t>& changed) {
  changed.clear();
  for (uint32_t k = 0; k < order.size(); ++k)
    if (order[k] != k) changed.push_back(k);
}

// a[k] becomes the old a[order[k]] for each k in `changed`; `stride` elements per position
// (histories, bond states). `tmp` is the caller's scratch, kept between calls.
template <class T>
void apply_changed(std::vector<T>& a, const std::vector<uint32_t>& changed, const std::vector<uint32_t>& order,
                   std::vector<T>& tmp, size_t stride = 1) {
  if (stride == 0) return;
  tmp.resize(changed.size() * stride);
  for (size_t m = 0; m < changed.size(); ++m)
    std::copy_n(a.begin() + order[changed[m]] * stride, stride, tmp.begin() + m * stride);
  for (size_t m = 0; m < changed.size(); ++m)
    std::copy_n(tmp.begin() + m * stride, stride, a.begin() + changed[m] * stride);
}

}  // namespace dibble::dem
