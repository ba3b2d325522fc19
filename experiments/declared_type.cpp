#include "declared_type.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "coupling.h"
#include "run_reader.h"
#include "scenario.h"
#include "sensors.h"
#include "toml_check.h"

namespace dibble::experiments {
namespace {

const std::vector<std::string> kReductions{"max", "min", "mean", "value_at", "crossing_time", "time_of_max", "time_of_min"};
bool time_valued(const std::string& r) { return r == "crossing_time" || r == "time_of_max" || r == "time_of_min"; }

std::string fmt(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

// An event table ({ max = "force" }, ...); nullopt (and an error) when it is none of the kinds.
std::optional<EventSpec> parse_event(const toml::node* n, const std::string& key, const std::string& file, const std::string& w,
                                     std::vector<std::string>& e) {
  if (!n) return std::nullopt;
  EventSpec ev;
  ev.where = at(file, *n);
  if (const auto t = n->value<double>()) {  // a bare number: a time
    ev.value = *t;
    return ev;
  }
  const toml::table* t = n->as_table();
  if (!t) {
    e.push_back(ev.where + ": '" + key + "' must be an event: { time = T }, { fraction = F }, { max = \"CHANNEL\" }, "
                "{ min = \"CHANNEL\" }, { crossing = \"CHANNEL\", level = L } or { event = \"NAME\" }");
    return std::nullopt;
  }
  check_keys(*t, {"time", "fraction", "max", "min", "crossing", "level", "event", "source"}, "an event (" + key + ")", file, e);
  using K = EventSpec::Kind;
  int kinds = 0;
  if (auto v = (*t)["time"].value<double>()) ev.kind = K::Time, ev.value = *v, ++kinds;
  if (auto v = (*t)["fraction"].value<double>()) {
    ev.kind = K::Fraction, ev.value = *v, ++kinds;
    if (!(*v >= 0 && *v <= 1)) e.push_back(ev.where + ": " + key + ".fraction = " + fmt(*v) + " must lie in [0, 1]");
  }
  if (auto v = (*t)["max"].value<std::string>()) ev.kind = K::Max, ev.channel = *v, ++kinds;
  if (auto v = (*t)["min"].value<std::string>()) ev.kind = K::Min, ev.channel = *v, ++kinds;
  if (auto v = (*t)["crossing"].value<std::string>()) {
    ev.kind = K::Crossing, ev.channel = *v, ++kinds;
    if (auto l = (*t)["level"].value<double>()) ev.value = *l;
    else e.push_back(ev.where + ": " + key + ": a crossing needs a numeric level");
  }
  if (auto v = (*t)["event"].value<std::string>()) ev.kind = K::RunEvent, ev.event = *v, ++kinds;
  if (kinds != 1)
    e.push_back(ev.where + ": '" + key + "' must name exactly one of time, fraction, max, min, crossing, event (it names " +
                std::to_string(kinds) + ")");
  const std::string src = value_of<std::string>(*t, "source", "measured", file, key, e);
  if (src != "measured" && src != "model") e.push_back(ev.where + ": " + key + ".source = \"" + src + "\": measured or model");
  ev.model = src == "model";
  return ev;
}

// The unit in a sensor column's name, "fz_mean [N]" -> "N"; "" when it has none.
std::string unit_of(const std::string& column) {
  const auto lb = column.find(" ["), rb = column.rfind(']');
  return lb == std::string::npos || rb == std::string::npos ? "" : column.substr(lb + 2, rb - lb - 2);
}

// file:line of key `key` of table t (the table's own line when it is missing).
std::string key_at(const std::string& file, const toml::table& t, const char* key) {
  const toml::node* n = t.get(key);
  return at(file, n ? *n : static_cast<const toml::node&>(t));
}

bool is_channel_event(const EventSpec& ev) {
  using K = EventSpec::Kind;
  return ev.kind == K::Max || ev.kind == K::Min || ev.kind == K::Crossing;
}

}  // namespace

std::string EventSpec::text() const {
  switch (kind) {
    case Kind::Time: return "{ time = " + fmt(value) + " }";
    case Kind::Fraction: return "{ fraction = " + fmt(value) + " }";
    case Kind::Max: return "{ max = \"" + channel + "\" }";
    case Kind::Min: return "{ min = \"" + channel + "\" }";
    case Kind::Crossing: return "{ crossing = \"" + channel + "\", level = " + fmt(value) + " }";
    case Kind::RunEvent: return "{ event = \"" + event + "\" }";
  }
  return "";
}

std::vector<std::shared_ptr<DeclaredType>> parse_declared_types(const toml::array& a, const std::string& file,
                                                                std::vector<std::string>& e) {
  std::vector<std::shared_ptr<DeclaredType>> out;
  std::set<std::string> names;
  for (const auto& node : a) {
    const toml::table* t = node.as_table();
    if (!t) continue;
    auto d = std::make_shared<DeclaredType>();
    d->where = at(file, *t);
    check_keys(*t, {"name", "doc", "scenario", "bed", "series", "scalars", "phases"}, "[[experiment_types]]", file, e);
    const std::string what = "experiment_types";
    d->info_.name = value_of<std::string>(*t, "name", "", file, what, e);
    d->info_.doc = value_of<std::string>(*t, "doc", "declared in " + file, file, what, e);
    d->info_.default_scenario = value_of<std::string>(*t, "scenario", "", file, what, e);
    d->info_.has_bed = value_of<bool>(*t, "bed", false, file, what, e);
    if (d->info_.name.empty()) e.push_back(d->where + ": experiment_types.name is required");
    else if (experiment_types().contains(d->info_.name))
      e.push_back(d->where + ": experiment type '" + d->info_.name + "' is built in (known: " + joined_names(experiment_types().names()) +
                  "); give the declared one another name");
    else if (!names.insert(d->info_.name).second) e.push_back(d->where + ": experiment type '" + d->info_.name + "' is declared twice");
    if (d->info_.default_scenario.empty()) e.push_back(d->where + ": experiment type '" + d->info_.name + "' needs a scenario");
    else if (d->info_.default_scenario.rfind("builtin:", 0) != 0 && std::filesystem::path(d->info_.default_scenario).is_relative())
      d->info_.default_scenario = (std::filesystem::path(file).parent_path() / d->info_.default_scenario).lexically_normal().string();
    std::set<std::string> channels;
    auto channel_head = [&](const toml::table& m, ChannelSpec& c, std::string& w, const std::string& section) {
      w = at(file, m);
      c.name = value_of<std::string>(m, "channel", "", file, section, e);
      c.unit = value_of<std::string>(m, "unit", "", file, section, e);
      c.doc = value_of<std::string>(m, "doc", "", file, section, e);
      if (c.name.empty()) e.push_back(w + ": a channel needs a name (channel = \"...\")");
      else if (!channels.insert(c.name).second) e.push_back(w + ": channel '" + c.name + "' is declared twice");
      if (c.unit.empty()) e.push_back(w + ": channel '" + c.name + "' needs a unit (SI, as its sensor column's)");
    };
    if (const toml::array* se = (*t)["series"].as_array())
      for (const auto& n : *se)
        if (const toml::table* m = n.as_table()) {
          check_keys(*m, {"channel", "unit", "doc", "sensor", "column", "scale"}, "[[experiment_types.series]]", file, e);
          DeclaredSeries s;
          s.spec.series = true;
          const std::string sec = "experiment_types.series";
          channel_head(*m, s.spec, s.where, sec);
          s.sensor = value_of<std::string>(*m, "sensor", "", file, sec, e);
          s.column = value_of<std::string>(*m, "column", "", file, sec, e);
          s.scale = value_of<double>(*m, "scale", 1.0, file, sec, e);
          s.where_sensor = key_at(file, *m, "sensor"), s.where_column = key_at(file, *m, "column"), s.where_unit = key_at(file, *m, "unit");
          if (s.sensor.empty() || s.column.empty())
            e.push_back(s.where + ": series channel '" + s.spec.name + "' needs sensor = \"NAME\" and column = \"COLUMN\"");
          if (!(std::isfinite(s.scale) && s.scale != 0)) e.push_back(s.where + ": scale must be a finite number other than 0");
          d->series_.push_back(s);
        }
    if (const toml::array* sc = (*t)["scalars"].as_array())
      for (const auto& n : *sc)
        if (const toml::table* m = n.as_table()) {
          check_keys(*m, {"channel", "unit", "doc", "of", "reduce", "from", "to", "at", "level"}, "[[experiment_types.scalars]]", file, e);
          DeclaredScalar s;
          const std::string sec = "experiment_types.scalars";
          channel_head(*m, s.spec, s.where, sec);
          s.of = value_of<std::string>(*m, "of", "", file, sec, e);
          s.reduce = value_of<std::string>(*m, "reduce", "", file, sec, e);
          s.from = parse_event((*m)["from"].node(), "from", file, s.where, e);
          s.to = parse_event((*m)["to"].node(), "to", file, s.where, e);
          s.at = parse_event((*m)["at"].node(), "at", file, s.where, e);
          if (std::find(kReductions.begin(), kReductions.end(), s.reduce) == kReductions.end())
            e.push_back(s.where + ": reduce = \"" + s.reduce + "\" is not one of " + joined_names(kReductions) +
                        (nearest_name(s.reduce, kReductions).empty() ? "" : " (did you mean '" + nearest_name(s.reduce, kReductions) + "'?)"));
          if (s.reduce == "value_at" && !s.at) e.push_back(s.where + ": reduce = \"value_at\" needs at = EVENT");
          if (s.reduce == "crossing_time") {
            if (auto l = (*m)["level"].value<double>()) s.level = *l;
            else e.push_back(s.where + ": reduce = \"crossing_time\" needs a numeric level");
          }
          if (time_valued(s.reduce) && s.spec.unit != "s")
            e.push_back(s.where + ": channel '" + s.spec.name + "' (" + s.reduce + ") is a time: its unit is \"s\", not \"" + s.spec.unit + "\"");
          d->scalars_.push_back(s);
        }
    // Scalars reduce declared series, in their unit.
    for (const auto& s : d->scalars_) {
      const DeclaredSeries* of = d->series_decl(s.of);
      std::vector<std::string> sn;
      for (const auto& x : d->series_) sn.push_back(x.spec.name);
      if (!of) e.push_back(s.where + ": of = \"" + s.of + "\" is not a series channel of type '" + d->info_.name + "' (its series: " +
                           joined_names(sn) + ")");
      else if (!time_valued(s.reduce) && s.spec.unit != of->spec.unit)
        e.push_back(s.where + ": channel '" + s.spec.name + "' has unit \"" + s.spec.unit + "\"; its series '" + s.of + "' is in \"" +
                    of->spec.unit + "\"");
    }
    if (const toml::array* ph = (*t)["phases"].as_array()) {
      std::set<std::string> pn;
      for (size_t k = 0; k < ph->size(); ++k)
        if (const toml::table* m = ph->get(k)->as_table()) {
          check_keys(*m, {"name", "until"}, "[[experiment_types.phases]]", file, e);
          DeclaredPhase p;
          p.where = at(file, *m);
          p.name = value_of<std::string>(*m, "name", "", file, "experiment_types.phases", e);
          p.until = parse_event((*m)["until"].node(), "until", file, p.where, e);
          if (p.name.empty()) e.push_back(p.where + ": a phase needs a name");
          else if (!pn.insert(p.name).second) e.push_back(p.where + ": phase '" + p.name + "' is declared twice");
          if (!p.until && k + 1 < ph->size()) e.push_back(p.where + ": phase '" + p.name + "' needs until = EVENT (only the last runs to the end)");
          d->phases_.push_back(p);
        }
    }
    // Channel events name series channels of the type.
    auto check_event_channel = [&](const std::optional<EventSpec>& ev) {
      if (ev && is_channel_event(*ev) && !d->series_decl(ev->channel))
        e.push_back(ev->where + ": event " + ev->text() + " names no series channel of type '" + d->info_.name + "'");
    };
    for (const auto& p : d->phases_) check_event_channel(p.until);
    for (const auto& s : d->scalars_) check_event_channel(s.from), check_event_channel(s.to), check_event_channel(s.at);
    for (const auto& s : d->series_) d->info_.channels.push_back(s.spec);
    for (const auto& s : d->scalars_) d->info_.channels.push_back(s.spec);
    if (d->info_.channels.empty()) e.push_back(d->where + ": experiment type '" + d->info_.name + "' declares no channel");
    out.push_back(d);
  }
  return out;
}

const DeclaredSeries* DeclaredType::series_decl(const std::string& channel) const {
  for (const auto& s : series_)
    if (s.spec.name == channel) return &s;
  return nullptr;
}

void DeclaredType::validate(const Experiment& x, const std::string& file, std::vector<std::string>& e) const {
  const std::string who = "experiment '" + x.name + "' (type " + info_.name + ", scenario " + x.scenario + ")";
  app::Scenario sc;
  try {
    sc = app::load_scenario(x.scenario, x.conditions);
  } catch (const std::exception& err) {
    e.push_back(file + ": " + who + ": its scenario does not load:\n" + err.what());
    return;
  }
  std::vector<std::string> sensors;
  for (const auto& s : sc.sensors) sensors.push_back(s.name);
  if (sc.coupling) sensors.push_back("mechanism");
  for (const auto& s : series_) {
    if (s.sensor == "mechanism" && sc.coupling) continue;  // its columns are the mechanism's (checked when read)
    const auto it = std::find_if(sc.sensors.begin(), sc.sensors.end(), [&](auto& z) { return z.name == s.sensor; });
    if (it == sc.sensors.end()) {
      e.push_back(s.where_sensor + ": channel '" + s.spec.name + "': " + who + " has no " +
                  named_among("sensor", s.sensor, sensors));
      continue;
    }
    const auto cols = dem::make_sensor(*it)->columns();
    std::vector<std::string> bare;
    for (const auto& c : cols) bare.push_back(c.substr(0, c.find(" [")));
    const auto col = std::find(bare.begin(), bare.end(), s.column.substr(0, s.column.find(" [")));
    if (col == bare.end()) {
      e.push_back(s.where_column + ": channel '" + s.spec.name + "': sensor '" + s.sensor + "' (" + it->type + ") has no " +
                  named_among("column", s.column, bare));
      continue;
    }
    const std::string u = unit_of(cols[col - bare.begin()]);
    if (!u.empty() && u != s.spec.unit)
      e.push_back(s.where_unit + ": channel '" + s.spec.name + "' has unit \"" + s.spec.unit + "\"; sensor '" + s.sensor + "' column '" +
                  *col + "' is in \"" + u + "\"");
  }
  // Run events need a coupled run; the measured events must happen in the measured data, in order.
  auto check_run_event = [&](const std::optional<EventSpec>& ev) {
    if (!ev || ev->kind != EventSpec::Kind::RunEvent) return;
    const auto& kinds = coupling::event_kinds();
    if (!sc.coupling) e.push_back(ev->where + ": event \"" + ev->event + "\": " + who + " is not a coupled run: it records no events");
    else if (std::find(kinds.begin(), kinds.end(), ev->event) == kinds.end())
      e.push_back(ev->where + ": " + unknown_name_message("run event", ev->event, kinds));
  };
  for (const auto& s : scalars_) check_run_event(s.from), check_run_event(s.to), check_run_event(s.at);
  for (const auto& p : phases_) check_run_event(p.until);
  if (x.series.empty()) return;  // scalars only: phases do not apply
  // The phases' measured events must happen within the measured data, and in order: a channel
  // event within its channel's series, a time within the span of all of them.
  double lo = INFINITY, hi = -INFINITY, prev = -INFINITY;
  for (const auto& m : x.series) lo = std::min(lo, m.t.front()), hi = std::max(hi, m.t.back());
  for (const auto& p : phases_) {
    if (!p.until || p.until->kind == EventSpec::Kind::RunEvent || p.until->model) continue;
    const EventSpec& ev = *p.until;
    double from = lo, to = hi;
    std::string where = "measured data";
    if (is_channel_event(ev)) {
      const auto m = std::find_if(x.series.begin(), x.series.end(), [&](auto& z) { return z.channel == ev.channel; });
      if (m == x.series.end()) {
        e.push_back(ev.where + ": phase '" + p.name + "' ends at " + ev.text() + ", but " + who + " measures no series '" + ev.channel +
                    "' (measure it, or add source = \"model\")");
        continue;
      }
      from = m->t.front(), to = m->t.back(), where = "measured '" + m->channel + "'";
    }
    const double t = resolve(ev, &x.series, x, "", lo, hi);
    if (std::isnan(t) || t < from || t > to + 1e-9) {
      e.push_back(ev.where + ": phase '" + p.name + "' ends at " + ev.text() + ", which never happens in the " + where + " of " + who +
                  " (t = " + fmt(from) + " ... " + fmt(to) + " s)");
      continue;
    }
    if (t < prev)
      e.push_back(ev.where + ": phase '" + p.name + "' ends at t = " + fmt(t) + " s, before the phase ahead of it ends (" + fmt(prev) + " s)");
    prev = t;
  }
}

double DeclaredType::resolve(const EventSpec& ev, const std::vector<MeasuredSeries>* measured, const Experiment& x,
                             const std::string& dir, double lo, double hi) const {
  using K = EventSpec::Kind;
  switch (ev.kind) {
    case K::Time: return ev.value;
    case K::Fraction: return lo + ev.value * (hi - lo);
    case K::RunEvent: return dir.empty() ? NAN : first_event(run_events(dir + "/results.h5"), ev.event);
    default: break;
  }
  Series s;
  const MeasuredSeries* m = nullptr;
  if (measured && !ev.model)
    for (const auto& z : *measured)
      if (z.channel == ev.channel) m = &z;
  if (m) s = {m->t, m->values};
  else if (!dir.empty()) s = model_series(x, ev.channel, dir);
  else return NAN;
  if (ev.kind == K::Max) return time_of_max(s) + 1e-9;  // the peak sample belongs to the phase it ends
  if (ev.kind == K::Min) return time_of_min(s) + 1e-9;
  return crossing_time(s, ev.value);
}

Series DeclaredType::model_series(const Experiment& e, const std::string& channel, const std::string& dir) const {
  const DeclaredSeries* s = series_decl(channel);
  if (!s) return ExperimentType::model_series(e, channel, dir);
  return sensor_column(dir + "/results.h5", s->sensor, s->column, s->scale);
}

double DeclaredType::model_scalar(const Experiment& e, const std::string& channel, const std::string& dir) const {
  const auto it = std::find_if(scalars_.begin(), scalars_.end(), [&](auto& z) { return z.spec.name == channel; });
  if (it == scalars_.end()) throw std::runtime_error("experiment '" + e.name + "': type '" + info_.name + "' has no scalar '" + channel + "'");
  const Series s = model_series(e, it->of, dir);
  if (s.t.empty()) return NAN;
  const double lo = s.t.front(), hi = s.t.back();
  // Windows are found on the model's series (no measured series given).
  auto bound = [&](const std::optional<EventSpec>& ev) { return ev ? resolve(*ev, nullptr, e, dir, lo, hi) : NAN; };
  const double from = bound(it->from), to = bound(it->to);
  Series w;  // the window
  for (size_t k = 0; k < s.t.size(); ++k)
    if ((std::isnan(from) || s.t[k] >= from) && (std::isnan(to) || s.t[k] <= to)) w.t.push_back(s.t[k]), w.v.push_back(s.v[k]);
  const std::string& r = it->reduce;
  if (r == "max") return series_max(w);
  if (r == "min") return series_min(w);
  if (r == "mean") return series_mean(w);
  if (r == "value_at") return value_at(s, bound(it->at));
  if (r == "crossing_time") return crossing_time(w, it->level);
  if (r == "time_of_max") return time_of_max(w);
  return time_of_min(w);
}

std::vector<Phase> DeclaredType::phases(const Experiment& e, const MeasuredSeries& m, const std::string& dir) const {
  if (phases_.empty()) return whole_span(m);
  const double lo = m.t.front(), hi = m.t.back() + 1e-9;
  std::vector<Phase> p;
  double from = lo;
  for (size_t k = 0; k < phases_.size(); ++k) {  // an event that did not happen merges its phase into the next
    const double to = k + 1 == phases_.size() || !phases_[k].until ? hi : resolve(*phases_[k].until, &e.series, e, dir, lo, m.t.back());
    if (std::isnan(to) || to <= from) continue;
    p.push_back({phases_[k].name, from, std::min(to, hi)});
    from = std::min(to, hi);
    if (from >= hi) break;
  }
  if (p.empty()) p.push_back({"all", lo, hi});
  return p;
}

}  // namespace dibble::experiments
