#include "model_version.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <toml++/toml.h>

namespace dibble::loop {
namespace fs = std::filesystem;

ModelVersion load_model(const std::string& path) {
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  ModelVersion m;
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    const std::string at = path + ":" + std::to_string(v.source().begin.line) + ": ";
    if (key == "sets") {
      const toml::array* a = v.as_array();
      if (!a) throw std::runtime_error(at + "sets must be an array of \"section.key=value\" strings");
      for (auto& x : *a) {
        if (!x.is_string() || x.value<std::string>()->find('=') == std::string::npos)
          throw std::runtime_error(at + "every entry of sets must be a \"section.key=value\" string");
        m.sets.push_back(*x.value<std::string>());
      }
    } else if (key == "by_type") {
      const toml::table* bt = v.as_table();
      if (!bt) throw std::runtime_error(at + "by_type must be a table: TYPE = [\"section.key=value\", ...]");
      for (auto&& [type, list] : *bt) {
        const toml::array* a = list.as_array();
        if (!a) throw std::runtime_error(at + "by_type." + std::string(type.str()) + " must be an array of \"section.key=value\" strings");
        for (auto& x : *a) {
          if (!x.is_string() || x.value<std::string>()->find('=') == std::string::npos)
            throw std::runtime_error(at + "every entry of by_type." + std::string(type.str()) + " must be a \"section.key=value\" string");
          m.by_type[std::string(type.str())].push_back(*x.value<std::string>());
        }
      }
    } else if (key == "name" || key == "parent" || key == "fitted_to" || key == "note") {
      if (!v.is_string()) throw std::runtime_error(at + key + " must be a string");
      std::string s = *v.value<std::string>();
      (key == "name" ? m.name : key == "parent" ? m.parent : key == "fitted_to" ? m.fitted_to : m.note) = s;
    } else {
      throw std::runtime_error(at + "unknown key '" + key + "' in a model file (allowed: name, parent, fitted_to, note, sets, by_type)");
    }
  }
  if (m.name.empty()) throw std::runtime_error(path + ": the model needs a name");
  return m;
}

void save_model(const ModelVersion& m, const std::string& path) {
  toml::table t{{"name", m.name}};
  if (!m.parent.empty()) t.insert("parent", m.parent);
  if (!m.fitted_to.empty()) t.insert("fitted_to", m.fitted_to);
  if (!m.note.empty()) t.insert("note", m.note);
  toml::array sets;
  for (const auto& s : m.sets) sets.push_back(s);
  t.insert("sets", sets);
  if (!m.by_type.empty()) {
    toml::table bt;
    for (const auto& [type, list] : m.by_type) {
      toml::array a;
      for (const auto& x : list) a.push_back(x);
      bt.insert(type, a);
    }
    t.insert("by_type", bt);
  }
  std::ofstream(path + ".partial") << "# dibble model version (dibble compare --model this file)\n" << t << "\n";
  fs::rename(path + ".partial", path);
}

std::vector<std::string> ModelVersion::overrides_for(const Experiment& e) const {
  std::vector<std::string> v = e.conditions;
  v.insert(v.end(), sets.begin(), sets.end());
  if (auto it = by_type.find(e.type); it != by_type.end()) v.insert(v.end(), it->second.begin(), it->second.end());
  return v;
}

}  // namespace dibble::loop
