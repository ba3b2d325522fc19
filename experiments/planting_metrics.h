#pragma once
// The scalar results of a coupled planting run, read back from its results file: what a sweep
// compares case by case and what measurements of planting are compared with.
#include <string>
#include <vector>

namespace dibble::experiments {

struct Metric {
  std::string name, unit;
  double value;
  std::string doc;  // how it is computed
};

// From /series/mechanism, /series/events (by event name), /series/hole and the mass-flow-plane
// sensor `flow_sensor` (a scenario without a sensor of that name: its first mass-flow plane).
// Values that need a missing series are NaN (a run stopped before the tip left the soil has no
// reflux). Throws naming the file when it has no mechanism series (not a coupled run).
std::vector<Metric> planting_metrics(const std::string& results_h5, const std::string& flow_sensor = "interface_flow");
std::string metrics_csv(const std::vector<Metric>& m);  // name,unit,value,doc
std::string metrics_text(const std::vector<Metric>& m);  // aligned lines for the summary

}  // namespace dibble::experiments
