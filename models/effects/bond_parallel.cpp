// EDEM's "Hertz-Mindlin with bonding": a parallel bond (Potyondy & Cundall 2004, Int. J. Rock Mech.
// Min. Sci. 41, 1329-1364, sect. 2.3) between two spheres, formed at a formation time between pairs
// within the contact radius. Force and moment grow incrementally from zero (seed eq. 5):
//   dF_n = -v_n S_n A dt,  dF_t = -v_t S_t A dt,  dM_n = -w_n S_t J dt,  dM_t = -w_t S_n (J/2) dt,
//   A = pi R_B^2, J = pi R_B^4 / 2,
// with v_n, v_t the normal and tangential parts of the relative velocity at the bond centre and w_n,
// w_t those of the relative angular velocity. The bond breaks for good when (seed eq. 6)
//   sigma_max < -F_n / A + 2 |M_t| R_B / J   (tension + bending; J/2 is the disc's area moment I)
//   tau_max   <  |F_t| / A +  |M_n| R_B / J   (shear + torsion).
// How we read the seed's symbols (its eq. 5/6 have slips): A uses the bonded-disc radius R_B (the
// seed writes R); the torsion increment uses S_t and the bending increment S_n (the seed swaps the
// labels of w_n and w_t and writes S_n for torsion); "R" in eq. 6 is R_B; F_n is signed, positive in
// compression (so tension is -F_n > 0), M_t, F_t are magnitudes. S_n and S_t are stiffnesses per
// unit area [N/m^3], EDEM's unit (the seed prints N/m).
// The seed's "particle bonding radius 1.5 mm" is read as EDEM's contact radius (which pairs bond:
// centre distance <= R_c,i + R_c,j with R_c = max(r, bond_contact_radius)); the bonded-disc radius
// defaults to the seed's particle radius, 1 mm (Potyondy's radius multiplier 1).
// Tangential vectors (F_t, M_t) are kept in the plane normal to the current bond axis: projected
// and rescaled to their old length each step (a rigid rotation with the bond, as for Mindlin).
// State per bond: F_n, F_t (3), M_n, M_t (3).
#include <algorithm>
#include <cmath>

#include "../bond_lanes.h"
#include "../effect.h"
#include "lane_transpose.h"
#include "simd_variants.h"
#include "tangent_plane.h"

