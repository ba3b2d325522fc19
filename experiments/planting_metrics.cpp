#include "planting_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "h5_reader.h"
#include "run_reader.h"

namespace dibble::experiments {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mass-flow-plane sensors write flow, cumulative and crossings.
bool is_flow_plane(const dem::SeriesData& s) {
  return s.column("flow") > 0 && s.column("cumulative") > 0 && s.column("crossings") > 0;
}

// The mean interface mass flow in each phase of cup 0's pass (the seed's Fig. 9 describes the flow
// phase by phase: slight from entry to the lowest point, rising while the duckbill opens, wave-like
// while it leaves, then steady at -0.00187 kg/s) and its steady value after the exit: the mean over
// the second half of the time from the exit to the run's end (the soil has had the first half to
// come to rest). NaN where the run lacks the events or the sensor.
void add_flow_phases(std::vector<Metric>& out, const dem::H5Reader& f, const std::string& plane, const std::vector<RunEvent>& ev) {
  Series flow;
  if (!plane.empty()) {
    const dem::SeriesData s = f.series(plane);
    flow = {s.column_values(0), s.column_values(s.column("flow"))};
  }
  auto mean = [&](double from, double to) {
    return flow.t.empty() || std::isnan(from) || std::isnan(to) || !(to > from) ? kNaN : series_mean(flow, from, to);
  };
  const double entry = first_event(ev, "entry"), lowest = first_event(ev, "lowest point"), open = first_event(ev, "max opening"),
               exit = first_event(ev, "exit"), end = flow.t.empty() ? kNaN : flow.t.back();
  const std::string of = plane.empty() ? "" : " of the mass-flow plane '" + plane + "'";
  out.push_back({"mass_flow_entry_lowest", "kg/s", mean(entry, lowest), "mean flow" + of + " from cup 0's entry to its lowest point"});
  out.push_back({"mass_flow_lowest_opening", "kg/s", mean(lowest, open), "mean flow" + of + " from the lowest point to the largest opening"});
  out.push_back({"mass_flow_opening_exit", "kg/s", mean(open, exit), "mean flow" + of + " from the largest opening to the exit"});
  out.push_back({"mass_flow_final", "kg/s", mean(0.5 * (exit + end), end),
                 "steady flow" + of + " after the exit: its mean over the second half of the time from the exit to the end"});
}

// The soil's speed at cup 0's lowest point and largest opening (the seed's Figs. 7-8: "the maximum
// velocity of soil particles at the contact interface", 0.10279 and 0.26138 m/s), read three ways
// (planting_observer.cpp): touching the cup, within one diameter of it, within 60 mm of the tip.
void add_event_speeds(std::vector<Metric>& out, const std::string& path) {
  const std::pair<const char*, const char*> events[] = {{"lowest point", "lowest"}, {"max opening", "max_opening"}};
  const std::pair<const char*, const char*> readings[] = {
      {"interface", "max speed touching cup"}, {"layer", "max speed within one diameter of cup"}, {"tip", "max speed near tip"}};
  const char* where[] = {"touching cup 0 (its jaws included)", "within one particle diameter of cup 0's surfaces",
                         "within 60 mm of cup 0's tip"};
  for (const auto& [event, tag] : events)
    for (int k = 0; k < 3; ++k)
      out.push_back({std::string(readings[k].first) + "_speed_" + tag, "m/s", event_value(path, event, readings[k].second),
                     std::string("largest soil speed ") + where[k] + " at its " + event});
  // Beside the seed's largest speed, the mean over the same particles: the largest of a few hundred
  // contacts is the extreme of a noisy sample, and moves between packings of one soil by more than
  // candidates move it (docs/seed.md, step 7); the mean is not the seed's quantity, a steadier one.
  for (const auto& [event, tag] : events)
    out.push_back({std::string("interface_mean_speed_") + tag, "m/s", event_value(path, event, "mean speed touching cup"),
                   std::string("mean speed of the soil touching cup 0 (its jaws included) at its ") + event});
}

}  // namespace

