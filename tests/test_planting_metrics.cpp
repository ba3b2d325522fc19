// The planting run's metrics (experiments/planting_metrics.h) on a results file whose series are
// known functions, and the planting observer's soil speeds at an event (planting_observer.cpp) on
// particles placed at known distances from a cup's mesh: what the seed's planting results are
// compared with (its Figs. 7-9).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "cli_helpers.h"
#include "h5_writer.h"
#include "helpers.h"
#include "mesh_shapes.h"
#include "observer.h"
#include "planting_metrics.h"

using namespace dibble;
using namespace dibble::experiments;

namespace {

const char* kEvents = "event [1 lowest point, 2 max opening, 3 entry, 4 exit]";
const std::vector<std::string> kSpeedColumns{"max speed near tip [m/s]",     "mean speed [m/s]",
                                             "max speed touching cup [m/s]", "mean speed touching cup [m/s]",
                                             "particles touching cup [-]",   "max speed within one diameter of cup [m/s]"};

// A coupled run: the mechanism's drive columns, cup 0's events (entry 1.0 s, lowest point 1.5 s,
// max opening 2.0 s, exit 2.5 s) and a later cup's lowest point at 3.0 s, each with its speeds;
// the interface flow 0.1 t - 0.2 kg/s sampled every 0.125 s to 4 s. `speeds`: the events with
// the observer's six columns (false: an older run's two).
std::string planting_results(const std::string& dir, bool speeds) {
  const std::string path = dir + "/results.h5";
  dem::H5Writer w(path, "", "", 1);
  for (int k = 0; k <= 32; ++k) {
    const double t = 0.125 * k;
    w.append_row("mechanism", {"drive torque [N m]", "draft force [N]", "drive power [W]", "cup0_jaw_front hinge fx [N]",
                               "cup0_jaw_front hinge fy [N]", "cup0_jaw_front hinge fz [N]"},
                 t, {t, -0.5 * t, 1.0, 3.0, 0.0, 4.0});
    w.append_row("interface_flow", {"flow [kg/s]", "cumulative [kg]", "crossings [-]"}, t, {0.1 * t - 0.2, 0.05 * t * t - 0.2 * t, 0.0});
  }
  // Per event: code, then (speeds) near max, near mean, touching max, touching mean, count, layer max.
  const std::vector<std::pair<double, std::vector<double>>> rows{{1.0, {3, 0.9, 0.1, 0.2, 0.1, 4, 0.3}},
                                                                 {1.5, {1, 0.8, 0.2, 0.11, 0.05, 7, 0.4}},
                                                                 {2.0, {2, 0.7, 0.3, 0.27, 0.2, 9, 0.5}},
                                                                 {2.5, {4, 0.6, 0.1, 0.0, 0.0, 0, 0.1}},
                                                                 {3.0, {1, 5.0, 5.0, 5.0, 5.0, 5, 5.0}}};
  std::vector<std::string> cols{kEvents};
  if (speeds) cols.insert(cols.end(), kSpeedColumns.begin(), kSpeedColumns.end());
  std::vector<double> flat;
  for (const auto& [t, v] : rows) {
    flat.push_back(t);
    flat.insert(flat.end(), v.begin(), speeds ? v.end() : v.begin() + 1);
  }
  w.append_rows("events", cols, flat);
  w.close("");
  return path;
}

std::map<std::string, double> by_name(const std::vector<Metric>& m) {
  std::map<std::string, double> out;
  for (const auto& x : m) out[x.name] = x.value;
  return out;
}

}  // namespace