namespace dibble::models {
namespace {

// The batch paths (ParallelBond::step_batch and step_ends): step()'s operations, in its order, on
// arrays over the bonds of a batch (component d of bond k at [d][k]), one loop with independent
// lanes (core/simd_variants.h: SSE2, AVX2 and AVX-512 clones, the same bits).
struct Constants {
  double kt_area_dt, kn_half_polar_dt;  // S_t A dt, S_n J/2 dt
  double sn, st, area, polar, sigma, tau, rb, kb;
};

struct Work {
  alignas(32) double fn[BondBatch::kMax], mn[BondBatch::kMax];
  alignas(32) double f[3][BondBatch::kMax], m[3][BondBatch::kMax];  // F_t, M_t
  Vec3 ft(int k) const { return Vec3(f[0][k], f[1][k], f[2][k]); }
  Vec3 mt(int k) const { return Vec3(m[0][k], m[1][k], m[2][k]); }
};

void load_state(int nb, const double* state, int stride, Work& w) {
  if (stride == 8) {  // the law's own stride: two bonds at a time (core/lane_transpose.h)
    double* const to[8] = {w.fn, w.f[0], w.f[1], w.f[2], w.mn, w.m[0], w.m[1], w.m[2]};
    return gather_records(nb, state, to);
  }
  for (int k = 0; k < nb; ++k) {
    const double* s = state + size_t(k) * stride;
    w.fn[k] = s[0], w.mn[k] = s[4];
    for (int d = 0; d < 3; ++d) w.f[d][k] = s[1 + d], w.m[d][k] = s[5 + d];
  }
}

void store_state(int nb, const Work& w, double* state, int stride) {
  if (stride == 8) {
    const double* const from[8] = {w.fn, w.f[0], w.f[1], w.f[2], w.mn, w.m[0], w.m[1], w.m[2]};
    return scatter_records(nb, from, state);
  }
  for (int k = 0; k < nb; ++k) {
    double* s = state + size_t(k) * stride;
    s[0] = w.fn[k], s[4] = w.mn[k];
    for (int d = 0; d < 3; ++d) s[1 + d] = w.f[d][k], s[5 + d] = w.m[d][k];
  }
}

// rotate_into_plane (tangent_plane.h) without branches: unchanged when v.n == 0, zero when nothing
// is left after the projection, else projected and rescaled to its old length.
[[gnu::always_inline]] inline void rotate_lane(double (&v)[3], const double (&n)[3]) {
  const double c = (v[0] * n[0] + v[1] * n[1]) + v[2] * n[2];
  const double l2 = (v[0] * v[0] + v[1] * v[1]) + v[2] * v[2];
  const double p2 = l2 - c * c;
  const double f = std::sqrt(l2 / p2);  // NaN where p2 <= 0: not selected then
  const bool keep = c == 0.0, zero = p2 <= 1e-12 * l2;
  for (int d = 0; d < 3; ++d) {
    const double rotated = (v[d] - c * n[d]) * f;  // computed in every lane, then selected
    v[d] = keep ? v[d] : zero ? 0.0 : rotated;
  }
}

// The state as lanes (Work, after load_state) or in place as the bond list holds it, 8 doubles a
// bond (Records: the loop reads and writes them directly; GCC turns the stride-8 accesses into
// loads, shuffles and stores of whole records).
struct Lanes {
  Work& __restrict w;
  double& fn(int k) { return w.fn[k]; }
  double& mn(int k) { return w.mn[k]; }
  double& f(int d, int k) { return w.f[d][k]; }
  double& m(int d, int k) { return w.m[d][k]; }
};
struct Records {
  double* __restrict s;
  double& fn(int k) { return s[8 * k]; }
  double& mn(int k) { return s[8 * k + 4]; }
  double& f(int d, int k) { return s[8 * k + 1 + d]; }
  double& m(int d, int k) { return s[8 * k + 5 + d]; }
};

// The law's constants as locals of the loop (read through a reference they could alias the arrays
// the loop writes, and GCC would not vectorise).
struct LawLocals {
  double dt, sn, st, area, polar, rb, kt, kb, sigma, tau, k2;
  LawLocals(const Constants& c, double dt)
      : dt(dt), sn(c.sn), st(c.st), area(c.area), polar(c.polar), rb(c.rb), kt(c.kt_area_dt),
        kb(c.kn_half_polar_dt), sigma(c.sigma), tau(c.tau), k2(c.kb * c.kb) {}
};

// What the law gives for one bond: force and moment (zero when it breaks) and its BondBreak as a
// double (the loop keeps to doubles; the bytes are written after it).
struct LawOut {
  double fn, ft[3], torque[3], code;
};

// Bond k of one lane: step()'s operations in its order. The tangent-plane rotation, the
// increments of seed eq. 5 (grouping kept from step(): fn and mn take ((v * S) * A) * dt, the
// vectors v * (S A dt) with one factor), the new state (written before the break test: after it,
// GCC made them masked stores, which it cannot do for Records, and left the loop scalar), and
// eq. 6 (tension first):
//   sigma_max < -F_n/A + 2 |M_t| R_B/J <=> (2 R_B/J)^2 |M_t|^2 > a^2, a = sigma_max + F_n/A >= 0;
//   tau_max < |F_t|/A + |M_n| R_B/J <=> |F_t|^2 > b^2 A^2, b = tau_max - |M_n| R_B/J >= 0.
template <class State>
[[gnu::always_inline]] inline LawOut law_lane(const LawLocals& c, const double (&n)[3], const double (&v)[3],
                                              const double (&wr)[3], State& w, int k) {
  double f[3] = {w.f(0, k), w.f(1, k), w.f(2, k)}, m[3] = {w.m(0, k), w.m(1, k), w.m(2, k)};
  rotate_lane(f, n);
  rotate_lane(m, n);
  const double vn = (v[0] * n[0] + v[1] * n[1]) + v[2] * n[2];
  const double wn = (wr[0] * n[0] + wr[1] * n[1]) + wr[2] * n[2];
  const double fn = w.fn(k) - vn * c.sn * c.area * c.dt;
  const double mn = w.mn(k) - wn * c.st * c.polar * c.dt;
  for (int d = 0; d < 3; ++d) {
    f[d] -= (v[d] - vn * n[d]) * c.kt;
    m[d] -= (wr[d] - wn * n[d]) * c.kb;
  }
  w.fn(k) = fn, w.mn(k) = mn;
  for (int d = 0; d < 3; ++d) w.f(d, k) = f[d], w.m(d, k) = m[d];
  const double a = c.sigma + fn / c.area;
  const double bm = c.tau - std::fabs(mn) * c.rb / c.polar;
  const double tension = c.k2 * ((m[0] * m[0] + m[1] * m[1]) + m[2] * m[2]);
  const double shear = (f[0] * f[0] + f[1] * f[1]) + f[2] * f[2];
  const double b2area2 = bm * bm * c.area * c.area;
  const bool in_tension = (a < 0.0) | (tension > a * a), in_shear = (bm < 0.0) | (shear > b2area2);
  const bool broken = in_tension | in_shear;  // (a broken bond's state is left as advanced: it is removed)
  LawOut o;
  const double shear_code = in_shear ? 2.0 : 0.0;
  o.code = in_tension ? 1.0 : shear_code;
  o.fn = broken ? 0.0 : fn;
  for (int d = 0; d < 3; ++d) {
    o.ft[d] = broken ? 0.0 : f[d];
    o.torque[d] = broken ? 0.0 : mn * n[d] + m[d];
  }
  return o;
}

// The staged law (step_batch): the batch's geometry in, its outputs out.
DIBBLE_LANES inline void advance_lanes(const Constants& __restrict c, BondBatch& __restrict b, Work& __restrict w) {
  const int nb = b.count;
  const LawLocals cl(c, b.dt);
  Lanes state{w};
  alignas(64) double code[BondBatch::kMax];
  for (int k = 0; k < nb; ++k) {
    const double n[3] = {b.n[0][k], b.n[1][k], b.n[2][k]};
    const double v[3] = {b.v_rel[0][k], b.v_rel[1][k], b.v_rel[2][k]};
    const double wr[3] = {b.w_rel[0][k], b.w_rel[1][k], b.w_rel[2][k]};
    const LawOut o = law_lane(cl, n, v, wr, state, k);
    code[k] = o.code;
    b.fn[k] = o.fn;
    for (int d = 0; d < 3; ++d) b.ft[d][k] = o.ft[d], b.torque[d][k] = o.torque[d];
  }
  for (int k = 0; k < nb; ++k) b.brk[k] = static_cast<BondBreak>(static_cast<int>(code[k]));
}

DIBBLE_SIMD_VARIANTS(advance, (const Constants& __restrict c, BondBatch& __restrict b, Work& __restrict w),
                     advance_lanes, (c, b, w))

// The whole bond in one pass over the lanes (step_ends): the geometry (bond_lanes.h), the law and
// the loads, each lane's values kept in registers from one to the next instead of written to the
// batch's arrays and read back. The same operations in the same order as the staged path (the
// same law_lane), so the same bits.
template <class State>
DIBBLE_LANES inline void one_pass_lanes(const Constants& __restrict c, BondBatch& __restrict b,
                                        BondEnds& __restrict e, State w) {
  const int nb = b.count;
  const LawLocals cl(c, b.dt);
  alignas(64) double code[BondBatch::kMax];
  for (int k = 0; k < nb; ++k) {
    double n[3], dist, li, lj, v[3], wr[3];
    bond_axis_lane(e, b.ri[k], b.rj[k], k, n, dist, li, lj);
    bond_motion_lane(e, k, n, li, lj, v, wr);
    const LawOut o = law_lane(cl, n, v, wr, w, k);
    code[k] = o.code;
    bond_loads_lane(e, k, n, li, lj, o.fn, o.ft, o.torque);
  }
  // The break flags as bytes, after the loop (the loop itself keeps to doubles).
  for (int k = 0; k < nb; ++k) b.brk[k] = static_cast<BondBreak>(static_cast<int>(code[k]));
}

DIBBLE_LANES inline void one_pass_work(const Constants& c, BondBatch& b, BondEnds& e, Work& w) {
  one_pass_lanes(c, b, e, Lanes{w});
}
DIBBLE_LANES inline void one_pass_in_place(const Constants& c, BondBatch& b, BondEnds& e, double* s) {
  one_pass_lanes(c, b, e, Records{s});
}
DIBBLE_SIMD_VARIANTS(one_pass, (const Constants& __restrict c, BondBatch& __restrict b, BondEnds& __restrict e, Work& __restrict w),
                     one_pass_work, (c, b, e, w))
DIBBLE_SIMD_VARIANTS(one_pass_records, (const Constants& __restrict c, BondBatch& __restrict b, BondEnds& __restrict e, double* __restrict s),
                     one_pass_in_place, (c, b, e, s))

class ParallelBond final : public BondEffect {
 public:
  explicit ParallelBond(const ParamValues& p)
      : sn_(p.at("bond_normal_stiffness")), st_(p.at("bond_shear_stiffness")),
        sigma_(p.at("bond_normal_strength")), tau_(p.at("bond_shear_strength")),
        t_form_(p.at("bond_time")), rc_(p.at("bond_contact_radius")), rb_(p.at("bond_disc_radius")) {
    area_ = M_PI * rb_ * rb_;
    polar_ = 0.5 * M_PI * rb_ * rb_ * rb_ * rb_;
    kb_ = 2.0 * rb_ / polar_;
  }

