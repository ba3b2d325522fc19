#pragma once
// A size distribution for the virtual tests (`--param psd_file=FILE`): a TOML file holding a
// factory's psd keys (psd, psd_basis, psd_sizes, psd_mean, ...; docs/scenarios.md), inlined into
// the test's soil factory in place of its radius_min/radius_max.
#include <string>

namespace dibble::experiments {

// The file's text, checked to hold a `psd` key and nothing but psd_* keys; throws naming the file,
// the line and the key otherwise.
std::string read_psd_file(const std::string& path);
// The virtual tests' soil factory sizes: the psd file's keys, or radii within 5 % of `radius`.
std::string soil_sizes(const std::string& psd_keys, double radius);

}  // namespace dibble::experiments
