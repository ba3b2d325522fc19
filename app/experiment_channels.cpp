#include "experiment_channels.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "csv.h"
#include "h5_reader.h"
#include "misfit.h"
#include "planting_metrics.h"

namespace dibble::app {
namespace {

struct Series {
  std::vector<double> t, v;
};

// The first body_load sensor's column `col` (e.g. "fz_mean"), times `sign`.
Series body_load(const std::string& path, const std::string& col, double sign) {
  dem::H5Reader f(path);
  for (const auto& name : f.series_names()) {
    const dem::SeriesData s = f.series(name);
    const int c = s.column(col);
    if (c < 0) continue;
    Series out;
    for (size_t r = 0; r < s.rows(); ++r) out.t.push_back(s.at(r, 0)), out.v.push_back(sign * s.at(r, c));
    return out;
  }
  throw std::runtime_error(path + ": no body_load sensor series with a '" + col + "' column");
}

Series mechanism_column(const std::string& path, const std::string& col) {
  dem::H5Reader f(path);
  const dem::SeriesData s = f.series("mechanism");
  const int c = s.column(col);
  if (c < 0) throw std::runtime_error(path + ": /series/mechanism has no column '" + col + "'");
  Series out;
  for (size_t r = 0; r < s.rows(); ++r) out.t.push_back(s.at(r, 0)), out.v.push_back(s.at(r, c));
  return out;
}

Series mass_flow(const std::string& path) {
  dem::H5Reader f(path);
  for (const auto& name : f.series_names()) {
    const dem::SeriesData s = f.series(name);
    const int c = s.column("flow");
    if (c < 0 || s.column("cumulative") < 0) continue;
    Series out;
    for (size_t r = 0; r < s.rows(); ++r) out.t.push_back(s.at(r, 0)), out.v.push_back(s.at(r, c));
    return out;
  }
  throw std::runtime_error(path + ": no mass-flow plane sensor series");
}

// The time the series first exceeds 20 % of its largest magnitude: where the tool meets the soil.
double onset(const std::vector<double>& t, const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  for (size_t k = 0; k < v.size(); ++k)
    if (std::fabs(v[k]) > 0.2 * m) return t[k];
  return t.empty() ? 0 : t.front();
}

std::vector<Phase> phases_of(const Experiment& e, const MeasuredSeries& m, const std::string& results) {
  const double lo = m.t.front(), hi = m.t.back() + 1e-9;
  if (e.type == "penetration") {
    const size_t k = std::max_element(m.values.begin(), m.values.end()) - m.values.begin();
    return {{"loading", lo, m.t[k] + 1e-9}, {"withdrawal", m.t[k] + 1e-9, hi}};
  }
  if (e.type == "blade") {  // the first quarter of the measured span: the blade and the soil ahead of it get going
    const double t1 = lo + 0.25 * (m.t.back() - lo);
    return {{"start-up", lo, t1}, {"steady", t1, hi}};
  }
  if (e.type == "planting") {
    double ev[5] = {NAN, NAN, NAN, NAN, NAN};  // 1 lowest, 2 max opening, 3 entry, 4 exit
    dem::H5Reader f(results);
    if (f.has("series/events")) {
      const dem::SeriesData s = f.series("events");
      for (size_t r = 0; r < s.rows(); ++r) {
        const int code = static_cast<int>(s.at(r, 1));
        if (code >= 1 && code <= 4 && std::isnan(ev[code])) ev[code] = s.at(r, 0);
      }
    }
    std::vector<Phase> p;
    const double cut[] = {lo, ev[3], ev[1], ev[2], ev[4], hi};
    const char* names[] = {"before entry", "entry to lowest point", "lowest point to max opening", "max opening to exit", "after exit"};
    double from = lo;
    for (int k = 0; k < 5; ++k) {
      const double to = k == 4 ? hi : cut[k + 1];
      if (std::isnan(to) || to <= from) continue;
      p.push_back({names[k], from, to});
      from = to;
    }
    if (p.empty()) p.push_back({"all", lo, hi});
    return p;
  }
  return {{"all", lo, hi}};
}

Series model_series(const Experiment& e, const std::string& channel, const std::string& results) {
  if (e.type == "penetration" && channel == "force") return body_load(results, "fz_mean", 1.0);
  if (e.type == "blade" && channel == "draft") return body_load(results, "fx_mean", -1.0);
  if (e.type == "planting" && channel == "drive_torque") return mechanism_column(results, "drive torque");
  if (e.type == "planting" && channel == "draft") return mechanism_column(results, "draft force");
  if (e.type == "planting" && channel == "mass_flow") return mass_flow(results);
  throw std::runtime_error("experiment '" + e.name + "': no model series for channel '" + channel + "'");
}

double csv_value(const std::string& path, int column, bool mean_over_rows) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot read it (did the test run?)");
  std::string line;
  std::getline(f, line);
  double sum = 0;
  int n = 0;
  for (int row = 2; std::getline(f, line); ++row) {
    const auto cells = split_csv(line);
    if (static_cast<int>(cells.size()) <= column) continue;
    const double v = parse_number(cells[column], path + ":" + std::to_string(row));
    if (std::isfinite(v)) sum += v, ++n;
    if (!mean_over_rows) break;
  }
  if (!n) throw std::runtime_error(path + ": no value in column " + std::to_string(column + 1));
  return sum / n;
}

double model_scalar(const Experiment& e, const std::string& channel, const std::string& dir) {
  const std::string results = dir + "/results.h5";
  if (e.type == "repose" && channel == "repose_angle") return csv_value(dir + "/repose.csv", 2, true);
  if (e.type == "shear" && channel == "cohesion") return csv_value(dir + "/coulomb.csv", 0, false);
  if (e.type == "shear" && channel == "friction_angle") return csv_value(dir + "/coulomb.csv", 1, false);
  if (e.type == "penetration" && channel == "peak_force") {
    const Series s = body_load(results, "fz_mean", 1.0);
    return *std::max_element(s.v.begin(), s.v.end());
  }
  if (e.type == "blade" && channel == "mean_draft") {
    const Series s = body_load(results, "fx_mean", -1.0);
    const double t0 = onset(s.t, s.v), t1 = t0 + 0.25 * (s.t.back() - t0);  // after the draft rises
    double sum = 0;
    int n = 0;
    for (size_t k = 0; k < s.t.size(); ++k)
      if (s.t[k] >= t1) sum += s.v[k], ++n;
    return n ? sum / n : NAN;
  }
  if (e.type == "planting")
    for (const auto& m : planting_metrics(results))
      if (m.name == channel) return m.value;
  throw std::runtime_error("experiment '" + e.name + "': no model value for channel '" + channel + "'");
}

}  // namespace

