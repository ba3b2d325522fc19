#pragma once
// The checks every TOML input of the loop shares (measurement files, declared experiment types):
// "FILE:LINE", unknown keys with the nearest valid one, arrays of numbers.
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <toml++/toml.h>

#include "registry.h"

namespace dibble::experiments {

inline std::string at(const std::string& file, const toml::node& n) { return file + ":" + std::to_string(n.source().begin.line); }

inline void check_keys(const toml::table& t, const std::vector<std::string>& allowed, const std::string& what,
                       const std::string& file, std::vector<std::string>& e) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const std::string near = nearest_name(key, allowed);
    e.push_back(at(file, v) + ": unknown key '" + key + "' in " + what + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                "; valid keys: " + joined_names(allowed));
  }
}

// Key `key` of table t as a T (std::string, double, bool), `def` when it is absent; a value of
// another type is an error at its line, never silently the default.
template <class T>
T value_of(const toml::table& t, const std::string& key, T def, const std::string& file, const std::string& what,
           std::vector<std::string>& e) {
  const toml::node* n = t.get(key);
  if (!n) return def;
  if (auto v = n->value_exact<T>()) return *v;
  if constexpr (std::is_same_v<T, double>)
    if (auto i = n->value_exact<int64_t>()) return static_cast<double>(*i);  // 1 is 1.0
  const char* type = std::is_same_v<T, std::string> ? "a string" : std::is_same_v<T, double> ? "a number" : "true or false";
  std::ostringstream shown;  // what was given, unless it is a table or a long array
  if (n->is_table()) shown << "a table";
  else if (n->is_array()) shown << "an array";
  else n->visit([&](const auto& v) { shown << v; });
  e.push_back(at(file, *n) + ": " + what + "." + key + " must be " + type + ", not " + shown.str());
  return def;
}

// The numbers of array `key` (errors at the array's or the element's line).
inline std::vector<double> numbers(const toml::node* n, const std::string& key, const std::string& file, const std::string& where,
                                   std::vector<std::string>& e) {
  std::vector<double> v;
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a) {
    e.push_back(where + ": '" + key + "' must be an array of numbers");
    return v;
  }
  for (const auto& x : *a) {
    if (auto d = x.value<double>()) v.push_back(*d);
    else e.push_back(at(file, x) + ": '" + key + "' holds a value that is not a number");
  }
  return v;
}

}  // namespace dibble::experiments
