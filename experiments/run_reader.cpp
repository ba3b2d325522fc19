#include "run_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "csv.h"
#include "h5_reader.h"

namespace dibble::experiments {

Series sensor_column(const std::string& h5, const std::string& sensor, const std::string& column, double scale) {
  dem::H5Reader f(h5);
  if (!f.has("series/" + sensor)) {
    std::string known;
    for (const auto& n : f.series_names()) known += (known.empty() ? "" : ", ") + n;
    throw std::runtime_error(h5 + ": no series of sensor '" + sensor + "' (the run wrote: " + known + ")");
  }
  const dem::SeriesData s = f.series(sensor);
  const int c = s.column(column);
  if (c < 0) {
    std::string known;
    for (size_t k = 1; k < s.columns.size(); ++k) known += (known.empty() ? "" : ", ") + s.columns[k];
    throw std::runtime_error(h5 + ": sensor '" + sensor + "' has no column '" + column + "' (its columns: " + known + ")");
  }
  Series out;
  for (size_t r = 0; r < s.rows(); ++r) out.t.push_back(s.at(r, 0)), out.v.push_back(scale * s.at(r, c));
  return out;
}

double csv_column(const std::string& path, const std::string& column, bool mean_over_rows) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot read it (did the test run?)");
  std::string line;
  std::getline(f, line);
  const auto head = split_csv(line);
  int col = -1;
  for (size_t k = 0; k < head.size(); ++k)
    if (head[k] == column || head[k].substr(0, head[k].find(" [")) == column) col = static_cast<int>(k);
  if (col < 0) throw std::runtime_error(path + ": no column '" + column + "' (the header is: " + line + ")");
  double sum = 0;
  int n = 0;
  for (int row = 2; std::getline(f, line); ++row) {
    const auto cells = split_csv(line);
    if (static_cast<int>(cells.size()) <= col) continue;
    const double v = parse_number(cells[col], path + ":" + std::to_string(row));
    if (std::isfinite(v)) sum += v, ++n;
    if (!mean_over_rows) break;
  }
  if (!n) throw std::runtime_error(path + ": no value in column '" + column + "'");
  return sum / n;
}

std::vector<RunEvent> run_events(const std::string& h5) {
  dem::H5Reader f(h5);
  std::vector<RunEvent> out;
  if (!f.has("series/events")) return out;
  const dem::SeriesData s = f.series("events");
  if (s.columns.size() < 2) return out;
  // "event [1 lowest point, 2 max opening, 3 entry, 4 exit]": code -> name.
  std::vector<std::pair<int, std::string>> names;
  const std::string& h = s.columns[1];
  const auto lb = h.find('['), rb = h.rfind(']');
  if (lb != std::string::npos && rb != std::string::npos) {
    std::istringstream list(h.substr(lb + 1, rb - lb - 1));
    for (std::string item; std::getline(list, item, ',');) {
      std::istringstream is(item);
      int code;
      std::string name, word;
      if (!(is >> code)) continue;
      while (is >> word) name += (name.empty() ? "" : " ") + word;
      names.push_back({code, name});
    }
  }
  for (size_t r = 0; r < s.rows(); ++r) {
    const int code = static_cast<int>(s.at(r, 1));
    for (const auto& [c, n] : names)
      if (c == code) out.push_back({n, s.at(r, 0), r});
  }
  return out;
}

double event_value(const std::string& h5, const std::string& name, const std::string& column) {
  const auto events = run_events(h5);
  const auto e = std::find_if(events.begin(), events.end(), [&](const RunEvent& x) { return x.name == name; });
  if (e == events.end()) return NAN;
  dem::H5Reader f(h5);
  const dem::SeriesData s = f.series("events");
  for (size_t k = 2; k < s.columns.size(); ++k)
    if (s.columns[k] == column || s.columns[k].substr(0, s.columns[k].find(" [")) == column) return s.at(e->row, static_cast<int>(k));
  return NAN;
}

double first_event(const std::vector<RunEvent>& events, const std::string& name) {
  for (const auto& e : events)
    if (e.name == name) return e.t;
  return NAN;
}

namespace {
template <class F>
void over(const Series& s, double from, double to, F&& f) {
  for (size_t k = 0; k < s.t.size(); ++k)
    if ((std::isnan(from) || s.t[k] >= from) && (std::isnan(to) || s.t[k] <= to)) f(s.v[k]);
}
}  // namespace

double series_max(const Series& s, double from, double to) {
  double m = -INFINITY;
  over(s, from, to, [&](double v) { m = std::max(m, v); });
  return std::isfinite(m) ? m : NAN;
}
double series_min(const Series& s, double from, double to) {
  double m = INFINITY;
  over(s, from, to, [&](double v) { m = std::min(m, v); });
  return std::isfinite(m) ? m : NAN;
}
double series_mean(const Series& s, double from, double to) {
  double sum = 0;
  int n = 0;
  over(s, from, to, [&](double v) { sum += v, ++n; });
  return n ? sum / n : NAN;
}

double value_at(const Series& s, double t) {
  if (s.t.empty()) return NAN;
  if (t <= s.t.front()) return s.v.front();
  for (size_t k = 1; k < s.t.size(); ++k)
    if (s.t[k] >= t) {
      const double w = s.t[k] > s.t[k - 1] ? (t - s.t[k - 1]) / (s.t[k] - s.t[k - 1]) : 1.0;
      return (1 - w) * s.v[k - 1] + w * s.v[k];
    }
  return s.v.back();
}

double crossing_time(const Series& s, double level) {
  if (s.t.empty()) return NAN;
  const bool up = s.v.front() < level;
  for (size_t k = 1; k < s.t.size(); ++k)
    if (up ? s.v[k] >= level : s.v[k] <= level) {
      const double dv = s.v[k] - s.v[k - 1];
      const double w = dv != 0 ? (level - s.v[k - 1]) / dv : 1.0;
      return s.t[k - 1] + std::clamp(w, 0.0, 1.0) * (s.t[k] - s.t[k - 1]);
    }
  return NAN;
}

double time_of_max(const Series& s) {
  if (s.t.empty()) return NAN;
  return s.t[std::max_element(s.v.begin(), s.v.end()) - s.v.begin()];
}
double time_of_min(const Series& s) {
  if (s.t.empty()) return NAN;
  return s.t[std::min_element(s.v.begin(), s.v.end()) - s.v.begin()];
}

double onset(const Series& s) {
  double m = 0;
  for (double x : s.v) m = std::max(m, std::fabs(x));
  for (size_t k = 0; k < s.v.size(); ++k)
    if (std::fabs(s.v[k]) > 0.2 * m) return s.t[k];
  return s.t.empty() ? 0 : s.t.front();
}

}  // namespace dibble::experiments
