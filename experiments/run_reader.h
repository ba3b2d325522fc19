#pragma once
// Reading a finished run: a sensor's column by name, a CSV column by its header, the run's events
// by name, and the reductions of a series that scalar channels are made of. Every error names the
// file and what is there instead.
#include <cmath>
#include <string>
#include <vector>

#include "experiment.h"

namespace dibble::experiments {

// Column `column` (with or without its unit, "fz_mean" or "fz_mean [N]") of the series the sensor
// `sensor` wrote into results file `h5` (/series/SENSOR), times `scale`.
Series sensor_column(const std::string& h5, const std::string& sensor, const std::string& column, double scale = 1.0);

// The value in column `column` (its header) of CSV file `path`: the mean over its rows (finite
// values), or the first row's.
double csv_column(const std::string& path, const std::string& column, bool mean_over_rows);

// A run's events (/series/events), by name in time order. The names come from the series' own
// column header "event [1 lowest point, 2 max opening, ...]": a code is only ever decoded there.
struct RunEvent {
  std::string name;
  double t;
  size_t row = 0;  // of /series/events
};
std::vector<RunEvent> run_events(const std::string& h5);
// The first time event `name` happened; NaN when it did not.
double first_event(const std::vector<RunEvent>& events, const std::string& name);
// Column `column` of /series/events (an observer's, e.g. "max speed touching cup [m/s]"; matched
// with or without its " [unit]") at the first row of event `name`; NaN when the run has no such
// event or column (older runs recorded fewer columns).
double event_value(const std::string& h5, const std::string& name, const std::string& column);

// Reductions of a series (t increasing) over [from, to] (inclusive, NaN bounds: the whole series).
double series_max(const Series& s, double from = NAN, double to = NAN);
double series_min(const Series& s, double from = NAN, double to = NAN);
double series_mean(const Series& s, double from = NAN, double to = NAN);
double value_at(const Series& s, double t);  // linear interpolation, clamped to the ends
// The first time the series crosses `level` (upwards when it starts below, else downwards), by
// linear interpolation; NaN when it never does.
double crossing_time(const Series& s, double level);
// The time of the series' largest (smallest) value.
double time_of_max(const Series& s);
double time_of_min(const Series& s);
// The time the series first exceeds 20 % of its largest magnitude: where a tool meets the soil.
double onset(const Series& s);

}  // namespace dibble::experiments
