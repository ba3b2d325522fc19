// The coupled planting run (examples/planting_test.toml, examples/planting.toml): the planter's
// mechanism plants into a settled bed. Channels: the run's metrics (planting_metrics.h) and the
// drive torque, draft (/series/mechanism) and interface mass flow (the sensor named "interface_flow",
// as the shipped planting scenarios name it; reflux_mass falls back to the first mass-flow plane)
// vs time. Phases: the run's own events: before entry, entry to lowest point, lowest point to max
// opening, max opening to exit, after exit.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "experiment_type.h"
#include "planting_metrics.h"
#include "run_reader.h"
#include "scenario.h"

namespace dibble::experiments {
namespace {

class Planting final : public ExperimentType {
 public:
  Planting()
      : ExperimentType({"planting", "coupled planting run: mechanism + soil (examples/planting.toml)", "builtin:planting", true, true,
                        {{"drive_torque_peak", "N m", "largest spindle drive torque"},
                         {"drive_torque_mean", "N m", "mean drive torque while in the soil"},
                         {"draft_peak", "N", "largest draft"},
                         {"jaw_load_peak", "N", "largest jaw hinge force"},
                         {"hole_depth", "m", "planting hole depth"},
                         {"hole_length", "m", "planting hole length"},
                         {"hole_width", "m", "planting hole width"},
                         {"reflux_mass", "kg", "soil flowing back after the exit"},
                         {"interface_speed_lowest", "m/s", "largest speed of the soil touching cup 0 at its lowest point"},
                         {"interface_speed_max_opening", "m/s", "largest speed of the soil touching cup 0 at its largest opening"},
                         {"layer_speed_lowest", "m/s", "largest soil speed within one diameter of cup 0, lowest point"},
                         {"layer_speed_max_opening", "m/s", "largest soil speed within one diameter of cup 0, largest opening"},
                         {"tip_speed_lowest", "m/s", "largest soil speed within 60 mm of cup 0's tip, lowest point"},
                         {"tip_speed_max_opening", "m/s", "largest soil speed within 60 mm of cup 0's tip, largest opening"},
                         {"interface_mean_speed_lowest", "m/s", "mean speed of the soil touching cup 0 at its lowest point"},
                         {"interface_mean_speed_max_opening", "m/s", "mean speed of the soil touching cup 0 at its largest opening"},
                         {"mass_flow_entry_lowest", "kg/s", "mean interface mass flow from entry to the lowest point"},
                         {"mass_flow_lowest_opening", "kg/s", "mean interface mass flow from the lowest point to the largest opening"},
                         {"mass_flow_opening_exit", "kg/s", "mean interface mass flow from the largest opening to the exit"},
                         {"mass_flow_final", "kg/s", "steady interface mass flow after the exit"},
                         {"drive_torque", "N m", "spindle drive torque vs time", true},
                         {"draft", "N", "draft vs time", true},
                         {"mass_flow", "kg/s", "interface mass flow vs time", true}}}) {
    // 2 (2026-12-24): the idle planter takes no contacts before coupling.start_time (the fill's
    // soil resting on it was taken for the free surface, and the phases fired at the start).
    // 3 (2026-12-24): the tip's exit counts only while it rises (a slanted entry grazing the
    // surface's particle-sized roughness fired "exit" a few ms after "entry": experiments/planting_observer.cpp).
    info_.results_version = 3;
  }
  Series model_series(const Experiment&, const std::string& channel, const std::string& dir) const override {
    const std::string h5 = dir + "/results.h5";
    if (channel == "drive_torque") return sensor_column(h5, "mechanism", "drive torque");
    if (channel == "draft") return sensor_column(h5, "mechanism", "draft force");
    return sensor_column(h5, kFlowSensor, "flow");  // mass_flow
  }
  double model_scalar(const Experiment& e, const std::string& channel, const std::string& dir) const override {
    for (const auto& m : planting_metrics(dir + "/results.h5", kFlowSensor))
      if (m.name == channel) return m.value;
    throw std::runtime_error("experiment '" + e.name + "': no planting metric '" + channel + "'");
  }
  // The interface mass flow is the sensor kFlowSensor's: a scenario without it is refused before any run.
  void check(const Experiment& e, const std::string& file) const override {
    if (std::none_of(e.series.begin(), e.series.end(), [](auto& s) { return s.channel == "mass_flow"; })) return;
    const app::Scenario sc = app::load_scenario(e.scenario, e.conditions);
    std::vector<std::string> names;
    for (const auto& s : sc.sensors) names.push_back(s.name);
    if (std::find(names.begin(), names.end(), kFlowSensor) == names.end())
      throw std::invalid_argument(file + ": experiment '" + e.name + "': channel mass_flow is read from the mass_flow_plane sensor '" +
                                  kFlowSensor + "', which scenario " + e.scenario + " lacks (its sensors: " + joined_names(names) + ")");
  }
  std::vector<Phase> phases(const Experiment&, const MeasuredSeries& m, const std::string& dir) const override {
    const auto ev = run_events(dir + "/results.h5");
    const double lo = m.t.front(), hi = m.t.back() + 1e-9;
    const double cut[] = {lo, first_event(ev, "entry"), first_event(ev, "lowest point"), first_event(ev, "max opening"),
                          first_event(ev, "exit"), hi};
    const char* names[] = {"before entry", "entry to lowest point", "lowest point to max opening", "max opening to exit",
                           "after exit"};
    std::vector<Phase> p;
    double from = lo;
    for (int k = 0; k < 5; ++k) {  // an event that did not happen merges its two phases
      const double to = k == 4 ? hi : cut[k + 1];
      if (std::isnan(to) || to <= from) continue;
      p.push_back({names[k], from, to});
      from = to;
    }
    if (p.empty()) p.push_back({"all", lo, hi});
    return p;
  }

 private:
  static constexpr const char* kFlowSensor = "interface_flow";
};

const TypeRegistrar reg(std::make_shared<Planting>());

}  // namespace
}  // namespace dibble::experiments
