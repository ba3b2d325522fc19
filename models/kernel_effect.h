#pragma once
// Effects written as kernels, and their fusion into one call.
//
// A kernel is a plain struct with the effect's physics inline:
//   explicit K(const ParamValues&);                 // its parameter values
//   void apply(const ContactInput&, ContactOutput&, double* hist) const;
// KernelEffect<K> makes it an Effect the registry can hand out. Fused<K...> evaluates several kernels
// in one call, inlined into each other. A contact law is a chain of square roots and divisions that
// the processor can overlap only with work it sees nearby: the solver therefore hands a pair law
// batches of touching contacts (Effect::apply_batch), and a fused law runs each batch as one inlined
// loop (measured on the settled-bed benchmark: batching +7 %, the fused kernels inlined +4 % of the
// whole step; the same bits).
// A PairLaw uses a fusion when its contact effects, in evaluation order, are exactly a registered
// fusion's (FusionRegistrar, models/effects/fusions.cpp); otherwise it calls them one by one.
#include <array>
#include <concepts>
#include <cstddef>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "contact_lanes.h"
#include "effect.h"
#include "simd_variants.h"

namespace dibble::models {

template <class K>
class KernelEffect final : public Effect {
 public:
  explicit KernelEffect(const ParamValues& p) : k_(p) {}
  void apply(const ContactInput& in, ContactOutput& out, double* hist) const override { k_.apply(in, out, hist); }
  void apply_batch(const ContactInput* in, ContactOutput* out, double* const* hist, int offset, int n) const override {
    for (int k = 0; k < n; ++k) k_.apply(in[k], out[k], hist[k] + offset);
  }
  const K& kernel() const { return k_; }

 private:
  K k_;
};

// Kernels with a lane form (contact_lanes.h): apply_lanes(ContactLanes&, history offset), and
// lane_slots, how many history slots from its offset the lane form reads and writes.
template <class K>
concept HasLanes = requires(const K& k, ContactLanes& L) {
  k.apply_lanes(L, 0);
  { K::lane_slots } -> std::convertible_to<int>;
};

template <class K>
constexpr int lane_slots_of() {
  if constexpr (HasLanes<K>) return K::lane_slots;
  else return 0;
}

template <class... K>
class Fused final : public Effect {
 public:
  // parts: the pair law's bound KernelEffect<K>..., in order; offsets: their history offsets.
  Fused(const std::vector<const Effect*>& parts, const std::vector<int>& offsets)
      : k_(copy(parts, std::index_sequence_for<K...>{})) {
    for (size_t i = 0; i < sizeof...(K); ++i) off_[i] = offsets.at(i);
    for_slots([](int s) {  // the lane form gathers these slots into ContactLanes::h
      if (s >= ContactLanes::kMaxSlots) throw std::logic_error("fused law: history slot beyond ContactLanes::kMaxSlots");
    });
  }
  void apply(const ContactInput& in, ContactOutput& out, double* hist) const override {
    apply_all(in, out, hist, std::index_sequence_for<K...>{});
  }
  void apply_batch(const ContactInput* in, ContactOutput* out, double* const* hist, int offset, int n) const override {
    for (int k = 0; k < n; ++k) apply_all(in[k], out[k], hist[k] + offset, std::index_sequence_for<K...>{});
  }
  bool has_lanes() const override { return (HasLanes<K> && ...); }
  // L's inputs and outputs filled in by the caller; the history is gathered and scattered here.
  void apply_lanes(ContactLanes& L, double* const* hist, int offset) const override {
    if constexpr ((HasLanes<K> && ...)) {
      const int n = L.count;
      for_slots([&](int s) {
        for (int k = 0; k < n; ++k) L.h[s][k] = hist[k][offset + s];
      });
      switch (::dibble::simd_variant) {
        case ::dibble::SimdVariant::Avx512: lanes_avx512(L); break;
        case ::dibble::SimdVariant::Avx2: lanes_avx2(L); break;
        default: lanes_base(L);
      }
      for_slots([&](int s) {
        for (int k = 0; k < n; ++k) hist[k][offset + s] = L.h[s][k];
      });
    }
  }

 private:
  // f(s) for each history slot s (relative to the law's offset) some kernel's lane form uses.
  template <class F>
  void for_slots(F&& f) const {
    constexpr int slots[] = {lane_slots_of<K>()...};
    for (size_t i = 0; i < sizeof...(K); ++i)
      for (int s = 0; s < slots[i]; ++s) f(off_[i] + s);
  }
  template <size_t... I>
  [[gnu::always_inline]] void lanes_all(ContactLanes& L, std::index_sequence<I...>) const {
    if constexpr ((HasLanes<K> && ...)) (std::get<I>(k_).apply_lanes(L, off_[I]), ...);
  }
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(DIBBLE_NO_SIMD_VARIANTS)
  [[gnu::target("avx512f"), gnu::noinline]] void lanes_avx512(ContactLanes& L) const { lanes_all(L, std::index_sequence_for<K...>{}); }
  [[gnu::target("avx2"), gnu::noinline]] void lanes_avx2(ContactLanes& L) const { lanes_all(L, std::index_sequence_for<K...>{}); }
#else
  void lanes_avx512(ContactLanes& L) const { lanes_all(L, std::index_sequence_for<K...>{}); }
  void lanes_avx2(ContactLanes& L) const { lanes_all(L, std::index_sequence_for<K...>{}); }
#endif
  [[gnu::noinline]] void lanes_base(ContactLanes& L) const { lanes_all(L, std::index_sequence_for<K...>{}); }

  template <size_t... I>
  static std::tuple<K...> copy(const std::vector<const Effect*>& parts, std::index_sequence<I...>) {
    return {dynamic_cast<const KernelEffect<K>&>(*parts.at(I)).kernel()...};  // std::bad_cast if mis-registered
  }
  template <size_t... I>
  [[gnu::always_inline]] void apply_all(const ContactInput& in, ContactOutput& out, double* hist,
                                        std::index_sequence<I...>) const {
    (std::get<I>(k_).apply(in, out, hist + off_[I]), ...);
  }
  std::tuple<K...> k_;
  std::array<int, sizeof...(K)> off_{};
};

// A registered fusion: the effect names in evaluation order, and how to build it from the bound
// parts (KernelEffect<K> of exactly those kernels) and their history offsets.
struct FusionInfo {
  std::vector<std::string> names;
  std::function<std::unique_ptr<Effect>(const std::vector<const Effect*>&, const std::vector<int>&)> make;
};

class Fusions {
 public:
  static Fusions& instance();
  void add(FusionInfo f) { all_.push_back(std::move(f)); }
  const FusionInfo* find(const std::vector<std::string>& names) const {
    for (const auto& f : all_)
      if (f.names == names) return &f;
    return nullptr;
  }

 private:
  std::vector<FusionInfo> all_;
};

template <class... K>
struct FusionRegistrar {
  explicit FusionRegistrar(std::vector<std::string> names) {
    auto make = [](const std::vector<const Effect*>& parts, const std::vector<int>& offsets) {
      return std::unique_ptr<Effect>(std::make_unique<Fused<K...>>(parts, offsets));
    };
    Fusions::instance().add({std::move(names), make});
  }
};

}  // namespace dibble::models
