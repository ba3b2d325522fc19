#pragma once
// Measurement files: a set of experiments, each naming what to simulate and the
// conditions it ran at, with measured channels (scalars and time series), each with its
// uncertainty and unit. TOML:
//
//   [[experiments]]
//   name = "repose-a"                 # unique
//   type = "repose"                   # a built-in type (repose, shear, planting, penetration, blade:
//                                     # experiments/) or one this file declares ([[experiment_types]],
//                                     # experiments/declared_type.h)
//   scenario = "builtin:planting"     # the scenario file (default: the type's own, e.g.
//                                     # builtin:penetration; repose and shear generate theirs)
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
//   # further keys: types_from = "other.toml" (its [[experiment_types]] are declared here too)
//
// Every problem is reported with the file, line, key and what is allowed (ScenarioError).
#include <string>
#include <vector>

#include "experiment.h"

namespace dibble::loop {

using experiments::ChannelSpec;
using experiments::Experiment;
using experiments::MeasuredScalar;
using experiments::MeasuredSeries;

// Every problem (the file's and the declared types') with file and line; throws ScenarioError.
// Declared types are checked against their experiments' scenarios here, before anything runs.
std::vector<Experiment> load_measurements(const std::string& path);
// The file format back (load_measurements reads it): header lines become comments. Declared
// types are not written again: `types_from` names the file that declares them.
std::string measurements_toml(const std::vector<Experiment>& ex, const std::string& header, const std::string& types_from = "");

}  // namespace dibble::loop
