#include <algorithm>
#include <stdexcept>

#include "effect.h"
#include "kernel_effect.h"

namespace dibble::models {

const char* role_name(Role r) {
  switch (r) {
    case Role::Normal: return "normal";
    case Role::Tangential: return "tangential";
    case Role::Rolling: return "rolling";
    case Role::Extra: return "extra";
    case Role::Bond: return "bond";
  }
  return "?";
}

Registry& Registry::instance() {
  static Registry r;
  return r;
}

Fusions& Fusions::instance() {
  static Fusions f;
  return f;
}

void Registry::add(EffectInfo info) {
  if (find(info.role, info.name))
    throw std::logic_error("effect '" + info.name + "' registered twice as " + role_name(info.role));
  for (const auto& other : effects_)
    for (const auto& p : other->params)
      for (const auto& q : info.params)
        if (p.name == q.name && (p.unit != q.unit || p.min != q.min || p.max != q.max || p.def != q.def))
          throw std::logic_error("parameter '" + q.name + "' of effect '" + info.name +
                                 "' conflicts with the same-named parameter of '" + other->name + "'");
  effects_.push_back(std::make_unique<EffectInfo>(std::move(info)));
}

const EffectInfo* Registry::find(Role role, const std::string& name) const {
  for (const auto& e : effects_)
    if (e->role == role && e->name == name) return e.get();
  return nullptr;
}

std::vector<const EffectInfo*> Registry::all() const {
  std::vector<const EffectInfo*> v;
  for (const auto& e : effects_) v.push_back(e.get());
  std::sort(v.begin(), v.end(), [](auto* a, auto* b) {
    return a->role != b->role ? a->role < b->role : a->name < b->name;
  });
  return v;
}

std::vector<std::string> Registry::names(Role role) const {
  std::vector<std::string> v;
  for (const auto* e : all())
    if (e->role == role) v.push_back(e->name);
  return v;
}


// One bond after another: the reference every law's own batch is held to.
void BondEffect::step_batch(BondBatch& b, double* state, int stride) const {
  for (int k = 0; k < b.count; ++k) {
    BondInput in;
    in.n = Vec3(b.n[0][k], b.n[1][k], b.n[2][k]);
    in.dist = b.dist[k], in.ri = b.ri[k], in.rj = b.rj[k];
    in.v_rel = Vec3(b.v_rel[0][k], b.v_rel[1][k], b.v_rel[2][k]);
    in.w_rel = Vec3(b.w_rel[0][k], b.w_rel[1][k], b.w_rel[2][k]);
    in.dt = b.dt, in.energy = b.energy;
    BondOutput out;
    b.brk[k] = step(in, out, state + size_t(k) * stride);
    b.fn[k] = out.fn, b.stored[k] = out.stored;
    for (int c = 0; c < 3; ++c) b.ft[c][k] = out.ft[c], b.torque[c][k] = out.torque[c];
  }
}

}  // namespace dibble::models
