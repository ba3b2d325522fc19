#include "contact_law.h"

#include "kernel_effect.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace dibble::models {

static const EffectInfo* lookup(const EffectChoice& c) {
  if (c.name == "none" || c.name.empty()) return nullptr;
  const EffectInfo* info = Registry::instance().find(c.role, c.name);
  if (!info) {
    std::string known;
    for (const auto& n : Registry::instance().names(c.role)) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument(std::string("unknown ") + role_name(c.role) + " effect '" + c.name +
                                "' (known: " + known + ", none)");
  }
  return info;
}

std::vector<ParamSpec> params_for(const std::vector<EffectChoice>& choices) {
  std::vector<ParamSpec> specs;
  for (const auto& c : choices)
    if (const EffectInfo* info = lookup(c))
      for (const auto& p : info->params)
        if (std::none_of(specs.begin(), specs.end(), [&](auto& s) { return s.name == p.name; }))
          specs.push_back(p);
  return specs;
}

PairLaw::PairLaw(const Material& a, const Material& b, const std::vector<EffectChoice>& choices,
                 const ParamValues& values, bool allow_fusion)
    : e_eff_(effective_youngs(a, b)), g_eff_(effective_shear(a, b)) {
  std::vector<EffectChoice> ordered = choices;
  std::stable_sort(ordered.begin(), ordered.end(), [](auto& x, auto& y) { return x.role < y.role; });
  for (const auto& c : ordered) {
    const EffectInfo* info = lookup(c);
    if (!info) continue;
    ParamValues v;
    for (const auto& p : info->params) {
      auto it = values.find(p.name);
      double x = it == values.end() ? p.def : it->second;
      if (!(x >= p.min && x <= p.max)) {
        std::ostringstream os;
        os << "parameter '" << p.name << "' of effect '" << info->name << "' = " << x << " " << p.unit
           << " is outside [" << p.min << ", " << p.max << "]";
        throw std::invalid_argument(os.str());
      }
      v[p.name] = x;
    }
    ComposedEffect ce{info, v, history_slots_, info->make(v)};
    if (info->role == Role::Bond) {
      bond_ = dynamic_cast<const BondEffect*>(ce.impl.get());
      if (!bond_) throw std::logic_error("bond effect '" + info->name + "' does not implement BondEffect");
      bond_slots_ = info->history_slots;
    } else {
      // History offsets follow role order (extras last, so adding one keeps the others' slots and
      // a checkpoint stays readable); evaluation puts normal-force modifiers after the normal role.
      const bool normal_stage = info->role == Role::Normal || info->modifies_normal;
      const ContactStage st{ce.impl.get(), info, history_slots_, normal_stage};
      if (info->modifies_normal) {
        auto after = std::find_if(contact_.begin(), contact_.end(), [](const ContactStage& x) { return !x.normal_stage; });
        contact_.insert(after, st);
      } else {
        contact_.push_back(st);
      }
      history_slots_ += info->history_slots;
    }
    effects_.push_back(std::move(ce));
  }
  if (!allow_fusion) return;
  std::vector<std::string> names;
  std::vector<const Effect*> parts;
  std::vector<int> offsets;
  for (const auto& st : contact_)
    names.push_back(st.info->name), parts.push_back(st.effect), offsets.push_back(st.history_offset);
  if (const FusionInfo* f = Fusions::instance().find(names)) fused_ = f->make(parts, offsets);
}

std::string PairLaw::describe() const {
  std::ostringstream os;
  for (size_t k = 0; k < effects_.size(); ++k) {
    const auto& e = effects_[k];
    os << (k ? " + " : "") << e.info->name << "(";
    bool first = true;
    for (const auto& p : e.info->params) {
      os << (first ? "" : ", ") << p.name << "=" << e.values.at(p.name);
      first = false;
    }
    os << ")";
  }
  if (effects_.empty()) os << "no interaction";
  return os.str();
}

std::vector<std::string> PairLaw::history_layout() const {
  std::vector<std::string> v;
  for (const auto& e : effects_)
    if (e.info->role != Role::Bond && e.info->history_slots > 0) v.push_back(e.info->name + ":" + std::to_string(e.info->history_slots));
  return v;
}

void ContactModel::set_materials(std::vector<Material> mats) {
  mats_ = std::move(mats);
  n_ = static_cast<int>(mats_.size());
  table_.assign(static_cast<size_t>(n_) * n_, nullptr);
}

void ContactModel::set_pair(int a, int b, std::shared_ptr<const PairLaw> law) {
  table_[a * n_ + b] = law;
  table_[b * n_ + a] = law;
}

int ContactModel::material_index(const std::string& name) const {
  for (int i = 0; i < n_; ++i)
    if (mats_[i].name == name) return i;
  return -1;
}

int ContactModel::history_stride() const {
  int s = 0;
  for (const auto& l : table_)
    if (l) s = std::max(s, l->history_slots());
  return s;
}

bool ContactModel::has_bonds() const {
  for (const auto& l : table_)
    if (l && l->bond()) return true;
  return false;
}

bool ContactModel::complete() const { return missing_pair().empty(); }

std::string ContactModel::missing_pair() const {
  for (int a = 0; a < n_; ++a)
    for (int b = a; b < n_; ++b)
      if (!table_[a * n_ + b]) return mats_[a].name + "-" + mats_[b].name;
  return "";
}

std::string ContactModel::history_layout() const {
  std::ostringstream os;
  for (int a = 0; a < n_; ++a)
    for (int b = a; b < n_; ++b)
      if (auto* l = law(a, b)) {
        os << mats_[a].name << "-" << mats_[b].name << ":";
        for (const auto& x : l->history_layout()) os << " " << x;
        os << "\n";
      }
  return os.str();
}

std::string ContactModel::describe() const {
  std::ostringstream os;
  for (int a = 0; a < n_; ++a)
    for (int b = a; b < n_; ++b)
      if (auto* l = law(a, b)) os << mats_[a].name << "-" << mats_[b].name << ": " << l->describe() << "\n";
  return os.str();
}

}  // namespace dibble::models
