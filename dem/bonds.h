#pragma once
// The bond list: permanent links between particle pairs made by a pair law's bond effect
// (models/effects/bond_parallel.cpp). Bonds are kept by stable particle id, independent of the
// neighbour list, so a bond survives stretching beyond the neighbour cut-off and re-sorting of slots.
// Bonds form once per material pair, at the first step at or after the effect's formation time,
// between the pairs within the contact radius then (EDEM's behaviour; particles that arrive later
// do not bond). A broken bond is removed and never re-forms.
#include <cstdint>
#include <utility>
#include <vector>

#include "bond_lanes.h"
#include "contact_law.h"
#include "particles.h"

namespace dibble::dem {

class StateArchive;

struct BrokenBond {
  double time;      // [s]
  Vec3 position;    // bond centre when it broke [m]
  int64_t id_i, id_j;
  models::BondBreak mode;
};

using models::bond_lever_arms;  // bond_lanes.h: the lever arms to the bond centre

// Upper bound of the highest angular frequency of a particle (mass m, radius r) held by bonds of
// the given stiffnesses, from Gershgorin's theorem on the mass-normalised stiffness matrix (rows of
// translation: 2 max(k_n, k_t)/m + 2 k_t l/sqrt(m I); of rotation: 2 (k_t l^2 + max(k_b, k_tor))/I
// + 2 k_t l/sqrt(m I) per bond, l = r the lever arm, I = 2/5 m r^2). Velocity Verlet is stable
// for omega dt < 2. Returns omega^2 contributed by one bond [1/s^2].
double bond_omega2_bound(const models::BondStiffness& k, double m, double r);

class BondList {
 public:
  // Forms the bonds of every pair law whose formation time has come (time + dt/2 >= t_form) and has
  // not formed yet. Uses its own cell search, as the contact radius may exceed the neighbour cut-off.
  void form(const Particles& p, const models::ContactModel& model, double time, double dt);
  // After slots were permuted or particles removed: re-maps bonds to slots; bonds of removed
  // particles are dropped (counted in lost()).
  void remap(const Particles& p);
  // Removes the bonds flagged broken in the last evaluation, recording where they were.
  void remove_broken(const Particles& p, double time);
  // The force loop's way (dem/system.cpp): the bonds at `broken` (ascending) are recorded as
  // remove_broken does and retired in place (law set to null: the force loop skips them) instead of
  // moved out. Compacting a 1e5-bond list after each step with a break moved half of it on average,
  // 70 us a step serially in the planting run, where bonds break on most steps; the retired bonds go
  // at the next rebuild's remap or compact_retired(), which System does before anyone outside looks.
  void retire(const Particles& p, double time, const std::vector<uint32_t>& broken);
  void compact_retired();
  size_t retired() const { return retired_; }

  size_t size() const { return si.size(); }  // bonds held, retired ones included (System::bonds() has none)
  long formed() const { return formed_; }
  long broken() const { return broken_; }
  long broken_tension() const { return broken_tension_; }
  long lost() const { return lost_; }
  // Broken bonds since the last call (for output), in the order they broke.
  std::vector<BrokenBond> take_events();
  const std::vector<BrokenBond>& events() const { return events_; }
  // Largest bound of omega dt over the bonded particles (see bond_omega2_bound), and that
  // particle's bond count.
  std::pair<double, int> max_omega_dt(const Particles& p, double dt) const;
  // Intact bonds per slot (for frames).
  std::vector<int32_t> count_per_particle(size_t n) const;

  // Per bond, kept sorted by (si, sj): slots, stable ids, the law, state and the break flag.
  std::vector<uint32_t> si, sj;
  std::vector<int64_t> id_i, id_j;
  std::vector<const models::PairLaw*> law;
  std::vector<double> state;  // stride() doubles per bond
  std::vector<uint8_t> breaking;  // set by the force loop: models::BondBreak
  int stride() const { return stride_; }
  // Checkpoints (checkpoint.cpp); laws are stored as material pairs of `model`.
  void save(StateArchive& a, const std::string& key, const models::ContactModel& model) const;
  void load(const StateArchive& a, const std::string& key, const models::ContactModel& model);

 private:
  void sort_by_slot();
  // Keeps the bonds whose flag is 0, in order; the others are dropped.
  void compact(const std::vector<uint8_t>& drop);
  int stride_ = 0;
  struct SortScratch {  // sort_by_slot's working arrays, kept between rebuilds
    std::vector<uint32_t> ord, start, fill, u32, moved;
    std::vector<int64_t> i64;
    std::vector<const models::PairLaw*> law;
    std::vector<double> state;
  } sort_;
  std::vector<const models::PairLaw*> done_;  // laws that have formed their bonds
  long formed_ = 0, broken_ = 0, broken_tension_ = 0, lost_ = 0;
  size_t retired_ = 0;
  // Records bond b's break (its centre, the mode in breaking[b]).
  void record_break(const Particles& p, double time, size_t b);
  std::vector<BrokenBond> events_;
};

}  // namespace dibble::dem
