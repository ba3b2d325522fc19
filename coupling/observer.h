#pragma once
// What an experiment watches in a coupled run beyond the mechanism's loads: an observer the
// Coupling calls at fixed points, owned and registered by the experiment (the planting
// experiment's is experiments/planting_observer.cpp: the free surface before planting, the tip's
// entry and exit, the soil's speed around the tip at each event, the hole left behind). The
// Coupling itself stays generic: poses, loads, the mechanism's rows and named events.
// A scenario names its observers in [coupling] observers (default: ["planting"]).
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "h5_writer.h"
#include "registry.h"
#include "state_archive.h"
#include "system.h"

namespace dibble::coupling {

// What an observer says of an event when it happens: a line for the run summary and its values in
// the event's /series/events row (one per event_columns()).
struct EventRecord {
  std::string note;
  std::vector<double> values;
};

class CouplingObserver {
 public:
  virtual ~CouplingObserver() = default;
  // The mechanism starts (the first coupling interval), before it steps.
  virtual void on_start(const dem::System& sys) {}
  // The mechanism has stepped to DEM time t_end (the interval's end); `focus` is the driver's
  // focus point then. Returns events (name, DEM time) to record (names from event_kinds()).
  virtual std::vector<std::pair<std::string, double>> after_interval(const dem::System& sys, const Vec3& focus, double t_end) {
    return {};
  }
  // The columns its values add to every /series/events row ("name [unit]").
  virtual std::vector<std::string> event_columns() const { return {}; }
  // Event `name` happens now (DEM time sys.time()), the driver's focus at `focus`.
  virtual EventRecord on_event(const dem::System& sys, const Vec3& focus, const std::string& name) = 0;
  // With every record of the coupling (after its own series): the observer's series.
  virtual void record(dem::H5Writer& out, const dem::System& sys) {}
  // Lines for the run summary, after the coupling's.
  virtual std::string summary(const dem::System& sys) const { return ""; }
  // Checkpoints, under the coupling's key (after the mechanism has started).
  virtual void save(dem::StateArchive& a, const std::string& key) const {}
  virtual void load(const dem::StateArchive& a, const std::string& key) {}
};

using ObserverFactory = std::function<std::unique_ptr<CouplingObserver>()>;
Registry<ObserverFactory>& coupling_observers();
struct ObserverRegistrar {
  ObserverRegistrar(const std::string& name, ObserverFactory f) { coupling_observers().add(name, std::move(f)); }
};

}  // namespace dibble::coupling