TEST(PlantingMetrics, SpeedsAtCupZerosFirstEventsAndTheFlowPhaseByPhase) {
  const auto m = by_name(planting_metrics(planting_results(fresh_dir("dibble_planting_metrics"), true)));
  // The first lowest point's speeds (1.5 s), not the later cup's (3.0 s); the largest opening's at 2.0 s.
  EXPECT_DOUBLE_EQ(m.at("interface_speed_lowest"), 0.11);
  EXPECT_DOUBLE_EQ(m.at("interface_speed_max_opening"), 0.27);
  EXPECT_DOUBLE_EQ(m.at("layer_speed_lowest"), 0.4);
  EXPECT_DOUBLE_EQ(m.at("layer_speed_max_opening"), 0.5);
  EXPECT_DOUBLE_EQ(m.at("tip_speed_lowest"), 0.8);
  EXPECT_DOUBLE_EQ(m.at("tip_speed_max_opening"), 0.7);
  EXPECT_DOUBLE_EQ(m.at("interface_mean_speed_lowest"), 0.05);
  EXPECT_DOUBLE_EQ(m.at("interface_mean_speed_max_opening"), 0.2);
  // A linear flow's sample mean over equally spaced samples is its value at the middle.
  auto flow = [](double t) { return 0.1 * t - 0.2; };
  EXPECT_NEAR(m.at("mass_flow_entry_lowest"), flow(1.25), 1e-12);
  EXPECT_NEAR(m.at("mass_flow_lowest_opening"), flow(1.75), 1e-12);
  EXPECT_NEAR(m.at("mass_flow_opening_exit"), flow(2.25), 1e-12);
  EXPECT_NEAR(m.at("mass_flow_final"), flow(0.5 * (3.25 + 4.0)), 1e-12);  // the second half of (exit 2.5, end 4.0)
  // The older metrics from the same file: cumulative 0.05 t^2 - 0.2 t from the exit to the end.
  EXPECT_NEAR(m.at("reflux_mass"), -((0.05 * 16 - 0.8) - (0.05 * 6.25 - 0.5)), 1e-12);
  EXPECT_DOUBLE_EQ(m.at("drive_torque_peak"), 4.0);
  EXPECT_DOUBLE_EQ(m.at("jaw_load_peak"), 5.0);  // |(3, 0, 4)|
}

TEST(PlantingMetrics, ARunWithoutTheSpeedColumnsGivesNaNNotAnotherColumn) {
  const auto m = by_name(planting_metrics(planting_results(fresh_dir("dibble_planting_metrics_old"), false)));
  for (const char* k : {"interface_speed_lowest", "layer_speed_max_opening", "tip_speed_lowest", "interface_mean_speed_lowest"})
    EXPECT_TRUE(std::isnan(m.at(k))) << k;
  EXPECT_NEAR(m.at("mass_flow_final"), 0.1 * 3.625 - 0.2, 1e-12);
}

// Cup 0 (a plate in z = 0, 40 mm square) and another cup's plate 0.5 m away; particles of 3 mm
// radius: one touching cup 0 (centre 0.9 r above it), one within a diameter of it (1.5 r), one 30 mm above
// (inside the tip's 60 mm sphere), one 100 mm above, and one touching the other cup.
TEST(PlantingObserver, SpeedsTouchingTheCupOneDiameterOffAndNearTheTip) {
  const auto soil = dibble::testing::material("soil", 2.84e6, 0.42, 1452);
  auto sys = dibble::testing::make_system(soil, dibble::testing::hm(), {{"restitution", 0.45}, {"friction", 0.5}}, 1e-5);
  namespace shapes = dem::shapes;
  sys->mesh_bodies().push_back(dem::MeshBody("cup0", shapes::plate(0.04, 0.04, 4, 4), 1, Vec3::Zero()));
  dem::TriMesh other = shapes::plate(0.04, 0.04, 4, 4);
  for (auto& v : other.vertices) v.x() += 0.5;
  sys->mesh_bodies().push_back(dem::MeshBody("cup1", other, 1, Vec3(0.5, 0, 0)));
  const double r = 0.003;
  const std::pair<Vec3, double> placed[] = {{Vec3(0.005, 0.002, 0.9 * r), 0.3},
                                            {Vec3(-0.01, 0.004, 1.5 * r), 0.5},
                                            {Vec3(0.0, 0.0, 0.03), 0.7},
                                            {Vec3(0.0, 0.0, 0.1), 0.9},
                                            {Vec3(0.5, 0.0, 0.5 * r), 2.0}};
  for (const auto& [x, speed] : placed) sys->particles().add(x, Vec3(0, speed, 0), r, 0, soil.density);
  auto obs = coupling::coupling_observers().at("planting")();
  const auto rec = obs->on_event(*sys, Vec3::Zero(), "lowest point");
  ASSERT_EQ(rec.values.size(), obs->event_columns().size());
  std::map<std::string, double> v;
  for (size_t k = 0; k < rec.values.size(); ++k) v[obs->event_columns()[k]] = rec.values[k];
  EXPECT_DOUBLE_EQ(v.at("max speed touching cup [m/s]"), 0.3);
  EXPECT_DOUBLE_EQ(v.at("particles touching cup [-]"), 1);
  EXPECT_DOUBLE_EQ(v.at("max speed within one diameter of cup [m/s]"), 0.5);
  EXPECT_DOUBLE_EQ(v.at("max speed near tip [m/s]"), 0.7);
  EXPECT_NEAR(v.at("mean speed [m/s]"), 0.5, 1e-12);  // (0.3 + 0.5 + 0.7) / 3
}

