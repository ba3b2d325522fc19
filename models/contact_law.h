#pragma once
// A material pair's contact law: the chosen effects in role order, each with its parameter values
// and its slice of the contact's history. Built once from the scenario; evaluated per contact.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "contact_lanes.h"
#include "effect.h"
#include "material.h"

namespace dibble::models {

struct EffectChoice {
  Role role;
  std::string name;  // registry name; "none" switches the role off
};

struct ComposedEffect {
  const EffectInfo* info;
  ParamValues values;
  int history_offset;
  std::unique_ptr<Effect> impl;
};

// A contact's inputs into the next lane of L (a wall contact: computed one at a time); returns the lane.
inline int push_lane(ContactLanes& L, const ContactInput& in) {
  const int k = L.count++;
  for (int d = 0; d < 3; ++d) L.n[d][k] = in.n[d], L.v_rel[d][k] = in.v_rel[d], L.w_rel[d][k] = in.w_rel[d];
  L.delta[k] = in.delta, L.r_eff[k] = in.r_eff, L.m_eff[k] = in.m_eff, L.roll_inertia[k] = in.roll_inertia;
  return k;
}

// Lane k's outputs as one contact's (no energy terms: the lane form has none).
inline ContactOutput lane_output(const ContactLanes& L, int k) {
  ContactOutput out;
  out.fn = L.fn[k];
  for (int d = 0; d < 3; ++d) out.ft[d] = L.ft[d][k], out.torque[d] = L.torque[d][k];
  return out;
}

class PairLaw {
 public:
  // Throws std::invalid_argument naming the unknown effect or the out-of-range parameter.
  // allow_fusion: use a registered fusion of the contact effects when one matches (kernel_effect.h;
  // the same results, faster); false calls them one by one.
  PairLaw(const Material& a, const Material& b, const std::vector<EffectChoice>& choices,
          const ParamValues& values, bool allow_fusion = true);

  void apply(ContactInput& in, ContactOutput& out, double* hist) const { apply_batch(&in, &out, &hist, 1); }
  // n contacts at once (contact k's history at hist[k]); the same results as apply() on each.
  void apply_batch(ContactInput* in, ContactOutput* out, double* const* hist, int n) const {
    for (int k = 0; k < n; ++k) {
      in[k].e_eff = e_eff_;
      in[k].g_eff = g_eff_;
      in[k].a = std::sqrt(in[k].r_eff * in[k].delta);
    }
    if (fused_) return fused_->apply_batch(in, out, hist, 0, n);
    for (const auto& c : contact_) c.effect->apply_batch(in, out, hist, c.history_offset, n);
  }
  bool fused() const { return fused_ != nullptr; }
  // The lane form of the whole law (contact_lanes.h), when its fusion has one: L's inputs but a
  // (and e_eff, g_eff) filled in by the caller; the same bits as apply_batch with energy off.
  bool has_lanes() const { return fused_ && fused_->has_lanes(); }
  void apply_lanes(ContactLanes& L, double* const* hist) const {
    L.e_eff = e_eff_, L.g_eff = g_eff_;
    for (int k = 0; k < L.count; ++k) L.a[k] = std::sqrt(L.r_eff[k] * L.delta[k]);
    fused_->apply_lanes(L, hist, 0);
  }
  // The pair's bond effect, or nullptr when the pair does not bond.
  const BondEffect* bond() const { return bond_; }
  int bond_slots() const { return bond_slots_; }  // state doubles per bond
  int history_slots() const { return history_slots_; }
  const std::vector<ComposedEffect>& effects() const { return effects_; }
  double e_eff() const { return e_eff_; }
  double g_eff() const { return g_eff_; }
  std::string describe() const;  // "hertz(restitution=0.45) + mindlin(friction=0.4, ...)"
  // The history slots by effect, in offset order: "mindlin:3 cdt:4" (effects without slots left out).
  std::vector<std::string> history_layout() const;

 private:
  struct ContactStage {
    const Effect* effect;
    const EffectInfo* info;
    int history_offset;
    bool normal_stage;  // the normal effect or one that modifies its force
  };
  std::vector<ComposedEffect> effects_;  // all chosen effects, in role order
  std::vector<ContactStage> contact_;    // those evaluated per touching contact
  std::unique_ptr<Effect> fused_;        // all of contact_ in one call, when a fusion matches
  const BondEffect* bond_ = nullptr;
  int bond_slots_ = 0;
  int history_slots_ = 0;
  double e_eff_, g_eff_;
};

// The parameter specs that a set of choices accepts (union, in declaration order).
std::vector<ParamSpec> params_for(const std::vector<EffectChoice>& choices);

// All materials and the law of every pair; lookup by material index.
class ContactModel {
 public:
  void set_materials(std::vector<Material> mats);
  void set_pair(int a, int b, std::shared_ptr<const PairLaw> law);
  const PairLaw* law(int a, int b) const { return table_[a * n_ + b].get(); }
  const std::vector<Material>& materials() const { return mats_; }
  int material_index(const std::string& name) const;  // -1 when absent
  int history_stride() const;                         // max slots over all pairs
  bool has_bonds() const;                             // some pair bonds
  bool complete() const;                               // every pair has a law
  std::string missing_pair() const;                    // "soil-steel" of the first missing pair
  std::string describe() const;                        // one line per pair
  // Per pair "soil-soil: mindlin:3 cdt:4", one line each: what a checkpoint's history arrays hold.
  std::string history_layout() const;

 private:
  std::vector<Material> mats_;
  std::vector<std::shared_ptr<const PairLaw>> table_;
  int n_ = 0;
};

}  // namespace dibble::models