  double formation_time() const override { return t_form_; }
  double contact_radius(double r) const override { return std::max(r, rc_); }
  BondStiffness stiffness() const override {
    return {sn_ * area_, st_ * area_, sn_ * 0.5 * polar_, st_ * polar_};
  }

  BondBreak step(const BondInput& in, BondOutput& out, double* s) const override {
    const Vec3& n = in.n;
    double fn = s[0], mn = s[4];
    Vec3 ft(s[1], s[2], s[3]), mt(s[5], s[6], s[7]);
    if (in.energy) out.stored = energy(fn, ft, mn, mt);  // what a bond that breaks now releases
    rotate_into_plane(ft, n);
    rotate_into_plane(mt, n);
    const double vn = in.v_rel.dot(n), wn = in.w_rel.dot(n);
    const Vec3 vt = in.v_rel - vn * n, wt = in.w_rel - wn * n;
    fn -= vn * sn_ * area_ * in.dt;
    ft -= vt * (st_ * area_ * in.dt);
    mn -= wn * st_ * polar_ * in.dt;
    mt -= wt * (sn_ * 0.5 * polar_ * in.dt);
    // sigma_max < -F_n/A + 2 |M_t| R_B/J  <=>  2 R_B/J |M_t| > a = sigma_max + F_n/A (no square root);
    // tau_max < |F_t|/A + |M_n| R_B/J    <=>  |F_t|/A > b = tau_max - |M_n| R_B/J.
    const double a = sigma_ + fn / area_;
    if (a < 0.0 || kb_ * kb_ * mt.squaredNorm() > a * a) return BondBreak::Tension;
    const double b = tau_ - std::fabs(mn) * rb_ / polar_;
    if (b < 0.0 || ft.squaredNorm() > b * b * area_ * area_) return BondBreak::Shear;
    out.fn = fn;
    out.ft = ft;
    out.torque = mn * n + mt;
    if (in.energy) out.stored = energy(fn, ft, mn, mt);
    s[0] = fn, s[4] = mn;
    s[1] = ft.x(), s[2] = ft.y(), s[3] = ft.z();
    s[5] = mt.x(), s[6] = mt.y(), s[7] = mt.z();
    return BondBreak::None;
  }

