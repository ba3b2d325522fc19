#pragma once
#include <string>

namespace dibble::models {
// Text of a built-in data file ("seed" = models/data/seed_materials.toml), or nullptr.
const char* builtin_file(const std::string& name);
}
