// What differs between a checkpoint's scenario and the one continuing from it.
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "scenario.h"
#include "state_archive.h"

namespace dibble::app {
namespace {

// A value as TOML text, numbers to 10 digits (1.068, not 1.0680000000000001), arrays element-wise.
std::string text_of(const toml::node& n) {
  std::ostringstream os;
  if (const auto* d = n.as_floating_point()) {
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", d->get());
    os << b;
  } else if (const auto* a = n.as_array()) {
    os << "[";
    for (size_t i = 0; i < a->size(); ++i) os << (i ? ", " : "") << text_of(*a->get(i));
    os << "]";
  } else {
    n.visit([&](const auto& x) { os << x; });
  }
  return os.str();
}

// "section.key" (arrays of tables: "section.N.key") -> the value as TOML text.
void flatten(const toml::node& n, const std::string& prefix, std::map<std::string, std::string>& out) {
  if (const auto* t = n.as_table()) {
    for (const auto& [k, v] : *t) flatten(v, prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str()), out);
  } else if (const auto* a = n.as_array(); a && a->is_array_of_tables()) {
    for (size_t i = 0; i < a->size(); ++i) flatten(*a->get(i), prefix + "." + std::to_string(i), out);
  } else {
    out[prefix] = text_of(n);
  }
}

std::map<std::string, std::string> flat(const std::string& text, const std::string& what) {
  std::map<std::string, std::string> m;
  try {
    flatten(toml::parse(text, what), "", m);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(what + ": its scenario text does not parse: " + std::string(e.description()));
  }
  return m;
}

}  // namespace

std::vector<std::string> checkpoint_changes(const Scenario& s, const std::string& checkpoint) {
  const dem::StateArchive a = dem::StateArchive::load(checkpoint);
  const auto before = flat(a.get_text("meta/scenario"), "checkpoint " + checkpoint);
  const auto now = flat(s.text, s.source);
  std::vector<std::string> changes, mechanical, container;
  auto note = [&](const std::string& key, const std::string& from, const std::string& to) {
    if (key.rfind("run.", 0) == 0) return;
    changes.push_back(key + ": " + from + " -> " + to);
    if (key.rfind("domain.", 0) == 0 || key.rfind("walls.", 0) == 0) container.push_back(changes.back());
    if (key.rfind("mechanism.", 0) == 0 || key.rfind("coupling.", 0) == 0 || key.rfind("meshes.", 0) == 0)
      mechanical.push_back(changes.back());
  };
  for (const auto& [k, v] : before) {
    auto it = now.find(k);
    if (it == now.end()) note(k, v, "(default)");
    else if (it->second != v) note(k, v, it->second);
  }
  for (const auto& [k, v] : now)
    if (!before.count(k)) note(k, "(default)", v);
  // The soil was settled in its domain and between its planar walls: another container would
  // drop or overlap the particles (a checkpoint of another scenario lost 82 % of them, issue #16).
  if (!container.empty()) {
    std::string list;
    for (const auto& c : container) list += "\n  " + c;
    throw std::runtime_error("checkpoint " + checkpoint + " holds soil settled in another container; the domain and planar walls "
                             "cannot change on continuation:" + list +
                             "\n(is it this scenario's checkpoint? it was written by scenario '" +
                             (before.count("run.name") ? before.at("run.name") : std::string("(no run.name)")) + "')");
  }
  const bool started = a.has("hooks/coupling/started") && a.get_int("hooks/coupling/started");
  if (started && !mechanical.empty()) {
    std::string list;
    for (const auto& c : mechanical) list += "\n  " + c;
    throw std::runtime_error("checkpoint " + checkpoint + " was written at t = " + std::to_string(a.get_double("meta/time")) +
                             " s, after the mechanism started; these mechanism keys differ and cannot change mid-run:" +
                             list + "\nUse a checkpoint from before coupling.start_time (run.checkpoint_at) for a what-if study.");
  }
  return changes;
}

}  // namespace dibble::app