std::vector<Metric> planting_metrics(const std::string& path, const std::string& flow_sensor) {
  dem::H5Reader f(path);
  if (!f.has("series/mechanism")) throw std::runtime_error(path + ": no /series/mechanism (not a coupled run)");
  const dem::SeriesData m = f.series("mechanism");
  const auto events = run_events(path);
  const double entry = first_event(events, "entry"), exit = first_event(events, "exit");
  const int torque = m.column("drive torque"), draft = m.column("draft force"), power = m.column("drive power");
  if (torque < 0 || draft < 0 || power < 0) throw std::runtime_error(path + ": /series/mechanism lacks the drive columns");
  std::vector<int> hinge;  // first of each jaw's hinge fx, fy, fz
  for (size_t c = 0; c < m.columns.size(); ++c)
    if (m.columns[c].find("hinge fx") != std::string::npos) hinge.push_back(static_cast<int>(c));
  double tq_peak = 0, dr_peak = 0, jaw_peak = 0, tq_sum = 0, dr_sum = 0, work = 0;
  long in_soil = 0;
  for (size_t r = 0; r < m.rows(); ++r) {
    const double t = m.at(r, 0);
    tq_peak = std::max(tq_peak, std::fabs(m.at(r, torque)));
    dr_peak = std::max(dr_peak, std::fabs(m.at(r, draft)));
    for (int c : hinge)
      jaw_peak = std::max(jaw_peak, std::sqrt(std::pow(m.at(r, c), 2) + std::pow(m.at(r, c + 1), 2) + std::pow(m.at(r, c + 2), 2)));
    if (r > 0) work += 0.5 * (m.at(r, power) + m.at(r - 1, power)) * (t - m.at(r - 1, 0));
    const bool soil = !std::isnan(entry) && t >= entry && (std::isnan(exit) || t <= exit);
    if (soil) tq_sum += m.at(r, torque), dr_sum += m.at(r, draft), ++in_soil;
  }
  std::vector<Metric> out{
      {"drive_torque_peak", "N m", tq_peak, "largest |spindle drive torque| over the run"},
      {"drive_torque_mean", "N m", in_soil ? tq_sum / in_soil : kNaN, "mean drive torque while cup 0's tip is in the soil"},
      {"draft_peak", "N", dr_peak, "largest |draft force| over the run"},
      {"draft_mean", "N", in_soil ? dr_sum / in_soil : kNaN, "mean draft while cup 0's tip is in the soil"},
      {"jaw_load_peak", "N", jaw_peak, "largest hinge reaction force of any jaw"},
      {"drive_work", "J", work, "spindle work (drive power integrated over the run)"},
      {"entry_time", "s", entry, "cup 0's tip enters the free surface"},
      {"exit_time", "s", exit, "cup 0's tip leaves it"}};
  double depth = kNaN, length = kNaN, width = kNaN;
  if (f.has("series/hole")) {
    const dem::SeriesData h = f.series("hole");
    if (h.rows()) {
      const size_t r = h.rows() - 1;
      depth = h.at(r, h.column("depth")), length = h.at(r, h.column("length")), width = h.at(r, h.column("width"));
    }
  }
  out.push_back({"hole_depth", "m", depth, "planting hole at the end, below the free surface before planting"});
  out.push_back({"hole_length", "m", length, "its extent along the travel"});
  out.push_back({"hole_width", "m", width, "its extent across"});
  double reflux = kNaN;
  std::string sensor;
  // The sensor named `flow_sensor`; a scenario without one: its first mass-flow plane.
  std::vector<std::string> planes;
  for (const auto& name : f.series_names())
    if (is_flow_plane(f.series(name))) planes.push_back(name);
  if (std::find(planes.begin(), planes.end(), flow_sensor) != planes.end()) planes = {flow_sensor};
  if (!planes.empty() && !std::isnan(exit)) {
    const dem::SeriesData s = f.series(planes.front());
    const Series cum{s.column_values(0), s.column_values(s.column("cumulative"))};
    reflux = -(cum.v.back() - value_at(cum, exit));
    sensor = planes.front();
  }
  out.push_back({"reflux_mass", "kg", reflux,
                 "soil flowing back down through the mass-flow plane" + (sensor.empty() ? std::string() : " '" + sensor + "'") +
                     " after the tip's exit (net, downwards positive)"});
  add_flow_phases(out, f, planes.empty() ? std::string() : planes.front(), events);
  add_event_speeds(out, path);
  return out;
}

std::string metrics_csv(const std::vector<Metric>& m) {
  std::ostringstream os;
  os << "name,unit,value,doc\n";
  for (const auto& x : m) {
    char b[64];
    std::snprintf(b, sizeof b, "%.9g", x.value);
    os << x.name << "," << x.unit << "," << b << ",\"" << x.doc << "\"\n";
  }
  return os.str();
}

std::string metrics_text(const std::vector<Metric>& m) {
  std::ostringstream os;
  for (const auto& x : m) {
    char b[160];
    std::snprintf(b, sizeof b, "  %-18s %12.6g %-4s %s\n", x.name.c_str(), x.value, x.unit.c_str(), x.doc.c_str());
    os << b;
  }
  return os.str();
}

}  // namespace dibble::experiments