void check_channels(const Experiment& e, const std::string& file) {
  for (const auto& c : e.scalars)
    if (e.type == "shear" && c.channel == "peak_shear_stress")
      throw std::invalid_argument(file + ": experiment '" + e.name + "': channel peak_shear_stress is not compared yet "
                                  "(compare the shear test by cohesion and friction_angle)");
}

bool has_bed(const std::string& type) { return type == "penetration" || type == "blade" || type == "planting"; }

std::vector<ChannelResult> read_channels(const Experiment& e, const std::string& dir) {
  std::vector<ChannelResult> out;
  for (const auto& s : e.scalars) {
    ChannelResult c{e.name, s.channel, s.unit, false, {0.0}, {s.value}, {s.uncertainty}, {model_scalar(e, s.channel, dir)}, {}};
    c.phases = {{"all", -INFINITY, INFINITY}};
    out.push_back(c);
  }
  for (const auto& s : e.series) {
    const Series m = model_series(e, s.channel, dir + "/results.h5");
    ChannelResult c{e.name, s.channel, s.unit, true, s.t, s.values, std::vector<double>(s.t.size(), s.uncertainty),
                    calibration::resample(m.t, m.v, s.t), phases_of(e, s, dir + "/results.h5")};
    out.push_back(c);
  }
  return out;
}

}  // namespace dibble::app
