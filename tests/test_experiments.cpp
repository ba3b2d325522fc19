// Experiment types as plug-ins: the generic registry, the readers of finished runs, and a type
// declared in TOML read on a results file whose series are known functions (no DEM).
#include <gtest/gtest.h>

#include <cmath>

#include "cli_helpers.h"
#include "declared_type.h"
#include "experiment_type.h"
#include "h5_writer.h"
#include "registry.h"
#include "run_reader.h"

using namespace dibble;
using namespace dibble::experiments;

TEST(Registry, AddFindAtNamesAndTheOneUnknownMessage) {
  Registry<int> r("widget");
  r.add("plate", 1);
  r.add("cylinder", 2);
  r.add("box", 3);
  EXPECT_EQ(r.size(), 3u);
  EXPECT_EQ(r.names(), (std::vector<std::string>{"box", "cylinder", "plate"}));  // sorted
  EXPECT_EQ(r.at("cylinder"), 2);
  ASSERT_NE(r.find("box"), nullptr);
  EXPECT_EQ(*r.find("box"), 3);
  EXPECT_EQ(r.find("sphere"), nullptr);
  EXPECT_FALSE(r.contains("sphere"));
  EXPECT_THROW(r.add("plate", 4), std::logic_error);  // two files claiming one name
  EXPECT_THROW(r.add("", 4), std::logic_error);
  try {
    r.at("cylindre");
    FAIL() << "no throw";
  } catch (const UnknownName& e) {
    EXPECT_STREQ(e.what(), "unknown widget 'cylindre' (known: box, cylinder, plate) (did you mean 'cylinder'?)");
    EXPECT_EQ(e.suggestion(), "cylinder");
  }
  try {
    r.at("zzzzzzzzzz");
    FAIL() << "no throw";
  } catch (const UnknownName& e) {  // nothing near: no suggestion
    EXPECT_STREQ(e.what(), "unknown widget 'zzzzzzzzzz' (known: box, cylinder, plate)");
  }
  EXPECT_EQ(nearest_name("penetratoin", {"penetration", "planting"}), "penetration");
  EXPECT_EQ(nearest_name("x", {"penetration"}), "");
}

TEST(Registry, EveryBuiltInExperimentTypeRegistersItselfWithItsChannels) {
  EXPECT_EQ(experiment_types().names(), (std::vector<std::string>{"blade", "penetration", "planting", "repose", "shear"}));
  const ExperimentType& p = *experiment_types().at("penetration");
  EXPECT_EQ(p.default_scenario(), "builtin:penetration");
  EXPECT_TRUE(p.has_bed());
  EXPECT_FALSE(p.has_mechanism());
  ASSERT_NE(p.channel("force"), nullptr);
  EXPECT_TRUE(p.channel("force")->series);
  EXPECT_EQ(p.channel("force")->unit, "N");
  EXPECT_TRUE(experiment_types().at("planting")->has_mechanism());
  EXPECT_FALSE(experiment_types().at("repose")->has_bed());
  Experiment e;
  e.scenario = "x.toml";
  EXPECT_EQ(experiment_types().at("shear")->run_args(e), (std::vector<std::string>{"calibrate", "shear"}));
  EXPECT_EQ(experiment_types().at("blade")->run_args(e), (std::vector<std::string>{"run", "x.toml"}));
}

namespace {
// A results file with series "tool": f(t) = sin(pi t) on t = 0, 0.01, ... 1 (fz_mean [N]); and
// events 1 lowest point at 0.3, 3 entry at 0.2 (as a coupled run writes them).
std::string fake_results(const std::string& dir) {
  const std::string path = dir + "/results.h5";
  dem::H5Writer w(path, "", "", 1);
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k;
    w.append_row("tool", {"fz [N]", "fz_mean [N]"}, t, {0.0, std::sin(M_PI * t)});
  }
  w.append_rows("events", {"event [1 lowest point, 2 max opening, 3 entry, 4 exit]", "speed [m/s]"},
                {0.2, 3, 0.0, 0.3, 1, 0.0});
  w.close("");
  return path;
}

std::shared_ptr<DeclaredType> declare(const std::string& text, std::vector<std::string>& errors) {
  const toml::table t = toml::parse(std::string_view(text), std::string_view("decl.toml"));
  auto d = parse_declared_types(*t["experiment_types"].as_array(), "decl.toml", errors);
  return d.empty() ? nullptr : d.front();
}
}  // namespace

TEST(RunReader, ColumnsByNameEventsByNameAndReductionsAgainstAnalyticValues) {
  const std::string dir = fresh_dir("dibble_run_reader");
  const std::string h5 = fake_results(dir);
  const Series s = sensor_column(h5, "tool", "fz_mean", -2.0);
  ASSERT_EQ(s.t.size(), 101u);
  EXPECT_NEAR(s.v[50], -2.0, 1e-12);  // -2 sin(pi / 2)
  try {
    sensor_column(h5, "tol", "fz_mean");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no series of sensor 'tol' (the run wrote: events, tool)"), std::string::npos) << e.what();
  }
  try {
    sensor_column(h5, "tool", "fx_mean");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("has no column 'fx_mean' (its columns: fz [N], fz_mean [N])"), std::string::npos) << e.what();
  }
  const auto ev = run_events(h5);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].name, "entry");
  EXPECT_DOUBLE_EQ(first_event(ev, "lowest point"), 0.3);
  EXPECT_TRUE(std::isnan(first_event(ev, "exit")));
  const Series f = sensor_column(h5, "tool", "fz_mean");
  EXPECT_NEAR(series_max(f), 1.0, 1e-12);
  EXPECT_NEAR(time_of_max(f), 0.5, 1e-12);
  EXPECT_NEAR(series_mean(f), 100.0 / 101 * 2 / M_PI, 1e-4);  // 101 samples: 100/101 of the trapezoid rule's 2 / pi
  EXPECT_NEAR(series_min(f, 0.2, 0.8), std::sin(0.2 * M_PI), 1e-12);
  EXPECT_NEAR(value_at(f, 0.255), 0.5 * (std::sin(0.25 * M_PI) + std::sin(0.26 * M_PI)), 1e-12);
  EXPECT_NEAR(crossing_time(f, 0.5), 1.0 / 6, 2e-4);  // sin(pi t) = 1/2 at t = 1/6 (linear interpolation)
  EXPECT_TRUE(std::isnan(crossing_time(f, 2.0)));
}

