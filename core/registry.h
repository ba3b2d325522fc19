#pragma once
// One small registry for named kinds of things (experiment types, and step by step sensors, mesh
// shapes, factories, mechanism effects): add / find / names / at, and the one message a user gets
// for a name that is not there:
//   unknown experiment type 'penetratoin' (known: blade, penetration, planting) (did you mean 'penetration'?)
// A kind self-registers from its own file with a static Registrar, so adding one is adding one file
// (the library holding them is linked whole, as the effect library is: no registrar is dropped).
#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dibble {

// Levenshtein-nearest of `word` among `options`; "" when none is within max(2, |word| / 2) edits.
inline std::string nearest_name(const std::string& word, const std::vector<std::string>& options) {
  std::string best;
  size_t best_d = static_cast<size_t>(-1);
  for (const auto& o : options) {
    std::vector<size_t> prev(o.size() + 1), cur(o.size() + 1);
    for (size_t j = 0; j <= o.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= word.size(); ++i) {
      cur[0] = i;
      for (size_t j = 1; j <= o.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (word[i - 1] == o[j - 1] ? 0 : 1)});
      prev.swap(cur);
    }
    if (prev[o.size()] < best_d) best_d = prev[o.size()], best = o;
  }
  return best_d <= std::max<size_t>(2, word.size() / 2) ? best : "";
}

inline std::string joined_names(const std::vector<std::string>& names, const std::string& sep = ", ") {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : sep) + n;
  return s;
}

// "KIND 'name' (known: a, b, c) (did you mean 'b'?)": the one way every kind names what it lacks.
inline std::string named_among(const std::string& kind, const std::string& name, const std::vector<std::string>& known) {
  const std::string near = nearest_name(name, known);
  return kind + " '" + name + "' (known: " + (known.empty() ? "none" : joined_names(known)) + ")" +
         (near.empty() ? "" : " (did you mean '" + near + "'?)");
}
// "unknown KIND 'name' (known: ...) (did you mean ...)"; "has no " + named_among(...) reads as well.
inline std::string unknown_name_message(const std::string& kind, const std::string& name, const std::vector<std::string>& known) {
  return "unknown " + named_among(kind, name, known);
}

// Thrown by Registry::at: the message above, and the pieces for callers that reword it.
class UnknownName : public std::invalid_argument {
 public:
  UnknownName(std::string kind, std::string name, std::vector<std::string> known)
      : std::invalid_argument(unknown_name_message(kind, name, known)), kind_(std::move(kind)), name_(std::move(name)),
        known_(std::move(known)) {}
  const std::string& kind() const { return kind_; }
  const std::string& name() const { return name_; }
  const std::vector<std::string>& known() const { return known_; }
  std::string suggestion() const { return nearest_name(name_, known_); }

 private:
  std::string kind_, name_;
  std::vector<std::string> known_;
};

template <class T>
class Registry {
 public:
  explicit Registry(std::string kind) : kind_(std::move(kind)) {}

  // Adds `value` under `name`; a name registered twice is a programming error (two files claim it).
  T& add(const std::string& name, T value) {
    if (name.empty()) throw std::logic_error("registry of " + kind_ + "s: empty name");
    auto [it, fresh] = items_.emplace(name, std::move(value));
    if (!fresh) throw std::logic_error("registry of " + kind_ + "s: '" + name + "' is registered twice");
    return it->second;
  }
  const T* find(std::string_view name) const {
    auto it = items_.find(std::string(name));
    return it == items_.end() ? nullptr : &it->second;
  }
  bool contains(std::string_view name) const { return find(name) != nullptr; }
  // The item, or UnknownName naming the kind, the known names and the nearest one.
  const T& at(std::string_view name) const {
    if (const T* t = find(name)) return *t;
    throw UnknownName(kind_, std::string(name), names());
  }
  std::vector<std::string> names() const {  // sorted: messages and listings are stable
    std::vector<std::string> n;
    for (const auto& [k, v] : items_) n.push_back(k);
    return n;
  }
  size_t size() const { return items_.size(); }
  const std::string& kind() const { return kind_; }
  // Every item in name order.
  std::vector<const T*> all() const {
    std::vector<const T*> v;
    for (const auto& [k, x] : items_) v.push_back(&x);
    return v;
  }

 private:
  std::string kind_;
  std::map<std::string, T> items_;
};

}  // namespace dibble
