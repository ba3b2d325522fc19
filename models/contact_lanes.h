#pragma once
// A batch of touching contacts of one pair law as arrays, one lane per contact (structure of
// arrays), for kernels that also have a lane form (apply_lanes) besides their per-contact apply().
// A kernel's lane form is the same operations as its apply(), in the same order, written as loops
// over independent lanes, so that a fused law (models/effects/fusions.cpp) can evaluate a batch with
// vector instructions (core/simd_variants.h: SSE2 or AVX2, no FMA) and give the same bits as one
// contact at a time. A select replaces each branch: both sides are computed and one is kept (a
// square root or division of a lane whose result is thrown away may be NaN; nothing traps:
// -fno-trapping-math). The energy bookkeeping has no lane form: with it on, the law runs contact by
// contact.
namespace dibble::models {

struct ContactLanes {
  static constexpr int kMax = 16;
  int count = 0;
  double e_eff = 0, g_eff = 0, dt = 0;  // one pair law: the same E*, G* for every lane
  // inputs (ContactInput)
  alignas(32) double n[3][kMax], v_rel[3][kMax], w_rel[3][kMax];
  alignas(32) double delta[kMax], r_eff[kMax], m_eff[kMax], roll_inertia[kMax], a[kMax];
  // outputs, accumulated in role order (ContactOutput)
  alignas(32) double fn[kMax], kn[kMax], ft[3][kMax], torque[3][kMax];
  // history slots of the lanes (slot s of lane k: h[s][k]), the law's whole layout
  static constexpr int kMaxSlots = 8;
  alignas(32) double h[kMaxSlots][kMax];

  // The outputs start from zero (as a ContactOutput does): a law's kernels add to them.
  void zero_outputs() {
    for (int k = 0; k < count; ++k) {
      fn[k] = 0.0, kn[k] = 0.0;
      for (int d = 0; d < 3; ++d) ft[d][k] = 0.0, torque[d][k] = 0.0;
    }
  }
};

// (x0 y0 + x1 y1) + x2 y2: Eigen's order for a 3-vector dot product (and squaredNorm), so that the
// lane forms give the bits of the kernels' Vec3 arithmetic.
[[gnu::always_inline]] inline double lane_dot(double x0, double x1, double x2, double y0, double y1, double y2) {
  return (x0 * y0 + x1 * y1) + x2 * y2;
}

}  // namespace dibble::models
