#include "measurements.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "scenario.h"
#include "schema.h"

namespace dibble::app {
namespace {

std::string at(const std::string& file, const toml::node& n) {
  return file + ":" + std::to_string(n.source().begin.line);
}

std::string list(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void check_keys(const toml::table& t, const std::vector<std::string>& allowed, const std::string& what,
                const std::string& file, std::vector<std::string>& e) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const std::string near = nearest(key, allowed);
    e.push_back(at(file, v) + ": unknown key '" + key + "' in " + what + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                "; valid keys: " + list(allowed));
  }
}

std::vector<double> numbers(const toml::node* n, const std::string& key, const std::string& where, std::vector<std::string>& e) {
  std::vector<double> v;
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a) {
    e.push_back(where + ": '" + key + "' must be an array of numbers");
    return v;
  }
  for (const auto& x : *a) {
    if (auto d = x.value<double>()) v.push_back(*d);
    else e.push_back(at(where.substr(0, where.rfind(':')), x) + ": '" + key + "' holds a value that is not a number");
  }
  return v;
}

}  // namespace

const std::map<std::string, std::vector<ChannelSpec>>& measurement_channels() {
  static const std::map<std::string, std::vector<ChannelSpec>> c{
      {"repose", {{"repose_angle", "deg", "angle of repose of the heap"}}},
      {"shear",
       {{"cohesion", "Pa", "Coulomb cohesion C"},
        {"friction_angle", "deg", "internal friction angle phi"},
        {"peak_shear_stress", "Pa", "peak shear stress at the experiment's normal stress"}}},
      {"planting",
       {{"drive_torque_peak", "N m", "largest spindle drive torque"},
        {"drive_torque_mean", "N m", "mean drive torque while in the soil"},
        {"draft_peak", "N", "largest draft"},
        {"jaw_load_peak", "N", "largest jaw hinge force"},
        {"hole_depth", "m", "planting hole depth"},
        {"hole_length", "m", "planting hole length"},
        {"hole_width", "m", "planting hole width"},
        {"reflux_mass", "kg", "soil flowing back after the exit"},
        {"drive_torque", "N m", "spindle drive torque vs time", true},
        {"draft", "N", "draft vs time", true},
        {"mass_flow", "kg/s", "interface mass flow vs time", true}}},
      {"penetration", {{"force", "N", "penetration force vs time", true}, {"peak_force", "N", "largest force"}}},
      {"blade", {{"draft", "N", "blade draft vs time", true}, {"mean_draft", "N", "mean draft"}}}};
  return c;
}

