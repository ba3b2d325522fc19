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

#include "../effect.h"
#include "tangent_plane.h"

namespace dibble::models {
namespace {

class ParallelBond final : public BondEffect {
 public:
  explicit ParallelBond(const ParamValues& p)
      : sn_(p.at("bond_normal_stiffness")), st_(p.at("bond_shear_stiffness")),
        sigma_(p.at("bond_normal_strength")), tau_(p.at("bond_shear_strength")),
        t_form_(p.at("bond_time")), rc_(p.at("bond_contact_radius")), rb_(p.at("bond_disc_radius")) {
    area_ = M_PI * rb_ * rb_;
    polar_ = 0.5 * M_PI * rb_ * rb_ * rb_ * rb_;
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
    const double a = sigma_ + fn / area_, kb = 2.0 * rb_ / polar_;
    if (a < 0.0 || kb * kb * mt.squaredNorm() > a * a) return BondBreak::Tension;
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

 private:
  // Elastic energy of the four linear springs, F^2 / (2 k) each: normal k = S_n A, shear S_t A,
  // torsion S_t J, bending S_n J / 2 (the stiffnesses of the increments above).
  double energy(double fn, const Vec3& ft, double mn, const Vec3& mt) const {
    auto e = [](double f2, double k) { return k > 0 ? 0.5 * f2 / k : 0.0; };
    return e(fn * fn, sn_ * area_) + e(ft.squaredNorm(), st_ * area_) + e(mn * mn, st_ * polar_) +
           e(mt.squaredNorm(), sn_ * 0.5 * polar_);
  }
  double sn_, st_, sigma_, tau_, t_form_, rc_, rb_;
  double area_, polar_;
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