// The free surface before planting is one top per column (a particle diameter wide), so it is rough
// on that scale. Column A's top is 13 mm, its neighbour B's 7 mm (one particle each, r = 3 mm). The
// tip comes down in A (z 20 -> 11 mm: below A's top, the entry), moves on into B still going down
// (z 9 mm: above B's top, which the exit rule before 2026-12-24 took for the exit), goes down to
// -20 mm, then rises through B's top: the exit is the interval where it first stands above 7 mm
// while rising (z 8 mm, t = 8). Saved and loaded just before that, a fresh observer gives the same events.
TEST(PlantingObserver, TheExitIsWhereTheRisingTipPassesTheSurfaceNotAGrazeOnTheWayDown) {
  const auto soil = dibble::testing::material("soil", 2.84e6, 0.42, 1452);
  auto sys = dibble::testing::make_system(soil, dibble::testing::hm(), {{"restitution", 0.45}, {"friction", 0.5}}, 1e-5,
                                          Vec3::Zero(), dibble::testing::rigid(), 1, false, 0.05);
  const double r = 0.003, h = 2 * r;  // the observer's columns: one diameter, from the domain's corner at -0.05 m
  const double xa = -0.05 + 8.5 * h, xb = xa + h, y = -0.05 + 8.5 * h;
  sys->particles().add(Vec3(xa, y, 0.010), Vec3::Zero(), r, 0, soil.density);
  sys->particles().add(Vec3(xb, y, 0.004), Vec3::Zero(), r, 0, soil.density);
  const std::vector<Vec3> path{{xa, y, 0.020}, {xa, y, 0.011}, {xb, y, 0.009}, {xb, y, 0.000}, {xb, y, -0.020},
                               {xb, y, -0.010}, {xb, y, 0.000}, {xb, y, 0.006}, {xb, y, 0.008}, {xb, y, 0.012}};
  auto run = [&](coupling::CouplingObserver& obs, size_t from, size_t to) {
    std::vector<std::pair<std::string, double>> events;
    for (size_t k = from; k < to; ++k)
      for (const auto& e : obs.after_interval(*sys, path[k], double(k))) events.push_back(e);
    return events;
  };
  auto whole = coupling::coupling_observers().at("planting")();
  whole->on_start(*sys);
  const auto all = run(*whole, 0, path.size());
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0], (std::pair<std::string, double>{"entry", 1.0}));
  EXPECT_EQ(all[1], (std::pair<std::string, double>{"exit", 8.0}));

  auto first = coupling::coupling_observers().at("planting")();
  first->on_start(*sys);
  const auto before = run(*first, 0, 8);  // the next interval is the exit's: it needs the last height
  dem::StateArchive a;
  first->save(a, "coupling/");
  auto second = coupling::coupling_observers().at("planting")();
  second->load(a, "coupling/");
  auto after = run(*second, 8, path.size());
  after.insert(after.begin(), before.begin(), before.end());
  EXPECT_EQ(after, all);
}
