#pragma once
// Moving 3-vectors between the particle arrays (x, y, z of one slot side by side, as Vec3 holds
// them) and a batch's lanes (component d of lane k at [d][k]), two at a time with SSE2, which every
// x86-64 has: each slot's (x, y) read or written as one 16-byte pair and z alone, and the pairs of
// two slots swapped in registers. That is half the instructions of one double at a time (a
// stand-alone test of the bond gather, six vectors a bond from 10,000 slots: 5.1 -> 2.6 ns a
// bond; AVX2's gather instructions took 7.4). Data movement only: every value keeps its bits.
// Without SSE2 (another architecture), the plain loops.
#include <cstddef>
#include <cstdint>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dibble {

// The 3-vectors of A arrays at the given slots into lanes, to[a][d][k] = from[a][3 S[a][k] + d] for
// k < nk: all A for two slots before the next two (the loads of many cache lines in flight at once).
template <int A, int N>
inline void gather3_all(int nk, const uint32_t* const (&S)[A], const double* const (&from)[A], double (*const (&to)[A])[N]) {
  int k = 0;
#if defined(__SSE2__)
  for (; k + 1 < nk; k += 2)
    for (int a = 0; a < A; ++a) {
      const double *p = from[a] + 3 * size_t(S[a][k]), *q = from[a] + 3 * size_t(S[a][k + 1]);
      const __m128d pp = _mm_loadu_pd(p), pq = _mm_loadu_pd(q);
      _mm_storeu_pd(&to[a][0][k], _mm_unpacklo_pd(pp, pq));
      _mm_storeu_pd(&to[a][1][k], _mm_unpackhi_pd(pp, pq));
      _mm_storeu_pd(&to[a][2][k], _mm_loadh_pd(_mm_load_sd(p + 2), q + 2));
    }
#endif
  for (; k < nk; ++k)
    for (int a = 0; a < A; ++a) {
      const double* p = from[a] + 3 * size_t(S[a][k]);
      to[a][0][k] = p[0], to[a][1][k] = p[1], to[a][2][k] = p[2];
    }
}

// Records of R doubles (record k at from + k R) to lanes: to[f][k] = from[k R + f], f < R, k < nk,
// the lanes of field f at to[f]; R even. And back (scatter_records).
template <int R>
inline void gather_records(int nk, const double* from, double* const (&to)[R]) {
  static_assert(R % 2 == 0);
  int k = 0;
#if defined(__SSE2__)
  for (; k + 1 < nk; k += 2) {
    const double *p = from + size_t(k) * R, *q = p + R;
    for (int f = 0; f < R; f += 2) {
      const __m128d a = _mm_loadu_pd(p + f), b = _mm_loadu_pd(q + f);
      _mm_storeu_pd(&to[f][k], _mm_unpacklo_pd(a, b));
      _mm_storeu_pd(&to[f + 1][k], _mm_unpackhi_pd(a, b));
    }
  }
#endif
  for (; k < nk; ++k)
    for (int f = 0; f < R; ++f) to[f][k] = from[size_t(k) * R + f];
}

template <int R>
inline void scatter_records(int nk, const double* const (&from)[R], double* to) {
  static_assert(R % 2 == 0);
  int k = 0;
#if defined(__SSE2__)
  for (; k + 1 < nk; k += 2) {
    double *p = to + size_t(k) * R, *q = p + R;
    for (int f = 0; f < R; f += 2) {
      const __m128d a = _mm_loadu_pd(&from[f][k]), b = _mm_loadu_pd(&from[f + 1][k]);
      _mm_storeu_pd(p + f, _mm_unpacklo_pd(a, b));
      _mm_storeu_pd(q + f, _mm_unpackhi_pd(a, b));
    }
  }
#endif
  for (; k < nk; ++k)
    for (int f = 0; f < R; ++f) to[size_t(k) * R + f] = from[f][k];
}

#if defined(__SSE2__)
// A 3-vector at p as its (x, y) pair and z: read, written, added to, subtracted from.
inline void load3(const double* p, __m128d& xy, double& z) { xy = _mm_loadu_pd(p), z = p[2]; }
inline void store3(double* p, __m128d xy, double z) { _mm_storeu_pd(p, xy), p[2] = z; }
inline void add3(double* p, __m128d xy, double z) { _mm_storeu_pd(p, _mm_add_pd(_mm_loadu_pd(p), xy)), p[2] += z; }
inline void sub3(double* p, __m128d xy, double z) { _mm_storeu_pd(p, _mm_sub_pd(_mm_loadu_pd(p), xy)), p[2] -= z; }

// Lanes k and k + 1 of v as two slots' (x, y) pairs and their z.
template <int N>
inline void lane_pairs(const double (&v)[3][N], int k, __m128d& xy0, __m128d& xy1, double& z0, double& z1) {
  const __m128d x = _mm_loadu_pd(&v[0][k]), y = _mm_loadu_pd(&v[1][k]);
  xy0 = _mm_unpacklo_pd(x, y), xy1 = _mm_unpackhi_pd(x, y);
  z0 = v[2][k], z1 = v[2][k + 1];
}
#endif

}  // namespace dibble