std::vector<Experiment> load_measurements(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ScenarioError({path + ": cannot open the measurement file"});
  std::stringstream ss;
  ss << f.rdbuf();
  toml::table root;
  try {
    root = toml::parse(ss.str(), path);
  } catch (const toml::parse_error& err) {
    throw ScenarioError({path + ":" + std::to_string(err.source().begin.line) + ": " + std::string(err.description())});
  }
  std::vector<std::string> e;
  check_keys(root, {"experiments"}, "the measurement file", path, e);
  const toml::array* exps = root["experiments"].as_array();
  if (!exps || exps->empty()) e.push_back(path + ": no [[experiments]]");
  std::vector<Experiment> out;
  std::set<std::string> names;
  const auto& channels = measurement_channels();
  std::vector<std::string> types;
  for (const auto& [t, c] : channels) types.push_back(t);
  for (size_t i = 0; exps && i < exps->size(); ++i) {
    const toml::table* t = exps->get(i)->as_table();
    if (!t) continue;
    const std::string w = at(path, *t);
    check_keys(*t, {"name", "type", "scenario", "conditions", "scalars", "series"}, "[[experiments]]", path, e);
    Experiment x;
    x.name = (*t)["name"].value_or(std::string());
    x.type = (*t)["type"].value_or(std::string());
    x.scenario = (*t)["scenario"].value_or(std::string());
    if (x.name.empty()) e.push_back(w + ": experiments.name is required");
    else if (!names.insert(x.name).second) e.push_back(w + ": experiment name '" + x.name + "' is used twice");
    auto ct = channels.find(x.type);
    if (ct == channels.end()) {
      const std::string near = nearest(x.type, types);
      e.push_back(w + ": experiments.type = \"" + x.type + "\" is not one of " + list(types) +
                  (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      continue;
    }
    if ((x.type == "planting" || x.type == "penetration" || x.type == "blade") && x.scenario.empty())
      x.scenario = "builtin:" + x.type;  // the shipped test (examples/penetration.toml, blade_test.toml, planting.toml)
    else if (!x.scenario.empty() && x.scenario.rfind("builtin:", 0) != 0 && std::filesystem::path(x.scenario).is_relative())
      x.scenario = (std::filesystem::path(path).parent_path() / x.scenario).lexically_normal().string();  // beside the file
    if (const toml::table* c = (*t)["conditions"].as_table())
      for (const auto& [k, v] : *c) {
        std::ostringstream os;
        if (const auto* d = v.as_floating_point()) {
          char b[32];
          std::snprintf(b, sizeof b, "%.10g", d->get());  // as the user wrote it: 1.1, not 1.1000000000000001
          os << b;
        } else if (const auto* s = v.as_string()) {
          os << s->get();
        } else {
          v.visit([&](const auto& val) { os << val; });
        }
        x.conditions.push_back(std::string(k.str()) + "=" + os.str());
      }
    std::vector<std::string> cn;
    for (const auto& c : ct->second) cn.push_back(c.name);
    auto channel = [&](const toml::table& m, bool series, std::string& name, std::string& unit, double& unc) {
      const std::string mw = at(path, m);
      name = m["channel"].value_or(std::string());
      unit = m["unit"].value_or(std::string());
      unc = m["uncertainty"].value_or(-1.0);
      const ChannelSpec* spec = nullptr;
      for (const auto& c : ct->second)
        if (c.name == name) spec = &c;
      if (!spec) {
        const std::string near = nearest(name, cn);
        e.push_back(mw + ": channel '" + name + "' is not one of the " + x.type + " experiment's: " + list(cn) +
                    (near.empty() ? "" : " (did you mean '" + near + "'?)"));
        return;
      }
      if (spec->series != series)
        e.push_back(mw + ": channel '" + name + "' is a " + (spec->series ? "time series: give it under [[experiments.series]]"
                                                                          : "scalar: give it under [[experiments.scalars]]"));
      if (unit != spec->unit)
        e.push_back(mw + ": channel '" + name + "' has unit \"" + unit + "\"; it is measured in \"" + spec->unit + "\"");
      if (!(unc > 0)) e.push_back(mw + ": channel '" + name + "' needs an uncertainty > 0 (one standard deviation, in " + spec->unit + ")");
    };
    if (const toml::array* sc = (*t)["scalars"].as_array())
      for (const auto& n : *sc) {
        const toml::table* m = n.as_table();
        if (!m) continue;
        check_keys(*m, {"channel", "value", "uncertainty", "unit"}, "[[experiments.scalars]]", path, e);
        MeasuredScalar s;
        channel(*m, false, s.channel, s.unit, s.uncertainty);
        if (auto v = (*m)["value"].value<double>()) s.value = *v;
        else e.push_back(at(path, *m) + ": scalar '" + s.channel + "' needs a numeric value");
        x.scalars.push_back(s);
      }
    if (const toml::array* se = (*t)["series"].as_array())
      for (const auto& n : *se) {
        const toml::table* m = n.as_table();
        if (!m) continue;
        check_keys(*m, {"channel", "unit", "uncertainty", "t", "values", "file"}, "[[experiments.series]]", path, e);
        MeasuredSeries s;
        channel(*m, true, s.channel, s.unit, s.uncertainty);
        const std::string mw = at(path, *m);
        if (auto file = (*m)["file"].value<std::string>()) {
          const std::string p = (std::filesystem::path(path).parent_path() / *file).string();
          std::ifstream in(p);
          if (!in) e.push_back(mw + ": series file '" + p + "' cannot be read");
          std::string line;
          int ln = 0;
          while (std::getline(in, line)) {
            ++ln;
            if (line.empty() || line[0] == '#' || !(std::isdigit(static_cast<unsigned char>(line[0])) || line[0] == '-' || line[0] == '.')) continue;
            std::istringstream ls(line);
            double tv, yv;
            char comma;
            if (ls >> tv >> comma >> yv) s.t.push_back(tv), s.values.push_back(yv);
            else e.push_back(p + ":" + std::to_string(ln) + ": expected 'time,value'");
          }
        } else {
          s.t = numbers((*m)["t"].node(), "t", mw, e);
          s.values = numbers((*m)["values"].node(), "values", mw, e);
        }
        if (s.t.size() != s.values.size())
          e.push_back(mw + ": series '" + s.channel + "' has " + std::to_string(s.t.size()) + " times and " +
                      std::to_string(s.values.size()) + " values");
        if (s.t.size() < 2) e.push_back(mw + ": series '" + s.channel + "' needs at least 2 points");
        for (size_t k = 1; k < s.t.size(); ++k)
          if (!(s.t[k] > s.t[k - 1])) {
            e.push_back(mw + ": series '" + s.channel + "': times must increase (point " + std::to_string(k) + ": " +
                        std::to_string(s.t[k]) + " after " + std::to_string(s.t[k - 1]) + ")");
            break;
          }
        x.series.push_back(s);
      }
    if (x.scalars.empty() && x.series.empty()) e.push_back(w + ": experiment '" + x.name + "' has no measured channel");
    out.push_back(x);
  }
  if (!e.empty()) throw ScenarioError(e);
  return out;
}

std::string measurements_toml(const std::vector<Experiment>& ex, const std::string& header) {
  std::ostringstream os;
  os.precision(10);
  std::istringstream h(header);
  for (std::string l; std::getline(h, l);) os << "# " << l << "\n";
  auto array = [&](const std::vector<double>& v) {
    std::ostringstream a;
    a.precision(8);
    a << "[";
    for (size_t k = 0; k < v.size(); ++k) a << (k ? ", " : "") << v[k];
    return a.str() + "]";
  };
  for (const auto& e : ex) {
    os << "\n[[experiments]]\nname = \"" << e.name << "\"\ntype = \"" << e.type << "\"\n";
    if (!e.scenario.empty()) os << "scenario = \"" << e.scenario << "\"\n";
    if (!e.conditions.empty()) {
      os << "conditions = { ";
      for (size_t k = 0; k < e.conditions.size(); ++k) {
        const auto eq = e.conditions[k].find('=');
        const std::string v = e.conditions[k].substr(eq + 1);
        char* end = nullptr;
        std::strtod(v.c_str(), &end);
        const bool number = !v.empty() && end && *end == 0;
        os << (k ? ", " : "") << "\"" << e.conditions[k].substr(0, eq) << "\" = " << (number || v[0] == '[' ? v : "\"" + v + "\"");
      }
      os << " }\n";
    }
    for (const auto& s : e.scalars)
      os << "[[experiments.scalars]]\nchannel = \"" << s.channel << "\"\nvalue = " << s.value << "\nuncertainty = " << s.uncertainty
         << "\nunit = \"" << s.unit << "\"\n";
    for (const auto& s : e.series)
      os << "[[experiments.series]]\nchannel = \"" << s.channel << "\"\nunit = \"" << s.unit << "\"\nuncertainty = " << s.uncertainty
         << "\nt = " << array(s.t) << "\nvalues = " << array(s.values) << "\n";
  }
  return os.str();
}

}  // namespace dibble::app
