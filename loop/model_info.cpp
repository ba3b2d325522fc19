#include "model_info.h"

#include <algorithm>
#include <optional>
#include <set>

#include <toml++/toml.h>

#include "experiment_type.h"
#include "scenario.h"

namespace dibble::loop {

using app::load_scenario;
using app::Scenario;

// The scenario experiment `e` runs under model `m`: its file, or the one its type generates (the
// virtual lab tests, whose test.NAME overrides are the test's parameters, not scenario keys).
// None for a type that neither has a bed nor generates one.
std::optional<Scenario> model_scenario(const Experiment& e, const ModelVersion& m) {
  const auto over = m.overrides_for(e);
  const std::string text = e.type_of().generated_scenario(e, over);
  if (!text.empty()) {
    std::vector<std::string> rest;
    for (const auto& o : over)
      if (o.rfind("test.", 0) != 0) rest.push_back(o);
    return app::load_scenario_text(text, e.name + " (" + e.type + " test, generated)", rest);
  }
  if (!e.type_of().has_bed()) return std::nullopt;
  return load_scenario(e.scenario, over);
}

std::vector<PairInfo> soil_pairs(const std::vector<Experiment>& ex, const ModelVersion& m) {
  std::vector<PairInfo> out;
  std::set<std::string> seen;
  for (const auto& e : ex) {
    const auto scenario = model_scenario(e, m);
    if (!scenario) continue;
    const Scenario& sc = *scenario;
    // The run's end (a coupled run's mechanism may run longer than its DEM settings say).
    const double end = std::max(sc.run.end_time, sc.mechanism ? sc.mechanism->end_time : 0.0);
    std::set<std::string> soil;
    for (const auto& f : sc.factories) soil.insert(sc.materials[f.material].name);
    for (const auto& p : sc.pairs) {
      if (!soil.count(p.a) && !soil.count(p.b)) continue;
      const auto bt = p.values.find("bond_time");
      const bool form = bt != p.values.end() && bt->second < end;
      PairInfo info{p.a + "-" + p.b, soil.count(p.a) && soil.count(p.b), {}, {}, form};
      if (!seen.insert(info.name).second) {  // described by an earlier experiment; its bonds may form here
        for (auto& o : out)
          if (o.name == info.name) o.bonds_form = o.bonds_form || form;
        continue;
      }
      for (const auto& c : p.choices)
        if (c.role == models::Role::Extra) info.extras.push_back(c.name);
      for (const auto& [k, v] : p.values) info.values.push_back({k, v});
      out.push_back(info);
    }
  }
  return out;
}

std::vector<std::pair<std::string, double>> soil_moduli(const std::vector<Experiment>& ex, const ModelVersion& m) {
  std::vector<std::pair<std::string, double>> out;
  std::set<std::string> seen;
  for (const auto& e : ex) {
    const auto sc = model_scenario(e, m);
    if (!sc) continue;
    for (const auto& f : sc->factories) {
      const auto mat = models::complete_material(sc->materials[f.material]);
      if (seen.insert(mat.name).second) out.push_back({mat.name, mat.shear_modulus});
    }
  }
  return out;
}

MechanismInfo mechanism_info(const std::vector<Experiment>& ex, const ModelVersion& m) {
  MechanismInfo info;
  for (const auto& e : ex) {
    if (!e.type_of().has_mechanism()) continue;
    const Scenario sc = load_scenario(e.scenario, m.overrides_for(e));
    const toml::table t = toml::parse(sc.text, sc.source);
    info.present = true;
    if (const toml::array* a = t["mechanism"]["effects"].as_array())
      for (auto& x : *a) info.effects.push_back(x.value<std::string>().value_or(""));
    if (const toml::table* mt = t["mechanism"].as_table())
      for (auto&& [k, v] : *mt)
        if (v.is_number()) info.values.push_back({std::string(k.str()), v.value<double>().value()});
    return info;
  }
  return info;
}

}  // namespace dibble::loop
