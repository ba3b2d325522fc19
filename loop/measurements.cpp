#include "measurements.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "csv.h"
#include "declared_type.h"
#include "registry.h"
#include "scenario.h"
#include "schema.h"
#include "toml_check.h"

namespace dibble::loop {

using experiments::at;
using experiments::check_keys;
using experiments::DeclaredType;

namespace {

// The [[experiment_types]] of `path` and of the files its types_from names (relative to it).
std::vector<std::shared_ptr<DeclaredType>> declared_types(const toml::table& root, const std::string& path,
                                                          std::vector<std::string>& e, int depth = 0) {
  std::vector<std::shared_ptr<DeclaredType>> out;
  if (const toml::node* from = root.get("types_from")) {
    const auto f = from->value<std::string>();
    if (!f) e.push_back(at(path, *from) + ": types_from must be a file name (a measurement file whose [[experiment_types]] apply here)");
    else if (depth > 4) e.push_back(at(path, *from) + ": types_from nests too deep");
    else {
      const std::string p = std::filesystem::path(*f).is_relative() ? (std::filesystem::path(path).parent_path() / *f).string() : *f;
      if (!std::filesystem::is_regular_file(p)) {
        e.push_back(at(path, *from) + ": types_from = \"" + *f + "\": " + p + " cannot be read");
        return out;
      }
      try {
        const toml::table other = toml::parse_file(p);
        out = declared_types(other, p, e, depth + 1);
      } catch (const toml::parse_error& err) {
        e.push_back(at(path, *from) + ": types_from: " + p + ":" + std::to_string(err.source().begin.line) + ": " +
                    std::string(err.description()));
      }
    }
  }
  if (const toml::node* n = root.get("experiment_types")) {
    if (const toml::array* a = n->as_array()) {
      for (auto& d : experiments::parse_declared_types(*a, path, e)) out.push_back(d);
    } else {
      e.push_back(at(path, *n) + ": experiment_types must be an array of tables ([[experiment_types]])");
    }
  }
  return out;
}

}  // namespace

std::vector<Experiment> load_measurements(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw app::ScenarioError({path + ": cannot open the measurement file"});
  std::stringstream ss;
  ss << f.rdbuf();
  toml::table root;
  try {
    root = toml::parse(ss.str(), path);
  } catch (const toml::parse_error& err) {
    throw app::ScenarioError({path + ":" + std::to_string(err.source().begin.line) + ": " + std::string(err.description())});
  }
  std::vector<std::string> e;
  check_keys(root, {"experiments", "experiment_types", "types_from"}, "the measurement file", path, e);
  const auto declared = declared_types(root, path, e);
  std::vector<std::string> types = experiments::experiment_types().names();
  for (const auto& d : declared) types.push_back(d->name());
  auto type_named = [&](const std::string& name) -> experiments::TypePtr {
    for (const auto& d : declared)
      if (d->name() == name) return d;
    const experiments::TypePtr* t = experiments::experiment_types().find(name);
    return t ? *t : nullptr;
  };
  const toml::array* exps = root["experiments"].as_array();
  if (!exps || exps->empty()) e.push_back(path + ": no [[experiments]]");
  else if (!exps->is_array_of_tables()) {
    std::ostringstream kind;
    for (const auto& n : *exps)
      if (!n.is_table()) {
        kind << n.type();
        break;
      }
    e.push_back(at(path, *exps) + ": experiments must be tables ([[experiments]] with name, type, ...), not " + kind.str() + "s");
  }
  std::vector<Experiment> out;
  std::set<std::string> names;
  for (size_t i = 0; exps && i < exps->size(); ++i) {
    const toml::table* t = exps->get(i)->as_table();
    if (!t) continue;
    const std::string w = at(path, *t);
    check_keys(*t, {"name", "type", "scenario", "conditions", "scalars", "series"}, "[[experiments]]", path, e);
    Experiment x;
    // value_of: a value of the wrong type is said to be one, not taken for a missing key.
    const size_t typed = e.size();
    x.name = experiments::value_of<std::string>(*t, "name", "", path, "experiments", e);
    x.type = experiments::value_of<std::string>(*t, "type", "", path, "experiments", e);
    x.scenario = experiments::value_of<std::string>(*t, "scenario", "", path, "experiments", e);
    if (e.size() > typed) continue;
    if (x.name.empty()) e.push_back(w + ": experiments.name is required");
    else if (!names.insert(x.name).second) e.push_back(w + ": experiment name '" + x.name + "' is used twice");
    x.kind = type_named(x.type);
    if (!x.kind) {
      const std::string near = app::nearest(x.type, types);
      e.push_back(w + ": experiments.type = \"" + x.type + "\" is not one of " + joined_names(types) +
                  (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      continue;
    }
    if (x.scenario.empty()) x.scenario = x.kind->default_scenario();  // the type's own (repose, shear: none)
    else if (x.scenario.rfind("builtin:", 0) != 0 && std::filesystem::path(x.scenario).is_relative())
      x.scenario = (std::filesystem::path(path).parent_path() / x.scenario).lexically_normal().string();  // beside the file
    if ((*t)["conditions"] && !(*t)["conditions"].is_table())
      e.push_back(at(path, *(*t)["conditions"].node()) + ": experiments.conditions must be a table of overrides "
                  "({ \"pairs.soil-soil.friction\" = 0.45 }), as --set takes them");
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
    const std::vector<std::string> cn = x.kind->channel_names();
    auto channel = [&](const toml::table& m, bool series, std::string& name, std::string& unit, double& unc) {
      const std::string mw = at(path, m);
      const std::string what = series ? "experiments.series" : "experiments.scalars";
      const size_t typed = e.size();
      name = experiments::value_of<std::string>(m, "channel", "", path, what, e);
      unit = experiments::value_of<std::string>(m, "unit", "", path, what, e);
      if (series && m["uncertainty"].is_array()) unc = 1.0;  // per sample: checked with the series
      else unc = experiments::value_of<double>(m, "uncertainty", -1.0, path, what, e);
      if (e.size() > typed) return;  // the wrong type said; what follows would only repeat it
      const ChannelSpec* spec = x.kind->channel(name);
      if (!spec) {
        const std::string near = app::nearest(name, cn);
        e.push_back(mw + ": channel '" + name + "' is not one of the " + x.type + " experiment's: " + joined_names(cn) +
                    (near.empty() ? "" : " (did you mean '" + near + "'?)"));
        return;
      }
      if (spec->series != series)
        e.push_back(mw + ": channel '" + name + "' is a " + (spec->series ? "time series: give it under [[experiments.series]]"
                                                                          : "scalar: give it under [[experiments.scalars]]"));
      if (unit != spec->unit)
        e.push_back(mw + ": channel '" + name + "' has unit \"" + unit + "\"; it is measured in \"" + spec->unit + "\"");
      if (!(unc > 0) || !std::isfinite(unc))
        e.push_back(mw + ": channel '" + name + "': uncertainty must be a finite number > 0 (one standard deviation, in " + spec->unit +
                    (series ? "; or an array of one per sample" : "") + ")");
    };
    if (const toml::array* sc = (*t)["scalars"].as_array())
      for (const auto& n : *sc) {
        const toml::table* m = n.as_table();
        if (!m) continue;
        check_keys(*m, {"channel", "value", "uncertainty", "unit"}, "[[experiments.scalars]]", path, e);
        MeasuredScalar s;
        channel(*m, false, s.channel, s.unit, s.uncertainty);
        const size_t typed = e.size();
        s.value = experiments::value_of<double>(*m, "value", NAN, path, "experiments.scalars", e);
        if (e.size() == typed && !std::isfinite(s.value))
          e.push_back(at(path, *m) + ": scalar '" + s.channel + "' needs a finite numeric value" +
                      ((*m)["value"] ? " (it is " + std::to_string(s.value) + ")" : ""));
        x.scalars.push_back(s);
      }
    if (const toml::array* se = (*t)["series"].as_array())
      for (const auto& n : *se) {
        const toml::table* m = n.as_table();
        if (!m) continue;
        check_keys(*m, {"channel", "unit", "uncertainty", "repeatability", "repeatability_dof", "correlation_time", "t", "values", "file"}, "[[experiments.series]]",
                   path, e);
        MeasuredSeries s;
        channel(*m, true, s.channel, s.unit, s.uncertainty);
        const std::string mw = at(path, *m);
        const size_t before_file = e.size();
        if (auto file = (*m)["file"].value<std::string>()) {
          const std::string p = (std::filesystem::path(path).parent_path() / *file).string();
          std::ifstream in(p);
          if (!in) {
            e.push_back(mw + ": series file '" + p + "' cannot be read");
            x.series.push_back(s);
            continue;  // its samples' checks would only repeat this
          }
          std::string line;
          int ln = 0;
          bool data = false;  // a header line may come before the first row, not between rows ("nan,2.0")
          while (std::getline(in, line)) {
            ++ln;
            if (!line.empty() && line.back() == '\r') line.pop_back();
            if (line.empty() || line[0] == '#') continue;
            const std::string where = p + ":" + std::to_string(ln);
            const std::vector<std::string> cells = split_csv(line);
            bool numeric = true;  // nan and inf are numbers here (and then refused), not a header
            try {
              parse_number(cells[0], where);
            } catch (const std::invalid_argument&) {
              numeric = false;
            }
            if (!numeric && !data) continue;  // the header
            data = true;
            // Every cell a number, two or three of them: a cell that is not ("0.35,oops") is an
            // error, never a row silently shortened.
            if (cells.size() < 2 || cells.size() > 3) {
              e.push_back(where + ": expected 'time,value' or 'time,value,uncertainty', not '" + line.substr(0, 80) + "'");
              continue;
            }
            try {
              const double tv = parse_number(cells[0], where), yv = parse_number(cells[1], where);
              if (!std::isfinite(tv) || !std::isfinite(yv)) {
                e.push_back(where + ": '" + line.substr(0, 80) + "': every time and value must be a finite number");
                continue;
              }
              s.t.push_back(tv), s.values.push_back(yv);
              if (cells.size() == 3) s.sigma.push_back(parse_number(cells[2], where));  // the sample's uncertainty
            } catch (const std::invalid_argument& ex) {
              e.push_back(ex.what());
            }
          }
          if (e.size() > before_file) {
            x.series.push_back(s);
            continue;
          }
        } else {
          s.t = experiments::numbers((*m)["t"].node(), "t", path, mw, e);
          s.values = experiments::numbers((*m)["values"].node(), "values", path, mw, e);
        }
        if ((*m)["uncertainty"].is_array()) s.sigma = experiments::numbers((*m)["uncertainty"].node(), "uncertainty", path, mw, e);
        if (!s.sigma.empty() && s.sigma.size() != s.t.size())
          e.push_back(mw + ": series '" + s.channel + "' has " + std::to_string(s.sigma.size()) + " uncertainties for " +
                      std::to_string(s.t.size()) + " samples (give one per sample, or one number)");
        for (size_t k = 0; k < s.sigma.size(); ++k)
          if (!(s.sigma[k] > 0) || !std::isfinite(s.sigma[k])) {
            e.push_back(mw + ": series '" + s.channel + "': uncertainty of sample " + std::to_string(k) + " is " + std::to_string(s.sigma[k]) +
                        "; it must be a finite number > 0");
            break;
          }
        if (const auto* rn = (*m)["repeatability"].node()) {
          if (rn->is_array()) s.repeat = experiments::numbers(rn, "repeatability", path, mw, e);
          else if (auto v = rn->value<double>()) s.repeatability = *v;
          std::vector<double> all = s.repeat.empty() ? std::vector<double>{s.repeatability} : s.repeat;
          if (!s.repeat.empty() && s.repeat.size() != s.t.size())
            e.push_back(mw + ": series '" + s.channel + "' has " + std::to_string(s.repeat.size()) + " repeatabilities for " +
                        std::to_string(s.t.size()) + " samples (give one per sample, or one number)");
          for (double v : all)
            if (!(v >= 0) || !std::isfinite(v)) {
              e.push_back(mw + ": series '" + s.channel + "': repeatability must be a finite number >= 0 (one standard deviation of the "
                          "test-to-test scatter, in " + s.unit + "; or an array of one per sample)");
              break;
            }
        }
        if (const auto* dn = (*m)["repeatability_dof"].node()) {
          const auto v = dn->value<double>();
          if (!v || !(*v > 0) || std::isnan(*v))
            e.push_back(mw + ": series '" + s.channel + "': repeatability_dof must be a number > 0 (the degrees of freedom of the "
                        "repeatability: replicate tests - 1; inf: known exactly)");
          else if (!(*m)["repeatability"])
            e.push_back(mw + ": series '" + s.channel + "': repeatability_dof without a repeatability");
          else s.repeatability_dof = *v;
        }
        for (size_t k = 0; k < s.values.size(); ++k)
          if (!std::isfinite(s.values[k]) || (k < s.t.size() && !std::isfinite(s.t[k]))) {
            e.push_back(mw + ": series '" + s.channel + "': sample " + std::to_string(k) + " is not a finite number");
            break;
          }
        if (const auto* ct = (*m)["correlation_time"].node()) {
          const auto v = ct->value<double>();
          if (!v || !(*v >= 0) || !std::isfinite(*v))
            e.push_back(mw + ": series '" + s.channel + "': correlation_time must be a number >= 0 [s] (the measurement noise's "
                        "correlation time; 0 = white)");
          else s.correlation_time = *v;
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
  // A declared type's experiments against their scenarios and measured data (only when the file
  // itself is sound: a broken file's scenarios are not worth loading).
  if (e.empty())
    for (const auto& x : out)
      if (const auto* d = dynamic_cast<const DeclaredType*>(x.kind.get())) d->validate(x, path, e);
  if (!e.empty()) throw app::ScenarioError(e);
  return out;
}

std::string measurements_toml(const std::vector<Experiment>& ex, const std::string& header, const std::string& types_from) {
  std::ostringstream os;
  os.precision(10);
  std::istringstream h(header);
  for (std::string l; std::getline(h, l);) os << "# " << l << "\n";
  if (!types_from.empty()) os << "types_from = \"" << types_from << "\"\n";
  auto array = [&](const std::vector<double>& v) {
    std::ostringstream a;
    a.precision(8);
    a << "[";
    for (size_t k = 0; k < v.size(); ++k) a << (k ? ", " : "") << v[k];
    return a.str() + "]";
  };
  for (const auto& e : ex) {
    os << "\n[[experiments]]\nname = \"" << e.name << "\"\ntype = \"" << e.type << "\"\n";
    // A path as the file that read it resolved it (beside that file, or the working folder's):
    // absolute, so the written file runs from wherever it is put.
    if (!e.scenario.empty())
      os << "scenario = \""
         << (e.scenario.rfind("builtin:", 0) == 0 ? e.scenario : std::filesystem::absolute(e.scenario).lexically_normal().string())
         << "\"\n";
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
    {
      os << "[[experiments.series]]\nchannel = \"" << s.channel << "\"\nunit = \"" << s.unit << "\"\nuncertainty = ";
      if (s.sigma.empty()) os << s.uncertainty;
      else os << array(s.sigma);
      if (!s.repeat.empty()) os << "\nrepeatability = " << array(s.repeat);
      else if (s.repeatability > 0) os << "\nrepeatability = " << s.repeatability;
      if (std::isfinite(s.repeatability_dof)) os << "\nrepeatability_dof = " << s.repeatability_dof;
      if (s.correlation_time > 0) os << "\ncorrelation_time = " << s.correlation_time;
      os << "\nt = " << array(s.t) << "\nvalues = " << array(s.values) << "\n";
    }
  }
  return os.str();
}

}  // namespace dibble::loop
