#pragma once
// One loop body compiled twice, for the x86-64 baseline (SSE2: 2 doubles a lane) and for AVX2 (4),
// and the machine's variant picked at run time (simd_use_avx2), so one binary uses what each machine has:
//
//   DIBBLE_LANES inline void body(args) { ...loops over independent lanes... }
//   DIBBLE_SIMD_VARIANTS(name, (params), body, (args))   // defines void name(params)
//
// Neither variant may use FMA (AVX2 does not imply it): a fused multiply-add rounds once instead of
// twice and the results would depend on the machine. With plain IEEE additions, multiplications,
// divisions and square roots in each lane, both variants give the same bits (the test
// BondBatch.EqualsOneByOne runs both). Only for loops whose lanes are independent (no reductions).
// The build sets -fno-math-errno -fno-trapping-math (CMakeLists.txt): neither changes a result, but
// without them GCC keeps a branch per square root (errno) and per select (a compare may trap).
#include <cstdlib>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(DIBBLE_NO_SIMD_VARIANTS)
namespace dibble {
// Whether the AVX2 variants run: the machine has AVX2 and DIBBLE_NO_AVX2 is unset (tests switch it to
// compare the two variants; both give the same bits).
// (__builtin_cpu_init first: this runs among the static constructors, and GCC documents the call
// as needed there.)
inline bool simd_has_avx2() { return __builtin_cpu_init(), __builtin_cpu_supports("avx2"); }
inline bool simd_use_avx2 = simd_has_avx2() && !std::getenv("DIBBLE_NO_AVX2");
}  // namespace dibble
#define DIBBLE_LANES __attribute__((always_inline))
#define DIBBLE_SIMD_VARIANTS(name, params, body, args)                             \
  __attribute__((target("avx2"), noinline)) void name##_avx2 params { body args; } \
  __attribute__((noinline)) void name##_base params { body args; }                 \
  void name params {                                                               \
    if (::dibble::simd_use_avx2) name##_avx2 args;                                 \
    else name##_base args;                                                         \
  }
#else
namespace dibble {
inline bool simd_use_avx2 = false;
inline bool simd_has_avx2() { return false; }
}  // namespace dibble
#define DIBBLE_LANES
#define DIBBLE_SIMD_VARIANTS(name, params, body, args) \
  void name params { body args; }
#endif
