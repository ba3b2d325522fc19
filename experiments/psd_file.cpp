#include "psd_file.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

namespace dibble::experiments {

std::string read_psd_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::invalid_argument("--param psd_file: cannot open '" + path + "'");
  std::stringstream ss;
  ss << f.rdbuf();
  toml::table t;
  try {
    t = toml::parse(ss.str(), path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw std::invalid_argument(path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) + ": " +
                                std::string(e.description()));
  }
  if (!t.contains("psd"))
    throw std::invalid_argument(path + ": a psd file needs a psd key (discrete, uniform, normal, lognormal or sieve)");
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (key.rfind("psd", 0) != 0)
      throw std::invalid_argument(path + ":" + std::to_string(v.source().begin.line) + ": '" + key +
                                  "' is not a psd key (a psd file holds psd, psd_basis, psd_sizes, psd_mean, psd_sd, "
                                  "psd_median, psd_sigma, psd_min, psd_max)");
  }
  return ss.str();
}

std::string soil_sizes(const std::string& psd_keys, double radius) {
  if (!psd_keys.empty()) return psd_keys + (psd_keys.back() == '\n' ? "" : "\n");
  std::ostringstream t;
  t.precision(10);  // as the tests' scenario text
  t << "radius_min = " << 0.95 * radius << "\nradius_max = " << 1.05 * radius << "\n";
  return t.str();
}

}  // namespace dibble::experiments
