#pragma once
// Model versions: what a model is, as overrides of the experiments' scenarios. A TOML file:
//   name = "v2-cohesion"                       # unique in a ledger
//   parent = "baseline"                        # the version it was derived from (optional)
//   fitted_to = "measurements.toml"            # the data its new values were fitted to (optional)
//   note = "diagnose: sjkr on soil-soil"       # optional
//   sets = ['pairs.soil-soil.extras=["sjkr"]', "pairs.soil-soil.cohesion_energy_density=2.1e4"]
//   [by_type]                                  # optional: per experiment type, after sets
//   penetration = ["factories.soil.radius_min=0.00088"]
// `sets` are --set overrides applied to every experiment's scenario (after its conditions).
#include <map>
#include <string>
#include <vector>

#include "measurements.h"

namespace dibble::loop {

struct ModelVersion {
  std::string name = "baseline", parent, fitted_to, note;
  std::vector<std::string> sets;
  // Overrides for one experiment type only, after `sets` ([by_type] penetration = [...]): e.g. the
  // particle sizes of a test's own soil sample.
  std::map<std::string, std::vector<std::string>> by_type;
  // What applies to experiment `e`: its conditions, then sets, then by_type[e.type].
  std::vector<std::string> overrides_for(const Experiment& e) const;
};
ModelVersion load_model(const std::string& path);  // errors name the file and key
void save_model(const ModelVersion& m, const std::string& path);

}  // namespace dibble::loop
