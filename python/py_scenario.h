#pragma once
#include <string>
#include <vector>

#include "scenario.h"

namespace dibble::py {

// A scenario as Python holds it: where it came from plus the overrides, re-validated on every set.
struct PyScenario {
  bool from_text = false;
  std::string source, text, base_dir = ".";
  std::vector<std::string> overrides;
  app::Scenario sc;
  void reload();
  void set(const std::string& assignment);  // "section.key=value" (TOML value), as --set
  static PyScenario load(const std::string& path, const std::vector<std::string>& overrides);
  static PyScenario load_text(const std::string& text, const std::string& source, const std::string& base_dir,
                              const std::vector<std::string>& overrides);
};

}  // namespace dibble::py
