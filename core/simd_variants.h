#pragma once
// One loop body compiled three times, for the x86-64 baseline (SSE2: 2 doubles a lane), AVX2 (4)
// and AVX-512 (8), and the machine's best variant picked at run time (simd_variant), so one binary
// uses what each machine has:
//
//   DIBBLE_LANES inline void body(args) { ...loops over independent lanes... }
//   DIBBLE_SIMD_VARIANTS(name, (params), body, (args))   // defines void name(params)
//
// No variant may use FMA: a fused multiply-add rounds once instead of twice and the results would
// depend on the machine. AVX-512 implies FMA, and GCC contracts a * b + c into one by default, so
// the build sets -ffp-contract=off (CMakeLists.txt). With plain IEEE additions, multiplications,
// divisions and square roots in each lane, all variants give the same bits (the tests
// BondBatch.EqualsOneByOne... and ContactLanes.FusedBatchEqualsEffectsOneByOne... run each).
// Only for loops whose lanes are independent (no reductions).
// The build sets -fno-math-errno -fno-trapping-math (CMakeLists.txt): neither changes a result, but
// without them GCC keeps a branch per square root (errno) and per select (a compare may trap).
#include <cstdlib>

namespace dibble {
enum class SimdVariant { Baseline, Avx2, Avx512 };
inline const char* simd_name(SimdVariant v) {
  return v == SimdVariant::Avx512 ? "avx512" : v == SimdVariant::Avx2 ? "avx2" : "baseline";
}
}  // namespace dibble

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(DIBBLE_NO_SIMD_VARIANTS)
namespace dibble {
// Whether this machine can run variant v.
// (__builtin_cpu_init first: this runs among the static constructors, and GCC documents the call
// as needed there.)
inline bool simd_available(SimdVariant v) {
  __builtin_cpu_init();
  if (v == SimdVariant::Avx512) return __builtin_cpu_supports("avx512f");
  if (v == SimdVariant::Avx2) return __builtin_cpu_supports("avx2");
  return true;
}
// The variant that runs: the best the machine has, less what DIBBLE_NO_AVX512 or DIBBLE_NO_AVX2
// (set to anything) rule out. Tests switch it to compare the variants (all give the same bits).
inline SimdVariant simd_best() {
  if (simd_available(SimdVariant::Avx512) && !std::getenv("DIBBLE_NO_AVX512") && !std::getenv("DIBBLE_NO_AVX2"))
    return SimdVariant::Avx512;
  if (simd_available(SimdVariant::Avx2) && !std::getenv("DIBBLE_NO_AVX2")) return SimdVariant::Avx2;
  return SimdVariant::Baseline;
}
inline SimdVariant simd_variant = simd_best();
}  // namespace dibble
#define DIBBLE_LANES __attribute__((always_inline))
#define DIBBLE_SIMD_VARIANTS(name, params, body, args)                                 \
  __attribute__((target("avx512f"), noinline)) void name##_avx512 params { body args; } \
  __attribute__((target("avx2"), noinline)) void name##_avx2 params { body args; }     \
  __attribute__((noinline)) void name##_base params { body args; }                     \
  void name params {                                                                   \
    switch (::dibble::simd_variant) {                                                  \
      case ::dibble::SimdVariant::Avx512: name##_avx512 args; break;                    \
      case ::dibble::SimdVariant::Avx2: name##_avx2 args; break;                        \
      default: name##_base args;                                                       \
    }                                                                                  \
  }
#else
namespace dibble {
inline bool simd_available(SimdVariant v) { return v == SimdVariant::Baseline; }
inline SimdVariant simd_variant = SimdVariant::Baseline;
}  // namespace dibble
#define DIBBLE_LANES
#define DIBBLE_SIMD_VARIANTS(name, params, body, args) \
  void name params { body args; }
#endif
