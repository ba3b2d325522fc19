#pragma once
// The effect library's contract. A physical effect (Hertz normal force, Mindlin friction, a rolling
// resistance model, later cohesion, bonding, plasticity...) is one self-contained class that
//  - declares its parameters (name, unit, default, valid range, meaning),
//  - declares how many per-contact history slots it needs,
//  - registers itself by name in one role (normal, tangential, rolling, extra).
// A material pair's contact law is a composition of effects chosen by name (see contact_law.h).
// The idea of composing a law from sub-models follows LAMMPS GRANULAR (granular_model +
// gran_sub_mod_*) and LIGGGHTS contact_models.h; the code here is our own.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vec.h"

namespace dibble::models {

struct ContactLanes;  // contact_lanes.h

// Bond: a cohesive link between two particles that acts whether or not they touch (see BondEffect).
enum class Role { Normal, Tangential, Rolling, Extra, Bond };
const char* role_name(Role r);

struct ParamSpec {
  std::string name;  // key in the scenario's [[pairs]] table
  std::string unit;  // SI unit, "-" for dimensionless
  double def;        // default value
  double min, max;   // closed valid range
  std::string doc;   // meaning, one line
};

// Everything an effect may read about one contact. Built by the solver each step.
// Convention: n points from body j to body i; i is pushed along +n by a repulsive force.
struct ContactInput {
  Vec3 n;              // unit contact normal (j -> i)
  double delta;        // overlap [m], > 0 while touching
  double r_eff;        // R* = r_i r_j / (r_i + r_j), = r_i against a wall [m]
  double m_eff;        // m* = m_i m_j / (m_i + m_j), = m_i against a wall [kg]
  double roll_inertia; // I_r = 1/(1/(I_i+m_i r_i^2) + 1/(I_j+m_j r_j^2)) (Ai et al. 2011) [kg m^2]
  Vec3 v_rel;          // velocity of i relative to j at the contact point [m/s]
  Vec3 w_rel;          // omega_i - omega_j [rad/s]
  double e_eff;        // E*: 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j [Pa]
  double g_eff;        // G*: 1/G* = (2-nu_i)/G_i + (2-nu_j)/G_j [Pa]
  double dt;           // time step [s]
  bool energy = false; // fill ContactOutput::dissipated and stored (energy bookkeeping is on)
  double a;            // sqrt(R* delta) [m], set by PairLaw: Hertz and Mindlin stiffnesses are 2 E* a and 8 G* a
};

// What the effects produce, accumulated in role order: normal, tangential, rolling, extras.
struct ContactOutput {
  double fn = 0.0;          // normal force on i along +n (elastic + damping) [N]
  double kn = 0.0;          // normal contact stiffness dFn/d(delta) [N/m], for later roles
  Vec3 ft = Vec3::Zero();   // tangential force on i, acting at the contact point [N]
  Vec3 torque = Vec3::Zero();  // pure torque on i (j gets -torque) [N m]
  // Energy bookkeeping (System::energy, only when ContactInput::energy): each effect adds what its
  // own forces dissipated during this step (dashpots: c v^2 dt; Coulomb or rolling limits: limit force x slip) and the elastic
  // energy its springs hold now.
  double dissipated = 0.0;  // [J]
  double stored = 0.0;      // [J]
};

class Effect {
 public:
  virtual ~Effect() = default;
  // Adds this effect's contribution; `hist` points at this effect's own history slots.
  virtual void apply(const ContactInput& in, ContactOutput& out, double* hist) const = 0;
  // n contacts at once, contact k's own slots at hist[k] + offset (the solver batches touching
  // pairs: see kernel_effect.h for why). Each contact's result is the same as apply's.
  virtual void apply_batch(const ContactInput* in, ContactOutput* out, double* const* hist, int offset, int n) const {
    for (int k = 0; k < n; ++k) apply(in[k], out[k], hist[k] + offset);
  }
  // A lane form (contact_lanes.h: the whole batch as arrays, the same bits as apply on each, energy
  // bookkeeping off): only fused laws of kernels that all have one (kernel_effect.h).
  virtual bool has_lanes() const { return false; }
  virtual void apply_lanes(ContactLanes& /*L*/, double* const* /*hist*/, int /*offset*/) const {}
};

// --- bonds ---------------------------------------------------------------------------------------
// A bond links two particles from its formation until it breaks; it is evaluated on the solver's
// bond list (not the contact list), gap or overlap alike. The ordinary contact effects of the pair
// act in addition whenever the two spheres overlap, as in EDEM's "Hertz-Mindlin with bonding".
struct BondInput {
  Vec3 n;        // unit vector from j to i
  double dist;   // centre distance [m]
  double ri, rj; // radii [m]
  Vec3 v_rel;    // velocity of i relative to j at the bond centre [m/s]
  Vec3 w_rel;    // omega_i - omega_j [rad/s]
  double dt;     // time step [s]
  bool energy = false;  // fill BondOutput::stored
};

struct BondOutput {
  double fn = 0.0;             // normal force on i along +n (positive pushes apart) [N]
  Vec3 ft = Vec3::Zero();      // shear force on i, acting at the bond centre (j gets -ft) [N]
  Vec3 torque = Vec3::Zero();  // pure moment on i (j gets -torque) [N m]
  double stored = 0.0;         // elastic energy of the bond [J]; when it breaks, what it held (released)
};

struct BondStiffness {
  double normal;   // F_n = k dx [N/m]
  double shear;    // F_t = k dx_t [N/m]
  double bending;  // M_t = k dtheta [N m/rad]
  double torsion;  // M_n = k dphi [N m/rad]
};

enum class BondBreak : uint8_t { None = 0, Tension = 1, Shear = 2 };

// Up to kMax consecutive bonds of one law as arrays (structure of arrays, component c of bond k at
// [c][k], so that each stage is a loop the compiler vectorises): the solver fills the inputs (as
// BondInput), the law the outputs (as BondOutput) and brk (BondBreak::None for an intact bond).
struct BondEnds;  // bond_lanes.h

struct BondBatch {
  // 64 bonds a batch: the bonded bench bed 1.03-1.06x faster than with 32 (the per-batch work, the law's
  // call and its loop's entry and tail, over twice the bonds), 128 no faster; a batch (10 kB) and its
  // two ends' arrays (BondEnds, 15 kB) stay under the 32-48 kB L1 data cache of current x86 cores.
  // docs/benchmarks.md, "A per-step sensor scan by the threads that move the slots".
  static constexpr int kMax = 64;
  int count = 0;
  double dt = 0.0;
  bool energy = false;
  alignas(32) double n[3][kMax], v_rel[3][kMax], w_rel[3][kMax];
  alignas(32) double dist[kMax], ri[kMax], rj[kMax];
  alignas(32) double fn[kMax], stored[kMax];
  alignas(32) double ft[3][kMax], torque[3][kMax];
  BondBreak brk[kMax];
};

class BondEffect : public Effect {
 public:
  // Contact-list evaluation does nothing: the bond acts through the bond list.
  void apply(const ContactInput&, ContactOutput&, double*) const override {}
  // Doubles of state per bond: EffectInfo::history_slots of the registered effect.
  virtual double formation_time() const = 0;  // [s]
  // Contact radius of a particle of radius r: a pair bonds when dist <= R_c(r_i) + R_c(r_j).
  virtual double contact_radius(double r) const = 0;  // [m]
  // Advances the bond by one step; returns why it broke (then the output is zero and the bond is gone).
  virtual BondBreak step(const BondInput& in, BondOutput& out, double* state) const = 0;
  // The same for a batch of consecutive bonds of this law, bond k's state at state + k * stride.
  // Outputs, break flags and the intact bonds' states must equal step()'s bit for bit (the solver
  // calls only this; the test BondBatch.EqualsOneByOneInEverySimdVariant holds
  // the parallel bond to it); a broken bond's state
  // is left unspecified (the solver removes it). Laws override it to run each stage as one loop over
  // the batch (SIMD lanes across bonds).
  virtual void step_batch(BondBatch& b, double* state, int stride) const;
  // The whole step of a batch from its two ends (models/bond_lanes.h): the geometry (b.n, dist,
  // v_rel, w_rel; e.li, lj) from e's positions, velocities and spins and b.ri, rj, the law, and the
  // loads (e.f, ti, tj) from its outputs; b.brk and b.stored as step_batch leaves them. By default
  // three stages (bond_kinematics, step_batch, bond_loads); a law may do all in one pass over the
  // lanes, with the same bits (BondBatch.OnePassAndStagesEqualOneByOneInEverySimdVariant) and then leaves
  // b's geometry and outputs unspecified.
  virtual void step_ends(BondBatch& b, BondEnds& e, double* state, int stride) const;
  // The bond's stiffnesses, for the time-step check.
  virtual BondStiffness stiffness() const = 0;
};

using ParamValues = std::map<std::string, double>;

struct EffectInfo {
  std::string name;     // registry key, e.g. "hertz"
  Role role;
  std::string summary;  // one line for `dibble models`
  std::string source;   // where the formulas come from
  std::vector<ParamSpec> params;
  int history_slots = 0;  // per contact; for a bond effect, state doubles per bond
  std::function<std::unique_ptr<Effect>(const ParamValues&)> make;
  // The parameter that sets how strong the effect is, 0 = no effect (diagnosis fits it to the
  // misfit within its range); empty when the effect has no such single knob.
  std::string strength = {};
  // An extra effect that changes the normal force (plasticity): evaluated right after the normal
  // role, so that friction and rolling see the force it makes. Its history slots still come last.
  bool modifies_normal = false;
  // The top of the strength range a diagnosis searches by default: a strong but physical value for
  // the seed's 1 mm soil (0 = the parameter's own maximum). `dibble diagnose --range` overrides it.
  double diagnosis_max = 0;
  // The pair kinds where a diagnosis proposes it, every one where it is physically meaningful:
  // "particle-particle" (soil-soil), "particle-wall" (soil-tool). A scenario may put it anywhere.
  std::vector<std::string> diagnosis_pairs = {"particle-particle", "particle-wall"};
};

class Registry {
 public:
  static Registry& instance();
  // Throws std::logic_error on a duplicate name within a role or on a parameter name that two
  // effects declare with different units or ranges (pair parameters are shared by name).
  void add(EffectInfo info);
  const EffectInfo* find(Role role, const std::string& name) const;
  std::vector<const EffectInfo*> all() const;
  std::vector<std::string> names(Role role) const;

 private:
  std::vector<std::unique_ptr<EffectInfo>> effects_;
};

// Registers an effect at static-initialisation time. Used once per effect file, so adding an effect
// is adding one file in models/effects/ (CMake globs that folder; the library is linked whole).
struct Registrar {
  explicit Registrar(EffectInfo info) { Registry::instance().add(std::move(info)); }
};

}  // namespace dibble::models