  void step_batch(BondBatch& b, double* state, int stride) const override {
    Work w;
    begin(b, state, stride, w);
    advance(constants(b.dt), b, w);
    end(b, state, stride, w);
  }

  void step_ends(BondBatch& b, BondEnds& e, double* state, int stride) const override {
    if (stride == 8 && !b.energy) {  // the common case: the states read and written in place
      one_pass_records(constants(b.dt), b, e, state);
      std::fill_n(b.stored, b.count, 0.0);
      return;
    }
    Work w;
    begin(b, state, stride, w);
    one_pass(constants(b.dt), b, e, w);
    end(b, state, stride, w);
  }

 private:
  Constants constants(double dt) const {
    return {st_ * area_ * dt, sn_ * 0.5 * polar_ * dt, sn_, st_, area_, polar_, sigma_, tau_, rb_, kb_};
  }
  // The states into lanes, and what a bond that breaks now releases.
  void begin(BondBatch& b, const double* state, int stride, Work& w) const {
    load_state(b.count, state, stride, w);
    if (b.energy)
      for (int k = 0; k < b.count; ++k) b.stored[k] = energy(w.fn[k], w.ft(k), w.mn[k], w.mt(k));
  }
  // The stored energy (now for an intact bond, before the step for one that broke: what it
  // released), and the states back.
  void end(BondBatch& b, double* state, int stride, const Work& w) const {
    if (b.energy) {
      for (int k = 0; k < b.count; ++k)
        if (b.brk[k] == BondBreak::None) b.stored[k] = energy(w.fn[k], w.ft(k), w.mn[k], w.mt(k));
    } else {
      std::fill_n(b.stored, b.count, 0.0);
    }
    store_state(b.count, w, state, stride);
  }
  // Elastic energy of the four linear springs, F^2 / (2 k) each: normal k = S_n A, shear S_t A,
  // torsion S_t J, bending S_n J / 2 (the stiffnesses of the increments above).
  double energy(double fn, const Vec3& ft, double mn, const Vec3& mt) const {
    auto e = [](double f2, double k) { return k > 0 ? 0.5 * f2 / k : 0.0; };
    return e(fn * fn, sn_ * area_) + e(ft.squaredNorm(), st_ * area_) + e(mn * mn, st_ * polar_) +
           e(mt.squaredNorm(), sn_ * 0.5 * polar_);
  }
  double sn_, st_, sigma_, tau_, t_form_, rc_, rb_;
  double area_, polar_, kb_;
};

const Registrar reg({
    "parallel", Role::Bond,
    "EDEM Hertz-Mindlin with bonding: parallel bond formed at bond_time, incremental force and moment, "
    "breaks on normal or shear stress (defaults: the seed's Table 1)",
    "Potyondy & Cundall 2004 (parallel bond); EDEM 2.x theory reference guide; seed eq. (5), (6)",
    {{"bond_normal_stiffness", "N/m^3", 2.4e6, 0.0, 1e18, "normal stiffness per unit area S_n"},
     {"bond_shear_stiffness", "N/m^3", 1.7e6, 0.0, 1e18, "shear stiffness per unit area S_t"},
     {"bond_normal_strength", "Pa", 2.35e5, 0.0, 1e15, "critical normal stress sigma_max"},
     {"bond_shear_strength", "Pa", 1.86e5, 0.0, 1e15, "critical shear stress tau_max"},
     {"bond_time", "s", 0.2, 0.0, 1e6, "bond formation time: pairs within the contact radius then bond"},
     {"bond_contact_radius", "m", 1.5e-3, 0.0, 10.0,
      "contact radius R_c: a pair bonds when its centre distance <= R_c,i + R_c,j, R_c = max(r, this)"},
     {"bond_disc_radius", "m", 1e-3, 1e-9, 10.0, "radius R_B of the bonded disc (A = pi R_B^2, J = pi R_B^4/2)"}},
    8,
    [](const ParamValues& p) { return std::make_unique<ParallelBond>(p); },
});

}  // namespace
}  // namespace dibble::models
