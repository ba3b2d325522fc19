#pragma once
// Experiment types declared in a measurement file, with no C++ (docs/experiments.md):
//
//   [[experiment_types]]
//   name = "punch"                       # a new type name (not a built-in one)
//   doc = "cylinder punch into a polydisperse bed"
//   scenario = "punch.toml"              # default scenario of its experiments (beside the file)
//   bed = true                           # the scenario writes a checkpoint at the end of settling
//   [[experiment_types.series]]          # a series channel: a sensor's column
//   channel = "force"
//   unit = "N"                           # must be the column's unit
//   sensor = "punch"                     # a [[sensors]] name of the scenario ("mechanism": a coupled run's)
//   column = "fz_mean"
//   scale = 1.0                          # model value = scale x column (-1: a sign)
//   [[experiment_types.scalars]]         # a scalar channel: a reduction of a series channel
//   channel = "peak_force"
//   unit = "N"
//   of = "force"
//   reduce = "max"                       # max, min, mean, value_at, crossing_time, time_of_max, time_of_min
//   from = { time = 0.2 }                # optional window (events, below); value_at: at = EVENT;
//   level = 1.0                          # crossing_time: the level
//   [[experiment_types.phases]]          # in order; each ends at its `until` event, the last at the end
//   name = "loading"
//   until = { max = "force" }
//
// Events: { time = T }, { fraction = F } (of the span), { max = "CH" }, { min = "CH" },
// { crossing = "CH", level = L }, { event = "entry" } (a coupled run's event, coupling.h
// event_kinds). Channel events are found on the measured series of that channel (the same for
// every model version; source = "model" for the model's); scalar windows on the model's series.
// An event at a measured sample (max, min) closes its phase with that sample in it.
// Everything that can be checked is checked before any run: unknown sensors and columns (against
// the scenario), units, phases whose events never happen in the measured data, their order.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "experiment_type.h"

namespace dibble::experiments {

struct EventSpec {
  enum class Kind { Time, Fraction, Max, Min, Crossing, RunEvent } kind = Kind::Time;
  double value = 0;      // Time: t [s]; Fraction: of the span; Crossing: the level
  std::string channel;   // Max, Min, Crossing
  std::string event;     // RunEvent
  bool model = false;    // channel events on the model's series
  std::string where;     // file:line
  std::string text() const;  // as written
};

struct DeclaredSeries {
  ChannelSpec spec;
  std::string sensor, column, where;
  std::string where_sensor, where_column, where_unit;  // file:line of those keys
  double scale = 1;
};

struct DeclaredScalar {
  ChannelSpec spec;
  std::string of, reduce, where;
  std::optional<EventSpec> from, to, at;
  double level = 0;
};

struct DeclaredPhase {
  std::string name, where;
  std::optional<EventSpec> until;  // none: the last phase, to the end
};

class DeclaredType final : public ExperimentType {
 public:
  DeclaredType() : ExperimentType({}) {}  // filled by parse_declared_types
  double model_scalar(const Experiment& e, const std::string& channel, const std::string& dir) const override;
  Series model_series(const Experiment& e, const std::string& channel, const std::string& dir) const override;
  std::vector<Phase> phases(const Experiment& e, const MeasuredSeries& m, const std::string& dir) const override;

  // What needs the experiment: its scenario's sensors and columns, the units, the measured events.
  void validate(const Experiment& e, const std::string& file, std::vector<std::string>& errors) const;

  std::string where;  // file:line of the declaration

 private:
  friend std::vector<std::shared_ptr<DeclaredType>> parse_declared_types(const toml::array&, const std::string&,
                                                                         std::vector<std::string>&);
  // The time of event `ev`: channel events on `measured` (when given, and the event is not
  // source = "model"), else on the model's series of run `dir` ("" = no run: NaN); fractions of [lo, hi].
  double resolve(const EventSpec& ev, const std::vector<MeasuredSeries>* measured, const Experiment& e, const std::string& dir,
                 double lo, double hi) const;
  const DeclaredSeries* series_decl(const std::string& channel) const;

  std::vector<DeclaredSeries> series_;
  std::vector<DeclaredScalar> scalars_;
  std::vector<DeclaredPhase> phases_;
};

// The [[experiment_types]] of measurement file `file`; problems appended to `errors` with file and line.
std::vector<std::shared_ptr<DeclaredType>> parse_declared_types(const toml::array& a, const std::string& file,
                                                                std::vector<std::string>& errors);

}  // namespace dibble::experiments
