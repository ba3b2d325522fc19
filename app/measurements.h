#pragma once
// Measurement files (issue #8): a set of experiments, each naming what to simulate and the
// conditions it ran at, with measured channels (scalars and time series), each with its
// uncertainty and unit. TOML:
//
//   [[experiments]]
//   name = "repose-a"                 # unique
//   type = "repose"                   # repose, shear, planting, penetration, blade
//   scenario = "builtin:planting"     # planting, penetration, blade: the scenario file (default:
//                                     # builtin:planting, builtin:penetration, builtin:blade)
//   conditions = { "pairs.soil-steel.rolling_friction" = 0.13 }   # overrides, as --set
//   [[experiments.scalars]]
//   channel = "repose_angle"          # one of the type's channels (below)
//   value = 36.23
//   uncertainty = 0.5                 # one standard deviation, same unit
//   unit = "deg"                      # must be the channel's unit
//   [[experiments.series]]
//   channel = "drive_torque"
//   unit = "N m"
//   uncertainty = 0.5
//   t = [5.0, 5.1, ...]               # [s], increasing; or file = "torque.csv" (t,value rows)
//   values = [0.0, 1.2, ...]
//
// Every problem is reported with the file, line, key and what is allowed (ScenarioError).
#include <map>
#include <string>
#include <vector>

namespace dibble::app {

struct MeasuredScalar {
  std::string channel, unit;
  double value = 0, uncertainty = 0;
};

struct MeasuredSeries {
  std::string channel, unit;
  double uncertainty = 0;
  std::vector<double> t, values;
};

struct Experiment {
  std::string name, type, scenario;
  std::vector<std::string> conditions;  // "key=value", as --set
  std::vector<MeasuredScalar> scalars;
  std::vector<MeasuredSeries> series;
};

struct ChannelSpec {
  std::string name, unit, doc;
  bool series = false;
};
// The channels each experiment type can be compared on.
const std::map<std::string, std::vector<ChannelSpec>>& measurement_channels();

std::vector<Experiment> load_measurements(const std::string& path);
// The file format back (load_measurements reads it): header lines become comments.
std::string measurements_toml(const std::vector<Experiment>& ex, const std::string& header);

}  // namespace dibble::app