TEST(DeclaredType, ScalarsAndPhasesOfADeclaredTypeFromARun) {
  const std::string dir = fresh_dir("dibble_declared_type");
  fake_results(dir);
  std::vector<std::string> errors;
  auto d = declare(R"([[experiment_types]]
name = "arch"
scenario = "builtin:penetration"
[[experiment_types.series]]
channel = "force"
unit = "N"
sensor = "tool"
column = "fz_mean"
scale = 3.0
[[experiment_types.scalars]]
channel = "peak"
unit = "N"
of = "force"
reduce = "max"
[[experiment_types.scalars]]
channel = "late_mean"
unit = "N"
of = "force"
reduce = "mean"
from = { time = 0.5 }
[[experiment_types.scalars]]
channel = "rise"
unit = "s"
of = "force"
reduce = "crossing_time"
level = 1.5
[[experiment_types.scalars]]
channel = "at_entry"
unit = "N"
of = "force"
reduce = "value_at"
at = { event = "entry" }
[[experiment_types.phases]]
name = "rising"
until = { max = "force" }
[[experiment_types.phases]]
name = "falling"
until = { event = "lowest point" }
[[experiment_types.phases]]
name = "tail"
)", errors);
  ASSERT_TRUE(errors.empty()) << errors.front();
  ASSERT_TRUE(d);
  EXPECT_EQ(d->channel_names(), (std::vector<std::string>{"force", "peak", "late_mean", "rise", "at_entry"}));
  Experiment e;
  e.name = "a";
  EXPECT_NEAR(d->model_scalar(e, "peak", dir), 3.0, 1e-12);
  double late = 0;
  for (int k = 50; k <= 100; ++k) late += 3 * std::sin(M_PI * 0.01 * k) / 51;
  EXPECT_NEAR(d->model_scalar(e, "late_mean", dir), late, 1e-12);
  EXPECT_NEAR(d->model_scalar(e, "rise", dir), 1.0 / 6, 2e-4);  // 3 sin(pi t) = 1.5
  EXPECT_NEAR(d->model_scalar(e, "at_entry", dir), 3 * std::sin(0.2 * M_PI), 1e-12);
  // Phases on a measured series peaking at 0.4 s: rising to the peak (its sample in it), then the
  // run event "lowest point" (0.3 s) comes before: it never closes a phase after 0.4 s, so falling
  // merges into tail.
  MeasuredSeries m{"force", "N", 0.1, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, {0, 1, 2, 5, 2, 1}};
  e.series = {m};
  const auto p = d->phases(e, m, dir);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].name, "rising");
  EXPECT_NEAR(p[0].to, 0.4 + 1e-9, 1e-15);
  EXPECT_EQ(p[1].name, "tail");
  EXPECT_NEAR(p[1].to, 0.6 + 1e-9, 1e-15);
}

TEST(DeclaredType, DeclarationMistakesNameFileLineAndWhatIsAllowed) {
  std::vector<std::string> e;
  declare(R"([[experiment_types]]
name = "penetration"
scenario = "x.toml"
[[experiment_types.series]]
channel = "force"
unit = "N"
sensor = "tool"
colum = "fz_mean"
scale = "minus one"
[[experiment_types.scalars]]
channel = "peak"
unit = "kN"
of = "force"
reduce = "maximum"
[[experiment_types.scalars]]
channel = "rise"
unit = "N"
of = "forse"
reduce = "time_of_max"
[[experiment_types.phases]]
name = "a"
[[experiment_types.phases]]
name = "b"
until = { max = "force", time = 0.3 }
)", e);
  std::string all;
  for (const auto& x : e) all += x + "\n";
  EXPECT_NE(all.find("decl.toml:1: experiment type 'penetration' is built in"), std::string::npos) << all;
  EXPECT_NE(all.find("decl.toml:8: unknown key 'colum' in [[experiment_types.series]] (did you mean 'column'?)"), std::string::npos) << all;
  EXPECT_NE(all.find("decl.toml:9: experiment_types.series.scale must be a number"), std::string::npos) << all;
  EXPECT_NE(all.find("decl.toml:10: reduce = \"maximum\" is not one of max, min, mean"), std::string::npos) << all;
  EXPECT_NE(all.find("decl.toml:10: channel 'peak' has unit \"kN\"; its series 'force' is in \"N\""), std::string::npos) << all;
  EXPECT_NE(all.find("decl.toml:15: channel 'rise' (time_of_max) is a time: its unit is \"s\""), std::string::npos) << all;
  EXPECT_NE(all.find("decl.toml:15: of = \"forse\" is not a series channel of type 'penetration' (its series: force)"), std::string::npos) << all;
  EXPECT_NE(all.find("decl.toml:20: phase 'a' needs until = EVENT"), std::string::npos) << all;
  EXPECT_NE(all.find("decl.toml:24: 'until' must name exactly one of time, fraction, max, min, crossing, event (it names 2)"),
            std::string::npos) << all;
}
