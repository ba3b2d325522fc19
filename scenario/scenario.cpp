#include "scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <unistd.h>
#include <sstream>

#include "builtin_data.h"
#include "effects.h"
#include "mesh_io.h"
#include "mesh_shapes.h"
#include "schema.h"

namespace dibble::app {

ScenarioError::ScenarioError(const std::vector<std::string>& problems)
    : std::runtime_error([&] {
        std::string s;
        for (const auto& p : problems) s += (s.empty() ? "" : "\n") + p;
        return s;
      }()),
      problems_(problems) {}

namespace {

using Errors = std::vector<std::string>;

std::string where(const toml::source_region& r) {
  std::ostringstream os;
  os << (r.path ? *r.path : std::string("<scenario>"));
  if (r.begin.line) os << ":" << r.begin.line << ":" << r.begin.column;
  return os.str();
}

// Nodes set by --set lose their source region when inserted; remember where they came from.
thread_local std::map<const toml::node*, std::string> g_override_origin;

std::string where(const toml::node& n) {
  auto it = g_override_origin.find(&n);
  return it != g_override_origin.end() ? it->second : where(n.source());
}

std::string show(const toml::node& n) {
  std::ostringstream os;
  if (auto* s = n.as_string()) os << '"' << s->get() << '"';
  else if (auto* f = n.as_floating_point()) os << f->get();
  else if (const auto* a = n.as_array()) {
    os << "[";  // inline, not toml++'s one element per line
    for (size_t i = 0; i < a->size() && os.tellp() < 120; ++i) os << (i ? ", " : "") << show(*a->get(i));
    os << "]";
  }
  else if (n.is_table()) os << "{table}";
  else n.visit([&](auto&& v) { os << v; });
  // A message quotes a value so that the user sees it, not to echo a million-row table.
  std::string text = os.str();
  if (text.size() > 120) {
    text = text.substr(0, 100) + " ...";
    if (n.is_array()) text += " (" + std::to_string(n.as_array()->size()) + " values)";
  }
  return text;
}

std::string fmt(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

// --- validation of one key's value -------------------------------------------------------------

void check_number(double x, const KeySpec& k, const std::string& key, const toml::node& n, Errors& e) {
  if (!std::isfinite(x)) {
    const bool bounded = std::isfinite(k.min) || std::isfinite(k.max);
    e.push_back(where(n) + ": " + key + " = " + show(n) + ": " + (std::isnan(x) ? "nan" : "an infinity") +
                " is not allowed; give a finite number" +
                (bounded ? " in [" + fmt(k.min) + ", " + fmt(k.max) + "] " + k.unit : std::string()));
    return;
  }
  if (x < k.min || x > k.max)
    e.push_back(where(n) + ": " + key + " = " + show(n) + " is outside the allowed range [" + fmt(k.min) +
                ", " + fmt(k.max) + "] " + k.unit);
}

void check_value(const toml::node& n, const KeySpec& k, const std::string& key, Errors& e) {
  const std::string head = where(n) + ": " + key + " = " + show(n);
  auto bad_type = [&] { e.push_back(head + " has the wrong type: expected " + type_name(k.type)); };
  switch (k.type) {
    case KeyType::Float:
      if (!n.is_number()) return bad_type();
      check_number(n.value<double>().value(), k, key, n, e);
      return;
    case KeyType::Int:
      if (!n.is_integer()) return bad_type();
      check_number(double(n.value<int64_t>().value()), k, key, n, e);
      return;
    case KeyType::Bool:
      if (!n.is_boolean()) return bad_type();
      return;
    case KeyType::String:
      if (!n.is_string()) return bad_type();
      if (!k.choices.empty()) {
        const std::string v = n.value<std::string>().value();
        if (std::find(k.choices.begin(), k.choices.end(), v) == k.choices.end()) {
          std::string c;
          for (const auto& x : k.choices) c += (c.empty() ? "" : ", ") + x;
          std::string near = nearest(v, k.choices);
          e.push_back(head + " is not allowed: choose one of " + c + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
        }
      }
      return;
    case KeyType::Vec3:
    case KeyType::Vec2: {
      const size_t want = k.type == KeyType::Vec3 ? 3 : 2;
      const toml::array* a = n.as_array();
      if (!a || a->size() != want || !std::all_of(a->begin(), a->end(), [](auto& x) { return x.is_number(); }))
        return bad_type();
      for (auto& x : *a) check_number(x.value<double>().value(), k, key, n, e);
      return;
    }
    case KeyType::StringList: {
      const toml::array* a = n.as_array();
      if (!a || !std::all_of(a->begin(), a->end(), [](auto& x) { return x.is_string(); })) return bad_type();
      for (auto& x : *a) {
        const std::string v = x.value<std::string>().value();
        if (!k.choices.empty() && std::find(k.choices.begin(), k.choices.end(), v) == k.choices.end()) {
          std::string c;
          for (const auto& o : k.choices) c += (c.empty() ? "" : ", ") + o;
          const std::string near = nearest(v, k.choices);
          e.push_back(head + ": '" + v + "' is not allowed: choose from " + c + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
        }
      }
      return;
    }
    case KeyType::Rows: {
      const toml::array* a = n.as_array();
      if (!a || !std::all_of(a->begin(), a->end(), [](auto& row) {
            return row.is_array() && std::all_of(row.as_array()->begin(), row.as_array()->end(),
                                                 [](auto& x) { return x.is_number(); });
          }))
        return bad_type();
      for (auto& row : *a)
        for (auto& x : *row.as_array()) check_number(x.value<double>().value(), k, key, n, e);
      return;
    }
  }
}

std::vector<std::string> key_names(const SectionSpec& s) {
  std::vector<std::string> v;
  for (const auto& k : s.keys) v.push_back(k.name);
  return v;
}

std::vector<models::EffectChoice> pair_choices(const toml::table& t) {
  auto get = [&](const char* key, const char* def) { return t[key].value_or(std::string(def)); };
  std::vector<models::EffectChoice> c{{models::Role::Normal, get("normal", "hertz")},
                                      {models::Role::Tangential, get("tangential", "mindlin")},
                                      {models::Role::Rolling, get("rolling", "none")},
                                      {models::Role::Bond, get("bond", "none")}};
  if (auto* ex = t["extras"].as_array())
    for (auto& x : *ex)
      if (x.is_string()) c.push_back({models::Role::Extra, x.value<std::string>().value()});
  return c;
}

// Validates one table of a section. For pairs, the selected effects' parameters are allowed too.
void validate_table(const toml::table& t, const SectionSpec& s, const std::string& ctx, Errors& e) {
  std::vector<KeySpec> allowed = s.keys;
  if (s.name == "pairs") {
    try {
      for (const auto& p : models::params_for(pair_choices(t)))
        allowed.push_back({p.name, KeyType::Float, p.unit, fmt(p.def), p.min, p.max, p.doc});
    } catch (const std::invalid_argument& ex) {
      e.push_back(where(t.source()) + ": " + ctx + ": " + ex.what());
    }
  }
  std::string type;
  if (!s.by_type.empty()) type = t["type"].value_or(std::string());
  for (auto&& [key, node] : t) {
    const std::string name(key.str());
    const std::string full = ctx + "." + name;
    auto it = std::find_if(allowed.begin(), allowed.end(), [&](auto& k) { return k.name == name; });
    if (it == allowed.end()) {
      std::vector<std::string> names;
      for (const auto& k : allowed) names.push_back(k.name);
      const std::string near = nearest(name, names);
      std::string all;
      for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
      e.push_back((key.source().begin.line ? where(key.source()) : where(node)) + ": unknown key '" + name + "' in " + ctx +
                  (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; valid keys: " + all);
      continue;
    }
    check_value(node, *it, full, e);
    if (!type.empty()) {  // key applies only to some types?
      bool listed = false, here = false;
      std::string for_types;
      for (const auto& [ty, keys] : s.by_type)
        if (std::find(keys.begin(), keys.end(), name) != keys.end()) {
          listed = true;
          here |= ty == type;
          for_types += (for_types.empty() ? "" : ", ") + ty;
        }
      if (listed && !here)
        e.push_back((key.source().begin.line ? where(key.source()) : where(node)) + ": " + full + " does not apply to " + s.name + " of type '" + type +
                    "' (it applies to: " + for_types + ")");
    }
  }
  for (const auto& k : allowed)
    if (k.required && !t.contains(k.name))
      e.push_back(where(t.source()) + ": " + ctx + " is missing the required key '" + k.name + "' (" + k.doc + ")");
}

void validate(const toml::table& root, Errors& e) {
  std::vector<std::string> sections;
  for (const auto& s : schema()) sections.push_back(s.name);
  for (auto&& [key, node] : root) {
    const std::string name(key.str());
    const SectionSpec* s = find_section(name);
    if (!s) {
      const std::string near = nearest(name, sections);
      e.push_back(where(key.source()) + ": unknown section '" + name + "'" +
                  (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      continue;
    }
    if (s->array) {
      const toml::array* a = node.as_array();
      if (!a || !a->is_array_of_tables()) {
        e.push_back(where(node.source()) + ": '" + name + "' must be an array of tables, written [[" + name + "]]");
        continue;
      }
      for (size_t i = 0; i < a->size(); ++i)
        validate_table(*a->get(i)->as_table(), *s, name + "[" + std::to_string(i) + "]", e);
    } else {
      if (!node.is_table()) {
        e.push_back(where(node.source()) + ": '" + name + "' must be a table, written [" + name + "]");
        continue;
      }
      validate_table(*node.as_table(), *s, name, e);
    }
  }
  // A mechanism-only scenario (no particles) needs no domain.
  if (!root.contains("domain") && !(root.contains("mechanism") && !root.contains("factories")))
    e.push_back("scenario: the [domain] section is required (min, max)");
}

// --- overrides -----------------------------------------------------------------------------------

std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> v;
  std::string cur;
  for (char x : s) {
    if (x == c) v.push_back(cur), cur.clear();
    else cur += x;
  }
  v.push_back(cur);
  return v;
}

std::string entry_name(const toml::table& t, const std::string& section) {
  if (section == "pairs") {
    if (auto* m = t["materials"].as_array(); m && m->size() == 2)
      return m->get(0)->value_or(std::string()) + "-" + m->get(1)->value_or(std::string());
  }
  return t["name"].value_or(std::string());
}

void apply_override(toml::table& root, const std::string& expr, Errors& e) {
  const auto eq = expr.find('=');
  const std::string src = "--set " + expr;
  if (eq == std::string::npos) {
    e.push_back(src + ": expected section.key=value");
    return;
  }
  const std::string path = expr.substr(0, eq), value = expr.substr(eq + 1);
  toml::node_view<toml::node> parsed;
  toml::table holder;
  try {
    holder = toml::parse("v = " + value, src);
  } catch (const toml::parse_error&) {
    try {
      holder = toml::parse("v = \"" + value + "\"", src);
    } catch (const toml::parse_error& err) {
      e.push_back(src + ": cannot read the value '" + value + "': " + std::string(err.description()));
      return;
    }
  }
  const auto parts = split(path, '.');
  const SectionSpec* s = parts.empty() ? nullptr : find_section(parts[0]);
  if (!s) {
    std::vector<std::string> sections;
    for (const auto& x : schema()) sections.push_back(x.name);
    const std::string near = nearest(parts.empty() ? "" : parts[0], sections);
    e.push_back(src + ": unknown section '" + (parts.empty() ? "" : parts[0]) + "'" +
                (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    return;
  }
  toml::node* v = holder.get("v");
  if (!s->array) {
    if (parts.size() != 2) {
      e.push_back(src + ": expected " + s->name + ".KEY=value");
      return;
    }
    if (!root.contains(s->name)) root.insert(s->name, toml::table{});
    root[s->name].as_table()->insert_or_assign(parts[1], *v);
    g_override_origin[root[s->name].as_table()->get(parts[1])] = src;
    return;
  }
  if (parts.size() != 3) {
    e.push_back(src + ": expected " + s->name + ".N.KEY=value or " + s->name + ".NAME.KEY=value");
    return;
  }
  toml::array* a = root[s->name].as_array();
  const size_t n = a ? a->size() : 0;
  toml::table* target = nullptr;
  const bool numeric = !parts[1].empty() && std::all_of(parts[1].begin(), parts[1].end(), ::isdigit);
  std::string names;
  for (size_t i = 0; i < n; ++i) {
    toml::table* t = a->get(i)->as_table();
    if (!t) continue;
    const std::string nm = entry_name(*t, s->name);
    names += (names.empty() ? "" : ", ") + nm;
    if ((numeric && parts[1] == std::to_string(i)) || (!numeric && nm == parts[1])) target = t;
  }
  if (!target) {
    e.push_back(src + ": no " + s->name + " entry '" + parts[1] + "' (there are " + std::to_string(n) +
                (n ? ": indices 0.." + std::to_string(n - 1) + ", names " + names : "") + ")");
    return;
  }
  target->insert_or_assign(parts[2], *v);
  g_override_origin[target->get(parts[2])] = src;
  // A material gives exactly one elastic modulus: setting one replaces the other (else a --set of
  // youngs_modulus on a library material given by its shear_modulus would be refused as both).
  if (s->name == "materials" && (parts[2] == "shear_modulus" || parts[2] == "youngs_modulus"))
    target->erase(parts[2] == "shear_modulus" ? "youngs_modulus" : "shear_modulus");
}

// --- material library ------------------------------------------------------------------------------

toml::table read_toml_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ScenarioError({path + ": cannot open the file"});
  std::stringstream ss;
  ss << f.rdbuf();
  try {
    return toml::parse(ss.str(), path);
  } catch (const toml::parse_error& err) {
    throw ScenarioError({where(err.source()) + ": " + std::string(err.description())});
  }
}

void merge_library(toml::table& root, const std::string& base_dir, Errors& e) {
  const std::string lib = root["library"]["materials"].value_or(std::string());
  if (lib.empty()) return;
  toml::table libt;
  if (lib.rfind("builtin:", 0) == 0) {
    const char* text = models::builtin_file(lib.substr(8));
    if (!text) {
      e.push_back(where(root["library"]["materials"].node()->source()) + ": library.materials = \"" + lib +
                  "\" is not a built-in file (known: builtin:seed)");
      return;
    }
    libt = toml::parse(std::string_view(text), std::string_view("models/data/seed_materials.toml"));
  } else {
    const std::string path = (lib.front() == '/' ? lib : base_dir + "/" + lib);
    if (!std::filesystem::is_regular_file(path)) {
      e.push_back(where(*root["library"]["materials"].node()) + ": library.materials = \"" + lib + "\": " + path +
                  (std::filesystem::exists(path) ? " is not a file" : " does not exist") + " (the path is relative to the scenario)");
      return;
    }
    try {
      libt = read_toml_file(path);
    } catch (const ScenarioError& err) {
      e.insert(e.end(), err.problems().begin(), err.problems().end());
      return;
    }
  }
  for (auto&& [key, node] : libt)
    if (key.str() != "materials" && key.str() != "pairs")
      e.push_back(where(key.source()) + ": a material library holds only [[materials]] and [[pairs]], not '" +
                  std::string(key.str()) + "'");
  for (const char* sec : {"materials", "pairs"}) {
    toml::array* from = libt[sec].as_array();
    if (!from) continue;
    toml::array merged;
    toml::array* own = root[sec].as_array();
    // Moved, not copied: a copied toml++ node loses its source region, and an error in a merged
    // entry would then say "<scenario>" instead of the file and line it came from.
    for (auto& n : *from) {
      auto* t = n.as_table();
      if (!t) continue;
      bool replaced = false;
      if (own)
        for (auto& m : *own)
          if (m.is_table() && entry_name(*m.as_table(), sec) == entry_name(*t, sec)) replaced = true;
      if (!replaced) merged.push_back(std::move(*t));
    }
    if (own)
      for (auto& m : *own) merged.push_back(std::move(m));
    root.insert_or_assign(sec, std::move(merged));
  }
}

// --- typed extraction (after validation: types and ranges are known good) -------------------------

struct Reader {
  const toml::table* t;
  const SectionSpec* s;
  toml::node_view<const toml::node> get(const std::string& key) const {
    if (t && t->contains(key)) return toml::node_view<const toml::node>(t->get(key));
    return {};
  }
  toml::table def(const std::string& key) const {
    const KeySpec* k = find_key(*s, key);
    return toml::parse("v = " + (k && !k->def.empty() ? k->def : std::string("0")));
  }
  double num(const std::string& key) const {
    if (auto n = get(key)) return n.value<double>().value();
    return def(key)["v"].value<double>().value_or(0.0);
  }
  int64_t integer(const std::string& key) const {
    if (auto n = get(key)) return n.value<int64_t>().value();
    return def(key)["v"].value<int64_t>().value_or(0);
  }
  bool flag(const std::string& key) const {
    if (auto n = get(key)) return n.value<bool>().value();
    return def(key)["v"].value<bool>().value_or(false);
  }
  std::string str(const std::string& key) const {
    if (auto n = get(key)) return n.value<std::string>().value();
    return def(key)["v"].value<std::string>().value_or("");
  }
  Vec3 vec(const std::string& key) const {
    auto read = [](const toml::array& a) {
      Vec3 v = Vec3::Zero();
      for (size_t i = 0; i < a.size() && i < 3; ++i) v[i] = a.get(i)->value<double>().value();
      return v;
    };
    if (auto n = get(key)) return read(*n.as_array());
    toml::table d = def(key);
    return d["v"].as_array() ? read(*d["v"].as_array()) : Vec3::Zero();
  }
  const toml::node* node(const std::string& key) const { return t ? t->get(key) : nullptr; }
  std::string at(const std::string& key) const {
    const toml::node* n = node(key);
    return n ? where(*n) : (t ? where(t->source()) : "scenario");
  }
  // Where a check of several keys together failed: the first key's place, unless one of them was
  // set by --set, whose origin the user then needs to see (it is not in the file).
  std::string at(std::initializer_list<const char*> keys) const {
    for (const char* k : keys)
      if (const toml::node* n = node(k); n && g_override_origin.count(n)) return where(*n);
    return at(*keys.begin());
  }
};

struct ReaderKeys final : dem::shapes::ShapeKeys {
  explicit ReaderKeys(const Reader& r) : r(r) {}
  double num(const std::string& k) const override { return r.num(k); }
  long long integer(const std::string& k) const override { return r.integer(k); }
  bool flag(const std::string& k) const override { return r.flag(k); }
  std::string str(const std::string& k) const override { return r.str(k); }
  Vec3 vec(const std::string& k) const override { return r.vec(k); }
  const Reader& r;
};

Reader section(const toml::table& root, const std::string& name) {
  return Reader{root[name].as_table(), find_section(name)};
}

std::vector<Reader> entries(const toml::table& root, const std::string& name) {
  std::vector<Reader> v;
  if (auto* a = root[name].as_array())
    for (auto& n : *a) v.push_back(Reader{n.as_table(), find_section(name)});
  return v;
}

// A factory's size distribution from its psd_* keys (null with `why` naming the key and what is
// allowed when they do not make one).
std::shared_ptr<const dem::SizeDistribution> read_size_distribution(const Reader& f, const std::string& kind, std::string& why) {
  using SD = dem::SizeDistribution;
  const SD::Basis basis = f.str("psd_basis") == "number" ? SD::Basis::Number : SD::Basis::Mass;
  const std::map<std::string, std::vector<std::string>> uses = {
      {"discrete", {"psd_basis", "psd_sizes"}},
      {"uniform", {"psd_basis", "psd_min", "psd_max"}},
      {"normal", {"psd_basis", "psd_mean", "psd_sd", "psd_min", "psd_max"}},
      {"lognormal", {"psd_basis", "psd_median", "psd_sigma", "psd_min", "psd_max"}},
      {"sieve", {"psd_basis", "psd_sizes"}}};
  const auto found = uses.find(kind);
  if (found == uses.end()) {  // (the schema's choices report it too; never index an unknown kind)
    why = f.at("psd") + ": factories.psd = \"" + kind + "\" is not a size distribution";
    return nullptr;
  }
  const auto& mine = found->second;
  for (const char* k : {"psd_basis", "psd_sizes", "psd_mean", "psd_sd", "psd_median", "psd_sigma", "psd_min", "psd_max"})
    if (f.node(k) && std::find(mine.begin(), mine.end(), k) == mine.end()) {
      std::string list;
      for (const auto& m : mine) list += (list.empty() ? "" : ", ") + m;
      why = f.at(k) + ": factories." + k + " does not apply to psd = \"" + kind + "\" (it uses " + list + ")";
      return nullptr;
    }
  for (const auto& k : mine)
    if (k != "psd_basis" && !f.node(k)) {
      why = f.at("psd") + ": psd = \"" + kind + "\" needs factories." + k;
      return nullptr;
    }
  std::vector<std::pair<double, double>> rows;
  if (const toml::node* n = f.node("psd_sizes"))
    for (const auto& row : *n->as_array()) {
      const toml::array& r = *row.as_array();
      if (r.size() != 2) {
        why = f.at("psd_sizes") + ": factories.psd_sizes rows are [" +
              (kind == "sieve" ? std::string("sieve size [m], fraction passing") : std::string("diameter [m], fraction")) +
              "], not " + std::to_string(r.size()) + " values";
        return nullptr;
      }
      rows.push_back({r.get(0)->value<double>().value(), r.get(1)->value<double>().value()});
    }
  try {
    if (kind == "discrete") return std::make_shared<SD>(SD::discrete(rows, basis));
    if (kind == "sieve") {
      if (f.node("psd_basis") && basis != SD::Basis::Mass) {
        why = f.at("psd_basis") + ": a sieve curve is a mass distribution: psd_basis must be \"mass\"";
        return nullptr;
      }
      return std::make_shared<SD>(SD::sieve(rows));
    }
    const double lo = f.num("psd_min"), hi = f.num("psd_max");
    if (kind == "uniform") return std::make_shared<SD>(SD::uniform(lo, hi, basis));
    if (kind == "normal") return std::make_shared<SD>(SD::normal(f.num("psd_mean"), f.num("psd_sd"), lo, hi, basis));
    return std::make_shared<SD>(SD::lognormal(f.num("psd_median"), f.num("psd_sigma"), lo, hi, basis));
  } catch (const std::invalid_argument& ex) {
    const char* key = kind == "discrete" || kind == "sieve" ? "psd_sizes" : "psd_min";
    why = f.at(key) + ": factories.psd = \"" + kind + "\": " + ex.what();
    return nullptr;
  }
}

int material_of(const Scenario& s, const std::string& name, const std::string& at, const std::string& key, Errors& e) {
  std::vector<std::string> names;
  for (size_t i = 0; i < s.materials.size(); ++i) {
    if (s.materials[i].name == name) return static_cast<int>(i);
    names.push_back(s.materials[i].name);
  }
  std::string all;
  for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
  const std::string near = nearest(name, names);
  e.push_back(at + ": " + key + " = \"" + name + "\" is not a material (known: " + (all.empty() ? "none" : all) + ")" +
              (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  return -1;
}

std::string all_names(const std::vector<std::string>& names) {
  std::string all;
  for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
  return all.empty() ? "none" : all;
}

// [[bodies]] and their [[meshes]]: motion, then every mesh built or loaded and placed.
void extract_bodies(const toml::table& root, const std::string& base_dir, Scenario& sc, Errors& e) {
  using Kind = dem::MeshMotion::Kind;
  std::map<std::string, std::string> body_at;  // where each body is defined, for later messages
  for (const Reader& b : entries(root, "bodies")) {
    BodySpec bs;
    bs.name = b.str("name");
    body_at.emplace(bs.name, b.at("name"));
    if (bs.name.find('/') != std::string::npos)
      e.push_back(b.at("name") + ": bodies.name = \"" + bs.name + "\" must not contain '/'");
    for (const auto& o : sc.bodies)
      if (o.name == bs.name) e.push_back(b.at("name") + ": body name '" + bs.name + "' is used twice");
    bs.material_name = b.str("material");
    bs.material = material_of(sc, bs.material_name, b.at("material"), "bodies.material", e);
    bs.reference = b.vec("reference_point");
    const std::string motion = b.str("motion");
    bs.motion.kind = motion == "constant" ? Kind::Constant
                     : motion == "table"  ? Kind::Table
                     : motion == "external" ? Kind::External
                     : motion == "servo"  ? Kind::Servo
                                          : Kind::Fixed;
    for (const char* key : {"servo_axis", "servo_force", "servo_gain", "servo_max_speed", "servo_start"})
      if (b.node(key) && bs.motion.kind != Kind::Servo)
        e.push_back(b.at(key) + ": bodies." + key + " applies only to motion = \"servo\" (body '" + bs.name + "')");
    if (bs.motion.kind == Kind::Servo) {
      bs.motion.servo_axis = b.vec("servo_axis");
      if (bs.motion.servo_axis.norm() < 1e-12) e.push_back(b.at("servo_axis") + ": bodies.servo_axis must not be zero");
      bs.motion.servo_force = b.num("servo_force");
      bs.motion.servo_gain = b.num("servo_gain");
      bs.motion.servo_max_speed = b.num("servo_max_speed");
      bs.motion.servo_start = b.num("servo_start");
    }
    for (const char* key : {"velocity", "omega"})
      if (b.node(key) && bs.motion.kind != Kind::Constant)
        e.push_back(b.at(key) + ": bodies." + key + " applies only to motion = \"constant\" (body '" + bs.name +
                    "' has motion = \"" + motion + "\")");
    if (b.node("table") && bs.motion.kind != Kind::Table)
      e.push_back(b.at("table") + ": bodies.table applies only to motion = \"table\"");
    bs.motion.velocity = b.vec("velocity");
    bs.motion.omega = b.vec("omega");
    if (bs.motion.kind == Kind::Table) {
      const toml::array* rows = b.node("table") ? b.node("table")->as_array() : nullptr;
      if (!rows || rows->empty()) e.push_back(b.at("motion") + ": body '" + bs.name + "' has motion = \"table\" but no table rows");
      for (size_t k = 0; rows && k < rows->size(); ++k) {
        const toml::array& row = *rows->get(k)->as_array();
        if (row.size() != 4 && row.size() != 7) {
          e.push_back(b.at("table") + ": bodies.table row " + std::to_string(k) + " has " + std::to_string(row.size()) +
                      " values; give [t, x, y, z] or [t, x, y, z, rx, ry, rz]");
          continue;
        }
        std::vector<double> v;
        for (auto& x : row) v.push_back(x.value<double>().value());
        dem::PoseKey key;
        key.t = v[0];
        key.x = Vec3(v[1], v[2], v[3]);
        if (v.size() == 7) {
          const Vec3 rv(v[4], v[5], v[6]);
          if (rv.norm() > 0) key.q = dem::Quat(Eigen::AngleAxisd(rv.norm(), rv.normalized()));
        }
        if (!bs.motion.table.empty() && !(key.t > bs.motion.table.back().t))
          e.push_back(b.at("table") + ": bodies.table times must increase (row " + std::to_string(k) + ": t = " +
                      fmt(key.t) + " s after " + fmt(bs.motion.table.back().t) + " s)");
        bs.motion.table.push_back(key);
      }
    }
    sc.bodies.push_back(std::move(bs));
  }
  std::vector<std::string> body_names;
  for (const auto& b : sc.bodies) body_names.push_back(b.name);
  std::set<std::string> named_meshes;  // bodies that some [[meshes]] entry names
  for (const Reader& m : entries(root, "meshes")) {
    const std::string body = m.str("body"), name = m.str("name"), type = m.str("type");
    auto it = std::find_if(sc.bodies.begin(), sc.bodies.end(), [&](const BodySpec& b) { return b.name == body; });
    if (it == sc.bodies.end()) {
      const std::string near = nearest(body, body_names);
      e.push_back(m.at("body") + ": meshes.body = \"" + body + "\" is not a [[bodies]] entry (bodies: " +
                  all_names(body_names) + ")" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      continue;
    }
    dem::TriMesh mesh;
    named_meshes.insert(body);  // (a mesh that fails below is its own error, not "no [[meshes]]")
    try {
      if (type == "file") {
        const std::string file = m.str("file");
        if (file.empty()) {
          e.push_back(m.at("type") + ": mesh '" + name + "' has type = \"file\" but no file");
          continue;
        }
        const std::string path = file.front() == '/' ? file : base_dir + "/" + file;
        dem::MeshPlacement scale_only;
        scale_only.scale = m.num("scale");
        dem::MeshLoadReport rep;
        mesh = dem::load_mesh(path, scale_only, &rep);
        if (rep.dropped)
          sc.notes.push_back("warning: " + path + ": " + std::to_string(rep.dropped) +
                             " degenerate triangles (zero area) dropped");
        if (rep.ignored)
          sc.notes.push_back("warning: " + path + ": " + std::to_string(rep.ignored) + " points or lines ignored");
      } else {
        const auto& kind = dem::shapes::shape_kinds().at(type);
        const double tris = kind.triangles ? kind.triangles(ReaderKeys(m)) : 0;
        if (!(tris <= dem::shapes::kMaxShapeTriangles)) {
          char b[64];
          std::snprintf(b, sizeof b, "%.3g", tris);
          e.push_back(m.at(kind.resolution_key) + ": mesh '" + name + "' (" + type + ") would have " + b + " triangles, more than the " +
                      "2e6 a procedural mesh may have: a coarser mesh (" + (kind.resolution_key == "edge" ? "a larger " : "fewer ") +
                      kind.resolution_key + ", or a CAD file)");
          continue;
        }
        mesh = kind.build(ReaderKeys(m));
      }
    } catch (const std::runtime_error& ex) {
      e.push_back(m.at(type == "file" ? "file" : "type") + ": mesh '" + name + "': " + ex.what());
      continue;
    }
    const Vec3 axis = m.vec("rotate_axis");
    if (axis.norm() < 1e-12) e.push_back(m.at("rotate_axis") + ": meshes.rotate_axis must not be zero");
    mesh.transform(1.0, axis, m.num("rotate_angle") * M_PI / 180.0, m.vec("translate"));
    Vec3 lo, hi;
    mesh.bounds(lo, hi);
    std::ostringstream note;
    note << "mesh '" << name << "' (" << type << ") of body '" << body << "': " << mesh.size() << " triangles, bounds ["
         << lo.x() << ", " << lo.y() << ", " << lo.z() << "] - [" << hi.x() << ", " << hi.y() << ", " << hi.z() << "] m";
    sc.notes.push_back(note.str());
    it->mesh.append(mesh);
  }
  for (auto& b : sc.bodies) {
    if (b.mesh.tris.empty()) {
      if (!named_meshes.count(b.name))
        e.push_back(body_at[b.name] + ": body '" + b.name + "' has no [[meshes]] (add one with body = \"" + b.name + "\")");
      continue;
    }
    b.mesh.finalize();
  }
}

// Mass properties of a mesh: a closed one is a solid, an open one a shell of the given thickness.
mechanism::MassProps mesh_mass(const dem::TriMesh& m, double density, double thickness) {
  std::vector<mechanism::Triangle> t;
  size_t open_edges = 0;
  for (size_t k = 0; k < m.edges.size(); ++k) open_edges += m.edge_tri_start[k + 1] - m.edge_tri_start[k] == 1;
  for (size_t k = 0; k < m.size(); ++k) t.push_back({m.corner(k, 0), m.corner(k, 1), m.corner(k, 2)});
  return mechanism::mass_properties(t, density, open_edges ? thickness : 0.0);
}

void extract_mechanism(const toml::table& root, const std::string& base_dir, Scenario& sc, Errors& e) {
  if (!root.contains("mechanism")) return;
  const Reader m = section(root, "mechanism");
  MechanismSpec ms;
  mechanism::PlanterSpec& p = ms.planter;
  mechanism::DriveInput in;
  auto opt = [&](const char* key, std::optional<double>& v) {
    if (m.num(key) > 0) v = m.num(key);
  };
  opt("radius", in.radius);
  opt("omega", in.omega);
  opt("speed", in.speed);
  opt("lambda", in.lambda);
  try {
    p.drive = mechanism::resolve_drive(in);
  } catch (const std::invalid_argument& ex) {
    e.push_back(m.at("lambda") + ": mechanism: " + ex.what());
    return;
  }
  p.cups = static_cast<int>(m.integer("cups"));
  p.axle_height = m.num("axle_height");
  p.start_x = m.num("start_x");
  p.phase0 = m.num("phase") * M_PI / 180;
  p.cup_length = m.num("cup_length");
  p.jaw_length = m.num("jaw_length");
  p.jaw_depth = m.num("jaw_depth");
  std::vector<mechanism::CamPoint> cam;
  if (const toml::node* c = m.node("cam")) {
    for (auto& row : *c->as_array()) {
      const toml::array& r = *row.as_array();
      if (r.size() != 2) {
        e.push_back(m.at("cam") + ": mechanism.cam rows are [phase_deg, opening_deg], not " + std::to_string(r.size()) + " values");
        return;
      }
      cam.push_back({r.get(0)->value<double>().value() * M_PI / 180, r.get(1)->value<double>().value() * M_PI / 180});
    }
  }
  try {
    p.cam = cam.empty() ? mechanism::Cam::standard() : mechanism::Cam(cam);
  } catch (const std::invalid_argument& ex) {
    e.push_back(m.at("cam") + ": mechanism." + ex.what());
  }
  p.mode = m.str("jaws") == "compliant" ? mechanism::JawMode::Compliant : mechanism::JawMode::Prescribed;
  p.spring_stiffness = m.num("spring_stiffness");
  p.spring_preload = m.num("spring_preload");
  std::vector<std::string> effects;
  if (const toml::node* ef = m.node("effects"))
    for (auto& x : *ef->as_array()) effects.push_back(x.value<std::string>().value());
  auto on = [&](const char* name) { return std::find(effects.begin(), effects.end(), name) != effects.end(); };
  for (const auto& ef : mechanism::mechanism_effects())
    if (m.node(ef.param) && !on(ef.name.c_str()))
      e.push_back(m.at(ef.param) + ": mechanism." + ef.param + " is a parameter of the effect '" + ef.name +
                  "', which is not switched on (add it to mechanism.effects)");
  p.spindle_friction = on("spindle_friction") ? m.num("spindle_friction") : 0.0;
  p.hinge_friction = on("jaw_hinge_friction") ? m.num("hinge_friction") : 0.0;
  ms.effects = effects;
  p.gravity = root.contains("domain") ? section(root, "domain").vec("gravity") : Vec3(0, 0, -9.81);
  // Geometry: the procedural prism duckbill, or CAD meshes in their hinge frames.
  const double rho = m.num("density"), th = m.num("shell_thickness");
  dem::shapes::DuckbillSize d;
  d.length = p.jaw_length;
  d.depth = p.jaw_depth;
  d.width = m.num("jaw_width");
  d.tip_width = m.num("tip_width");
  ms.cup_mesh = dem::shapes::box(Vec3(d.depth, d.width, p.cup_length), std::min(d.depth, d.width) / 3, true, true);
  ms.cup_mesh.transform(1, Vec3::UnitZ(), 0, Vec3(0, 0, -0.5 * p.cup_length));
  ms.jaw_mesh = dem::shapes::duckbill_jaw(d, +1);
  ms.jaw_mesh.transform(1, Vec3::UnitZ(), 0, Vec3(-0.5 * d.depth, 0, 0));  // hinge line through the origin
  for (const auto& [key, mesh] : {std::pair{"cup_mesh", &ms.cup_mesh}, std::pair{"jaw_mesh", &ms.jaw_mesh}}) {
    const std::string file = m.str(key);
    if (file.empty()) continue;
    const std::string path = file.front() == '/' ? file : base_dir + "/" + file;
    try {
      dem::MeshPlacement pl;
      pl.scale = m.num("mesh_scale");
      *mesh = dem::load_mesh(path, pl);
      sc.notes.push_back(std::string("mechanism.") + key + ": " + path + ": " + std::to_string(mesh->size()) + " triangles");
    } catch (const std::runtime_error& ex) {
      e.push_back(m.at(key) + ": mechanism." + key + ": " + ex.what());
      return;
    }
  }
  try {
    p.cup = mesh_mass(ms.cup_mesh, rho, th);
    p.jaw = mesh_mass(ms.jaw_mesh, rho, th);
  } catch (const std::invalid_argument& ex) {
    e.push_back(m.at("shell_thickness") + ": mechanism: " + ex.what());
    return;
  }
  const auto fd = mechanism::default_frame_and_disc(p.drive.radius);
  p.frame = fd.frame;
  p.frame.mass = m.num("frame_mass");
  p.disc = fd.disc;
  p.disc.inertia *= m.num("disc_mass") / fd.disc.mass;
  p.disc.mass = m.num("disc_mass");
  ms.end_time = m.num("end_time") > 0 ? m.num("end_time") : 2 * M_PI / p.drive.omega;
  ms.dt = m.num("dt");
  ms.output_interval = m.num("output_interval");
  std::ostringstream note;
  note << "mechanism: R = " << p.drive.radius << " m, omega = " << p.drive.omega << " rad/s, v = " << p.drive.speed
       << " m/s, lambda = " << p.drive.lambda << "; " << p.cups << " cups; cup " << p.cup.mass << " kg, jaw "
       << p.jaw.mass << " kg";
  sc.notes.push_back(note.str());
  sc.mechanism = std::move(ms);
}

Scenario extract(const toml::table& root, const std::string& base_dir, Errors& e) {
  Scenario sc;
  const Reader run = section(root, "run");
  sc.name = run.str("name");
  sc.run.end_time = run.num("end_time");
  sc.run.frame_interval = run.num("frame_interval");
  sc.run.progress_interval = run.num("progress_interval");
  if (run.num("checkpoint_at") > 0) sc.run.checkpoint_times.push_back(run.num("checkpoint_at"));
  if (const double ci = run.num("checkpoint_interval"); ci > 0) {
    // Each checkpoint is the whole state (megabytes): more than a thousand is a typo, not a plan.
    if (sc.run.end_time / ci > 1000)
      e.push_back(run.at({"checkpoint_interval", "end_time"}) + ": run.checkpoint_interval = " + fmt(ci) + " s would write " + fmt(sc.run.end_time / ci) +
                  " checkpoints before run.end_time = " + fmt(sc.run.end_time) + " s; at most 1000 (an interval >= " +
                  fmt(sc.run.end_time / 1000) + " s)");
    else
      for (double t = ci; t < sc.run.end_time - 1e-12; t += ci) sc.run.checkpoint_times.push_back(t);
  }
  sc.run.checkpoint_end = run.flag("checkpoint_end");
  sc.run.stop_kinetic_energy = run.num("stop_kinetic_energy");
  sc.run.stop_not_before = run.num("stop_not_before");
  sc.output = run.str("output");
  if (sc.output.empty() || sc.output == "." || sc.output == "..")
    e.push_back(run.at("output") + ": run.output = \"" + sc.output + "\" must name a file (e.g. \"results.h5\")");
  else if (sc.output.find('/') != std::string::npos)
    e.push_back(run.at("output") + ": run.output = \"" + sc.output + "\" must be a file name (use --out for the directory)");

  const Reader tm = section(root, "time");
  sc.time.dt = tm.num("dt");
  sc.time.rayleigh_fraction = tm.num("rayleigh_fraction");
  sc.time.max_rayleigh_fraction = tm.num("max_rayleigh_fraction");
  sc.time.impact_speed = tm.num("impact_speed");
  sc.time.min_steps_per_contact = tm.num("min_steps_per_contact");
  sc.time.max_bond_omega_dt = tm.num("max_bond_omega_dt");
  sc.time.force = tm.flag("force");
  sc.time.settle_dt = tm.num("settle_dt");
  sc.time.settle_until = tm.num("settle_until");
  if ((sc.time.settle_dt > 0) != (sc.time.settle_until > 0))
    e.push_back(tm.at({"settle_dt", "settle_until"}) + ": time.settle_dt = " + fmt(sc.time.settle_dt) +
                " and time.settle_until = " + fmt(sc.time.settle_until) + " s go together (both 0: one step throughout)");
  sc.run.settle_dt = sc.time.settle_dt;
  sc.run.settle_until = sc.time.settle_until;

  const Reader dom = section(root, "domain");
  sc.solver.domain_lo = dom.vec("min");
  sc.solver.domain_hi = dom.vec("max");
  sc.solver.skin = dom.num("skin");
  sc.solver.gravity = dom.vec("gravity");
  if (dom.t && dom.t->contains("min") && dom.t->contains("max") &&
      !(sc.solver.domain_lo.array() < sc.solver.domain_hi.array()).all())
    e.push_back(dom.at({"max", "min"}) + ": domain.max must exceed domain.min in x, y and z");

  for (const Reader& m : entries(root, "materials")) {
    models::Material mat;
    mat.name = m.str("name");
    mat.density = m.num("density");
    mat.poisson = m.num("poisson");
    const bool g = m.node("shear_modulus"), y = m.node("youngs_modulus");
    if (g == y)
      e.push_back(m.at("name") + ": material '" + mat.name + "' needs exactly one of shear_modulus or youngs_modulus");
    if (g) mat.shear_modulus = m.num("shear_modulus");
    if (y) mat.youngs_modulus = m.num("youngs_modulus");
    for (const auto& other : sc.materials)
      if (other.name == mat.name) e.push_back(m.at("name") + ": material '" + mat.name + "' is defined twice");
    sc.materials.push_back(models::complete_material(mat));
  }

  for (const Reader& p : entries(root, "pairs")) {
    PairSpec ps;
    const toml::array* mats = p.node("materials") ? p.node("materials")->as_array() : nullptr;
    if (!mats || mats->size() != 2) {
      e.push_back(p.at("materials") + ": pairs.materials must name exactly two materials");
      continue;
    }
    ps.a = mats->get(0)->value_or(std::string());
    ps.b = mats->get(1)->value_or(std::string());
    material_of(sc, ps.a, p.at("materials"), "pairs.materials", e);
    material_of(sc, ps.b, p.at("materials"), "pairs.materials", e);
    for (const auto& o : sc.pairs)
      if ((o.a == ps.a && o.b == ps.b) || (o.a == ps.b && o.b == ps.a))
        e.push_back(p.at("materials") + ": the pair " + ps.a + "-" + ps.b + " is defined twice (one [[pairs]] per pair of materials)");
    ps.choices = pair_choices(*p.t);
    try {
      for (const auto& spec : models::params_for(ps.choices))
        ps.values[spec.name] = p.node(spec.name) ? p.node(spec.name)->value<double>().value() : spec.def;
    } catch (const std::invalid_argument&) {  // already reported by validation
    }
    sc.pairs.push_back(ps);
  }

  for (const Reader& w : entries(root, "walls")) {
    WallSpec ws;
    ws.wall.name = w.str("name");
    ws.wall.point = w.vec("point");
    const Vec3 n = w.vec("normal");
    if (n.norm() < 1e-12) e.push_back(w.at("normal") + ": walls.normal must not be zero");
    ws.wall.normal = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::UnitZ();
    ws.wall.velocity = w.vec("velocity");
    ws.wall.axis_u = w.vec("axis_u");
    const Vec3 hs = w.vec("half_size");
    ws.wall.half_u = hs.x();
    ws.wall.half_v = hs.y();
    ws.wall.finite = hs.x() > 0 || hs.y() > 0;
    if (ws.wall.finite && (ws.wall.axis_u - ws.wall.axis_u.dot(ws.wall.normal) * ws.wall.normal).norm() < 1e-9)
      e.push_back(w.at("axis_u") + ": walls.axis_u must not be parallel to the wall normal");
    ws.material = w.str("material");
    ws.wall.material = material_of(sc, ws.material, w.at("material"), "walls.material", e);
    if (w.node("name") && std::any_of(sc.walls.begin(), sc.walls.end(), [&](const WallSpec& o) { return o.wall.name == ws.wall.name; }))
      e.push_back(w.at("name") + ": wall name '" + ws.wall.name + "' is used twice (a wall_load sensor names one wall)");
    sc.walls.push_back(ws);
  }

  extract_bodies(root, base_dir, sc, e);
  extract_mechanism(root, base_dir, sc, e);
  if (root.contains("coupling")) {
    const Reader c = section(root, "coupling");
    CouplingSpec cs;
    cs.settings.substeps = static_cast<int>(c.integer("substeps"));
    cs.settings.start_time = c.num("start_time");
    if (sc.time.settle_until > cs.settings.start_time)  // the coupling keeps dt from its start
      e.push_back(c.at("start_time") + ": coupling.start_time = " + fmt(cs.settings.start_time) +
                  " s is before time.settle_until = " + fmt(sc.time.settle_until) +
                  " s: the planter runs at time.dt; end the settling step before it starts");
    cs.settings.instantaneous = c.flag("instantaneous");
    cs.settings.record_interval = c.num("record_interval");
    cs.settings.idle_contacts = c.str("idle_planter") == "present";
    cs.observers = {"planting"};
    if (const toml::node* ob = c.node("observers"))
      if (const toml::array* a = ob->as_array()) {
        cs.observers.clear();
        for (const auto& x : *a) {
          const std::string name = x.value_or(std::string());
          if (coupling::coupling_observers().contains(name)) cs.observers.push_back(name);
          else e.push_back(c.at("observers") + ": coupling.observers: " + unknown_name_message("coupling observer", name,
                                                                                              coupling::coupling_observers().names()));
        }
      }
    cs.material = material_of(sc, c.str("material"), c.at("material"), "coupling.material", e);
    if (!sc.mechanism) e.push_back(c.at("substeps") + ": [coupling] needs a [mechanism] section to couple");
    sc.coupling = cs;
  }

  for (const Reader& f : entries(root, "factories")) {
    dem::FactorySpec fs;
    fs.name = f.str("name");
    fs.type = f.str("type");
    fs.material = material_of(sc, f.str("material"), f.at("material"), "factories.material", e);
    fs.lo = f.vec("region_min");
    fs.hi = f.vec("region_max");
    if (!(fs.lo.array() < fs.hi.array()).all())
      e.push_back(f.at({"region_max", "region_min"}) + ": factories.region_max must exceed region_min in x, y and z");
    const std::string psd = f.str("psd");
    if (psd != "none") {
      for (const char* k : {"radius", "radius_min", "radius_max"})
        if (f.node(k))
          e.push_back(f.at(k) + ": factory '" + fs.name + "' has both psd = \"" + psd + "\" and " + k +
                      ": give one of them (the psd's sizes are diameters)");
      std::string why;
      fs.radius.psd = read_size_distribution(f, psd, why);
      if (fs.radius.psd) {
        fs.radius.r_min = 0.5 * fs.radius.psd->d_min();
        fs.radius.r_max = 0.5 * fs.radius.psd->d_max();
        for (const auto& n : fs.radius.psd->notes()) sc.notes.push_back("factory '" + fs.name + "': " + n);
      } else {
        e.push_back(why);
      }
    } else {
      for (const char* k : {"psd_basis", "psd_sizes", "psd_mean", "psd_sd", "psd_median", "psd_sigma", "psd_min", "psd_max"})
        if (f.node(k))
          e.push_back(f.at(k) + ": factories." + k + " needs a size distribution: set psd (discrete, uniform, normal, lognormal or sieve)");
      const double r = f.num("radius");
      fs.radius.r_min = r > 0 ? r : f.num("radius_min");
      fs.radius.r_max = r > 0 ? r : f.num("radius_max");
      if (!(fs.radius.r_min > 0 && fs.radius.r_max >= fs.radius.r_min))
        e.push_back(f.at("radius") + ": factory '" + fs.name +
                    "' needs radius > 0, or 0 < radius_min <= radius_max, or a psd");
    }
    fs.velocity = f.vec("velocity");
    fs.spacing = f.num("spacing");
    if (fs.type == "lattice" && fs.spacing > 0 && fs.spacing < 2 * fs.radius.r_max)
      e.push_back(f.at("spacing") + ": factories.spacing = " + fmt(fs.spacing) +
                  " m is smaller than a particle diameter (" + fmt(2 * fs.radius.r_max) + " m)");
    fs.count = static_cast<long>(f.integer("count"));
    fs.packing_fraction = f.num("packing_fraction");
    fs.mass_rate = f.node("mass_rate") ? f.num("mass_rate") : 0.0;
    if (fs.type == "pour" && !f.node("mass_rate"))
      e.push_back(f.at("type") + ": pour factory '" + fs.name + "' needs mass_rate [kg/s]");
    fs.start = f.num("start");
    fs.end = f.num("end");
    if (fs.type == "pour" && fs.end <= fs.start)
      e.push_back(f.at({"end", "start"}) + ": factories.end must be later than start");
    fs.interval = f.num("interval");
    fs.seed = static_cast<uint64_t>(f.integer("seed"));
    for (const auto& o : sc.factories)
      if (o.name == fs.name) e.push_back(f.at("name") + ": factory name '" + fs.name + "' is used twice");
    // A region wholly outside the domain fills nothing: every particle would be removed at once.
    if (root.contains("domain") && (fs.lo.array() < fs.hi.array()).all() &&
        ((fs.hi.array() <= sc.solver.domain_lo.array()).any() || (fs.lo.array() >= sc.solver.domain_hi.array()).any()))
      e.push_back(f.at("region_min") + ": factory '" + fs.name + "' region [" + fmt(fs.lo.x()) + ", " + fmt(fs.lo.y()) + ", " +
                  fmt(fs.lo.z()) + "] - [" + fmt(fs.hi.x()) + ", " + fmt(fs.hi.y()) + ", " + fmt(fs.hi.z()) +
                  "] lies outside the domain: its particles would all be removed");
    sc.factories.push_back(fs);
  }

  // The particles' memory, estimated before anything is allocated: about 2.5 KB each (measured:
  // 25 MB for a bed of 10,115 with its neighbour list, history and mesh contacts; 3 KB taken).
  // More than 80 % of this machine's memory is refused (a lattice of 1.3e8 allocated until killed).
  {
    double total = 0, most = 0;
    std::string where, which;
    const auto readers = entries(root, "factories");
    for (size_t k = 0; k < sc.factories.size() && k < readers.size(); ++k) {
      const auto& f = sc.factories[k];
      const double rho = f.material >= 0 && static_cast<size_t>(f.material) < sc.materials.size() ? sc.materials[f.material].density : 0;
      const double n = rho > 0 || f.type != "pour" ? dem::estimated_particles(f, rho) : 0;
      total += n;
      if (n > most) most = n, where = readers[k].at("type"), which = f.name;
    }
    const double bytes = 3e3 * total, phys = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
    auto g3 = [](double x) {
      char b[32];
      std::snprintf(b, sizeof b, "%.3g", x);
      return std::string(b);
    };
    if (phys > 0 && bytes > 0.8 * phys)
      e.push_back(where + ": the factories would make about " + g3(total) + " particles (factory '" + which + "': " + g3(most) +
                  "), about " + g3(bytes / 1e9) + " GB at 3 KB each; this machine has " + g3(phys / 1e9) +
                  " GB: fewer particles (a larger radius or spacing, a smaller region or count)");
  }

  for (const Reader& s : entries(root, "sensors")) {
    dem::SensorSpec ss;
    ss.name = s.str("name");
    ss.type = s.str("type");
    ss.interval = s.num("interval");
    ss.point = s.vec("point");
    ss.normal = s.vec("normal");
    if (ss.normal.norm() < 1e-12) e.push_back(s.at("normal") + ": sensors.normal must not be zero");
    ss.axis_u = s.vec("axis_u");
    const Vec3 hs = s.vec("half_size");
    ss.half_u = hs.x();
    ss.half_v = hs.y();
    ss.lo = s.vec("region_min");
    ss.hi = s.vec("region_max");
    if ((ss.type == "mass_flow_box" || ss.type == "velocity_region") && !(ss.lo.array() < ss.hi.array()).all())
      e.push_back(s.at({"region_max", "region_min"}) + ": sensor '" + ss.name + "' needs region_max > region_min in x, y and z");
    ss.wall = s.str("wall");
    if (ss.type == "wall_load" &&
        std::none_of(sc.walls.begin(), sc.walls.end(), [&](const WallSpec& w) { return w.wall.name == ss.wall; })) {
      std::vector<std::string> names;
      std::string all;
      for (const auto& w : sc.walls) names.push_back(w.wall.name), all += (all.empty() ? "" : ", ") + w.wall.name;
      const std::string near = nearest(ss.wall, names);
      e.push_back(s.at("wall") + ": sensors.wall = \"" + ss.wall + "\" is not a wall (walls: " +
                  (all.empty() ? "none" : all) + ")" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
    if (ss.type == "body_load") {
      ss.wall = s.str("body");
      std::vector<std::string> names;
      for (const auto& b : sc.bodies) names.push_back(b.name);
      if (std::find(names.begin(), names.end(), ss.wall) == names.end()) {
        const std::string near = nearest(ss.wall, names);
        e.push_back(s.at("body") + ": sensors.body = \"" + ss.wall + "\" is not a mesh body (bodies: " +
                    all_names(names) + ")" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      }
    }
    for (const auto& o : sc.sensors)
      if (o.name == ss.name) e.push_back(s.at("name") + ": sensor name '" + ss.name + "' is used twice");
    if (ss.type == "energy") sc.solver.track_energy = true;  // the bookkeeping costs; only on demand
    sc.sensors.push_back(ss);
  }
  return sc;
}

}  // namespace

Scenario load_scenario_text(const std::string& text, const std::string& source, const std::vector<std::string>& overrides,
                            const std::string& base_dir) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& err) {
    throw ScenarioError({where(err.source()) + ": " + std::string(err.description())});
  }
  Errors e;
  g_override_origin.clear();
  merge_library(root, base_dir, e);
  for (const auto& o : overrides) apply_override(root, o, e);
  validate(root, e);
  if (!e.empty()) throw ScenarioError(e);
  Scenario sc = extract(root, base_dir, e);
  if (!e.empty()) throw ScenarioError(e);
  sc.source = source;
  std::ostringstream os;
  os << root;
  sc.text = os.str();
  return sc;
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.rfind("builtin:", 0) == 0) {
    const char* text = builtin_scenario(path.substr(8));
    if (!text) {
      std::vector<std::string> known;
      for (const auto& n : builtin_scenarios().names()) known.push_back("builtin:" + n);
      throw ScenarioError({path + ": " + unknown_name_message("built-in scenario", path, known)});
    }
    return load_scenario_text(text, path, overrides);
  }
  std::ifstream f(path);
  if (std::filesystem::is_directory(path))
    throw ScenarioError({path + ": is a directory; give a scenario file (.toml) or a builtin: name"});
  if (!f) throw ScenarioError({path + ": cannot open the scenario file"});
  std::stringstream ss;
  ss << f.rdbuf();
  const auto slash = path.rfind('/');
  return load_scenario_text(ss.str(), path, overrides, slash == std::string::npos ? "." : path.substr(0, slash));
}

models::ContactModel build_contact_model(const Scenario& s) {
  models::ContactModel cm;
  cm.set_materials(s.materials);
  std::vector<std::string> problems;
  for (const auto& p : s.pairs) {
    const int a = cm.material_index(p.a), b = cm.material_index(p.b);
    try {
      cm.set_pair(a, b, std::make_shared<models::PairLaw>(s.materials[a], s.materials[b], p.choices, p.values));
    } catch (const std::invalid_argument& ex) {
      problems.push_back(s.source + ": pair " + p.a + "-" + p.b + ": " + ex.what());
    }
  }
  // Only pairs that can meet need a law: particle materials with each other and with wall materials.
  std::vector<int> used_p, used_w;
  for (const auto& f : s.factories) used_p.push_back(f.material);
  for (const auto& w : s.walls) used_w.push_back(w.wall.material);
  for (const auto& b : s.bodies) used_w.push_back(b.material);
  if (s.coupling) used_w.push_back(s.coupling->material);
  auto need = [&](int a, int b) {
    if (!cm.law(a, b))
      problems.push_back(s.source + ": no [[pairs]] entry for materials " + s.materials[a].name + "-" +
                         s.materials[b].name + ", which can meet in this scenario");
  };
  for (int a : used_p) {
    for (int b : used_p) need(a, b);
    for (int b : used_w) need(a, b);
  }
  if (!problems.empty()) throw ScenarioError(problems);
  // Pairs that cannot meet get "no interaction" so the table is complete.
  for (int a = 0; a < int(s.materials.size()); ++a)
    for (int b = a; b < int(s.materials.size()); ++b)
      if (!cm.law(a, b)) cm.set_pair(a, b, std::make_shared<models::PairLaw>(s.materials[a], s.materials[b],
                                                                           std::vector<models::EffectChoice>{},
                                                                           models::ParamValues{}));
  return cm;
}

dem::TimeStepReport check_time_step(const Scenario& s, const models::ContactModel& cm) {
  std::vector<double> rmin(s.materials.size(), 0.0);  // smallest radius each factory material uses
  for (const auto& f : s.factories)
    rmin[f.material] = rmin[f.material] > 0 ? std::min(rmin[f.material], f.radius.r_min) : f.radius.r_min;
  dem::TimeStepPolicy pol = s.time;
  // Bonds forming after run.end_time do not bound the step (a repose test of a bonded soil). The
  // bond bound only refuses a step, never changes it, so a run continued past bond_time takes the
  // same step and is checked then. Not for a coupled scenario: dibble sweep settles it to the
  // coupling's start (run.end_time set there) before its cases continue past bond_time, and a step
  // the cases would refuse is refused before that settle is spent.
  pol.run_end = s.coupling ? 0.0 : s.run.end_time;
  return dem::choose_time_step(pol, cm, rmin);
}

std::unique_ptr<dem::Simulation> build_simulation(const Scenario& s, int threads, dem::TimeStepReport* report,
                                                  bool run_factories) {
  models::ContactModel cm = build_contact_model(s);
  const dem::TimeStepReport ts = check_time_step(s, cm);
  if (report) *report = ts;
  dem::SolverSettings st = s.solver;
  st.dt = ts.dt;
  st.threads = threads;
  st.max_bond_omega_dt = s.time.max_bond_omega_dt;
  st.force_time_step = s.time.force;
  auto sys = std::make_unique<dem::System>(st, std::move(cm));
  for (const auto& w : s.walls) sys->walls().push_back(w.wall);
  for (const auto& b : s.bodies) sys->mesh_bodies().emplace_back(b.name, b.mesh, b.material, b.reference, b.motion);
  // The coupled planter: its cups and jaws join the soil as mesh bodies (before the factories run,
  // so no particle is placed inside them).
  std::shared_ptr<CoupledPlanter> planter;
  if (s.coupling) {
    planter = std::make_shared<CoupledPlanter>();
    planter->planter = std::make_unique<mechanism::Planter>(s.mechanism->planter);
    planter->driver = std::make_unique<coupling::PlanterDriver>(*planter->planter, s.mechanism->cup_mesh,
                                                                s.mechanism->jaw_mesh, s.coupling->material);
    planter->coupling = std::make_unique<coupling::Coupling>(*sys, *planter->driver, s.coupling->settings);
    for (const auto& name : s.coupling->observers) planter->coupling->add_observer(coupling::coupling_observers().at(name)());
  }
  auto sim = std::make_unique<dem::Simulation>(std::move(sys), s.factories, s.sensors, s.run);
  if (planter) {
    sim->add_hook(planter->coupling.get());
    sim->keep(planter);
  }
  sim->set_scenario_text(s.text);
  if (run_factories) sim->setup();
  return sim;
}

}  // namespace dibble::app
