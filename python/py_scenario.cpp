// dibble.Scenario: load a file, a built-in or text; read and set keys (through the same --set
// path as the CLI, so the validation and its messages are the CLI's); check; write back as TOML.
#include <fstream>
#include <sstream>

#include <pybind11/stl.h>

#include "py_common.h"
#include "py_scenario.h"
#include "schema.h"

namespace dibble::py {

void PyScenario::reload() {
  sc = from_text ? app::load_scenario_text(text, source, overrides, base_dir) : app::load_scenario(source, overrides);
}

PyScenario PyScenario::load(const std::string& path, const std::vector<std::string>& overrides) {
  PyScenario s;
  s.source = path, s.overrides = overrides;
  s.reload();
  return s;
}

PyScenario PyScenario::load_text(const std::string& text, const std::string& source, const std::string& base_dir,
                                 const std::vector<std::string>& overrides) {
  PyScenario s;
  s.from_text = true, s.text = text, s.source = source, s.base_dir = base_dir, s.overrides = overrides;
  s.reload();
  return s;
}

void PyScenario::set(const std::string& assignment) {
  overrides.push_back(assignment);
  try {
    reload();
  } catch (...) {
    overrides.pop_back();  // the scenario stays as it was
    throw;
  }
}

namespace {
// The node at "section", "section.key", "section.NAME" or "section.NAME.key" (NAME: an entry's
// name, a pair's "a-b", or its index) of the effective scenario, as JSON text; throws KeyError.
std::string node_json(const std::string& text, const std::string& key) {
  toml::table root = toml::parse(std::string_view(text), std::string_view("scenario"));
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  const toml::node* n = &root;
  std::string at;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    at += (at.empty() ? "" : ".") + p;
    if (const toml::table* t = n->as_table()) {
      n = t->get(p);
    } else if (const toml::array* a = n->as_array()) {
      const toml::node* found = nullptr;
      for (size_t k = 0; k < a->size() && !found; ++k) {
        const toml::table* e = a->get(k)->as_table();
        if (!e) continue;
        std::string nm = (*e)["name"].value_or(std::string());
        if (const toml::array* m = (*e)["materials"].as_array(); m && m->size() == 2)
          nm = m->get(0)->value_or(std::string()) + "-" + m->get(1)->value_or(std::string());
        if (nm == p || std::to_string(k) == p) found = a->get(k);
      }
      n = found;
    } else {
      n = nullptr;
    }
    if (!n) {
      // A key the file leaves at its default: the schema's default.
      if (i + 1 == parts.size() && i >= 1) {
        if (const app::SectionSpec* s = app::find_section(parts[0]))
          if (const app::KeySpec* k = app::find_key(*s, p); k && !k->def.empty()) {
            toml::table d = toml::parse(std::string_view("v = " + k->def));
            std::ostringstream o;
            o << toml::json_formatter{d};
            return o.str();
          }
      }
      throw pyb::key_error("scenario has no '" + at + "'" + (at == key ? "" : " (looking up '" + key + "')"));
    }
  }
  toml::table holder;
  holder.insert("v", *n);
  std::ostringstream o;
  o << toml::json_formatter{holder};
  return o.str();
}
}  // namespace

void bind_scenario(pyb::module_& m) {
  pyb::class_<PyScenario>(m, "_Scenario")
      .def_static("load", &PyScenario::load, pyb::arg("path"), pyb::arg("overrides") = std::vector<std::string>{})
      .def_static("load_text", &PyScenario::load_text, pyb::arg("text"), pyb::arg("source"), pyb::arg("base_dir") = ".",
                  pyb::arg("overrides") = std::vector<std::string>{})
      .def("set", &PyScenario::set)
      .def("get_json", [](const PyScenario& s, const std::string& key) { return node_json(s.sc.text, key); })
      .def_property_readonly("text", [](const PyScenario& s) { return s.sc.text; })
      .def_property_readonly("name", [](const PyScenario& s) { return s.sc.name; })
      .def_property_readonly("source", [](const PyScenario& s) { return s.sc.source; })
      .def_property_readonly("overrides", [](const PyScenario& s) { return s.overrides; })
      .def_property_readonly("notes", [](const PyScenario& s) { return s.sc.notes; })
      .def_property_readonly("end_time", [](const PyScenario& s) { return s.sc.run.end_time; })
      .def("check", [](const PyScenario& s) {
        const models::ContactModel cm = app::build_contact_model(s.sc);
        const dem::TimeStepReport ts = app::check_time_step(s.sc, cm);
        pyb::dict d;
        d["ok"] = true;
        d["time_step"] = ts.dt;
        d["time_step_message"] = ts.message;
        d["safe"] = ts.safe;
        d["model"] = cm.describe();
        d["materials"] = s.sc.materials.size();
        d["pairs"] = s.sc.pairs.size();
        d["walls"] = s.sc.walls.size();
        d["bodies"] = s.sc.bodies.size();
        d["factories"] = s.sc.factories.size();
        d["sensors"] = s.sc.sensors.size();
        d["notes"] = s.sc.notes;
        return d;
      });
  m.def("builtin_scenarios", [] { return app::builtin_scenarios().names(); }, "Names of the built-in scenarios.");
  m.def("scenario_reference", [] { return app::schema_markdown(); }, "Every scenario key with unit, default and range (Markdown).");
}

}  // namespace dibble::py
