#pragma once
// The scenario file's schema: every section and key with type, unit, default, range and meaning.
// Validation, defaults and docs/scenarios.md all come from this one table.
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace dibble::app {

enum class KeyType { Float, Int, Bool, String, Vec3, Vec2, StringList, Rows };
const char* type_name(KeyType t);

struct KeySpec {
  std::string name;
  KeyType type;
  std::string unit;     // SI unit or "-"
  std::string def;      // default as TOML text; empty = required (when `required`) or no default
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::string doc;
  std::vector<std::string> choices;  // allowed strings (String keys)
  bool required = false;
};

struct SectionSpec {
  std::string name;
  bool array = false;  // [[name]] array of tables
  std::string doc;
  std::vector<KeySpec> keys;
  // For sections with a "type" key: which keys apply to each type (keys not listed anywhere apply
  // to all types).
  std::map<std::string, std::vector<std::string>> by_type;
};

const std::vector<SectionSpec>& schema();
const SectionSpec* find_section(const std::string& name);
const KeySpec* find_key(const SectionSpec& s, const std::string& key);
// Levenshtein-nearest of `word` among `options` ("" when none is close).
std::string nearest(const std::string& word, const std::vector<std::string>& options);
// Markdown reference of every section and key, and of every effect's pair parameters.
std::string schema_markdown();

}  // namespace dibble::app
