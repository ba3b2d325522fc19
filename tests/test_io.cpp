// Factories, sensors and the results file.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_helpers.h"
#include "scenario.h"

using namespace dibble;

namespace {
const char* kBox = R"([library]
materials = "builtin:seed"
[domain]
min = [-0.011, -0.011, -0.001]
max = [0.011, 0.011, 0.05]
[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
)";
}

TEST(Factories, FillReachesCountWithoutOverlap) {
  const std::string t = std::string(kBox) + R"([[factories]]
type = "fill"
material = "soil"
region_min = [-0.01, -0.01, 0.0]
region_max = [0.01, 0.01, 0.02]
radius_min = 0.0008
radius_max = 0.0012
packing_fraction = 0.3
seed = 3
)";
  auto sim = app::build_simulation(app::load_scenario_text(t, "fill"), 1);
  const auto& p = sim->system().particles();
  // 0.3 * 8e-6 m^3 / E[4/3 pi r^3], E[r^3] for r ~ U(0.8, 1.2) mm = (1.2^4 - 0.8^4)/(4 * 0.4) mm^3
  const double mean_v = M_PI * (std::pow(1.2e-3, 4) - std::pow(0.8e-3, 4)) / (3 * 0.4e-3);
  EXPECT_EQ(p.size(), static_cast<size_t>(0.3 * 8e-6 / mean_v));
  double rmin = 1, rmax = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    rmin = std::min(rmin, p.r[i]), rmax = std::max(rmax, p.r[i]);
    for (size_t j = i + 1; j < p.size(); ++j) ASSERT_GE((p.x[i] - p.x[j]).norm(), p.r[i] + p.r[j]);
    ASSERT_TRUE((p.x[i].array() - p.r[i] >= Vec3(-0.01, -0.01, 0).array() - 1e-15).all());
  }
  EXPECT_GE(rmin, 0.8e-3);
  EXPECT_LE(rmax, 1.2e-3);
  // Same seed, same packing.
  auto again = app::build_simulation(app::load_scenario_text(t, "fill"), 1);
  EXPECT_EQ(again->system().particles().x[17], p.x[17]);
}

// A lattice with a radius range draws its radii from its seed (factories.seed applies to lattices):
// the same seed gives the same radii, another seed others, every one within the range, on the
// lattice's points either way.
TEST(Factories, LatticeRadiiFollowTheirSeed) {
  auto lattice = [](int seed) {
    const std::string t = std::string(kBox) + R"([[factories]]
type = "lattice"
material = "soil"
region_min = [-0.01, -0.01, 0.001]
region_max = [0.01, 0.01, 0.02]
radius_min = 0.0008
radius_max = 0.0012
spacing = 0.0025
seed = )" + std::to_string(seed) + "\n";
    auto sim = app::build_simulation(app::load_scenario_text(t, "lattice"), 1);
    std::vector<double> r;
    const auto& p = sim->system().particles();
    for (size_t i = 0; i < p.size(); ++i) {
      r.push_back(p.r[i]);
      EXPECT_NEAR(std::remainder(p.x[i].x(), 0.0025), 0.0, 1e-12);
    }
    return r;
  };
  const auto a = lattice(5), b = lattice(5), c = lattice(6);
  ASSERT_EQ(a.size(), 9u * 9u * 8u);  // x, y: -4..4 x 2.5 mm; z: 1..8 x 2.5 mm
  EXPECT_EQ(a, b);
  size_t differ = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    differ += a[i] != c[i];
    EXPECT_GE(a[i], 0.0008);
    EXPECT_LE(a[i], 0.0012);
  }
  EXPECT_GT(differ, a.size() / 2);
}

// A pour generates mass_rate x window; every particle crosses a plane below the pour region, so the
// plane's cumulative signed flow equals the poured mass, and falls through it read positive.
TEST(Sensors, PourMassAndPlaneMassFlow) {
  std::string t = std::string(kBox) + R"([run]
end_time = 0.25
progress_interval = 0.0
[time]
impact_speed = 1.5
[[factories]]
name = "pour"
type = "pour"
material = "soil"
region_min = [-0.01, -0.01, 0.03]
region_max = [0.01, 0.01, 0.045]
radius = 0.001
mass_rate = 0.02
start = 0.0
end = 0.1
interval = 0.01
[[sensors]]
name = "plane"
type = "mass_flow_plane"
point = [0.0, 0.0, 0.02]
normal = [0.0, 0.0, -1.0]
interval = 0.01
[[sensors]]
name = "speed"
type = "velocity_region"
region_min = [-0.05, -0.05, 0.0]
region_max = [0.05, 0.05, 0.05]
interval = 0.01
)";
  t.replace(t.find("min = [-0.011, -0.011, -0.001]"), 30, "min = [-0.05, -0.05, -0.001]");
  t.replace(t.find("max = [0.011, 0.011, 0.05]"), 26, "max = [0.05, 0.05, 0.2]");
  // On two threads each thread scans its own block of slots for crossings (MassFlowPlane::after_step).
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    auto sim = app::build_simulation(app::load_scenario_text(t, "pour"), threads);
    std::ostringstream log;
    const auto res = sim->run(nullptr, log);
    const double poured = sim->factories()[0].inserted_mass();
    const double m1 = 1452 * 4.0 / 3.0 * M_PI * 1e-9;
    EXPECT_NEAR(poured, 0.02 * 0.1, m1);  // mass_rate x window, to one particle
    EXPECT_NEAR(sim->last_rows()[0][1], poured, 1e-12);  // cumulative flow through the plane [kg]
    EXPECT_GE(sim->last_rows()[0][2], std::round(poured / m1));  // every particle crossed at least once
    EXPECT_EQ(res.steps, std::lround(0.25 / sim->system().settings().dt));
    EXPECT_LE(sim->system().lost(), 3);  // a few roll off the open floor and leave the domain
    EXPECT_EQ(sim->last_rows()[1][0], double(sim->system().particles().size()));  // all counted in the region
    EXPECT_LT(sim->last_rows()[1][1], 0.5);  // max speed: settling, not falling
  }
}

// The results file: scenario text, model, frames and series; readable after a crash (the writer is
// killed without closing) because every frame ends with a flush.
TEST(Output, ResultsFileSurvivesACrash) {
  const std::string dir = std::filesystem::temp_directory_path() / "dibble_crash_test";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/r.h5";
  const std::string t = std::string(kBox) + R"([run]
end_time = 0.02
frame_interval = 0.005
progress_interval = 0.0
[[factories]]
type = "fill"
material = "soil"
region_min = [-0.01, -0.01, 0.0]
region_max = [0.01, 0.01, 0.01]
radius = 0.001
count = 50
[[sensors]]
name = "ke"
type = "kinetic_energy"
interval = 0.001
)";
  const pid_t pid = fork();
  if (pid == 0) {  // child: write some frames, then die without closing anything
    auto sc = app::load_scenario_text(t, "crash");
    auto sim = app::build_simulation(sc, 1);
    dem::H5Writer out(path, sc.text, sim->system().model().describe(), 1);
    for (int k = 0; k < 3; ++k) {
      for (int s = 0; s < 50; ++s) sim->system().step();
      out.append_row("ke", {"e [J]"}, sim->system().time(), {sim->system().kinetic_energy()});
      out.write_frame(sim->system());
    }
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << "results file unreadable after the crash";
  hsize_t n = 0;
  hid_t g = H5Gopen2(f, "frames", H5P_DEFAULT);
  H5Gget_num_objs(g, &n);
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(dims_of(f, "frames/000002/position"), std::make_pair(hsize_t(50), hsize_t(3)));
  EXPECT_EQ(dims_of(f, "series/ke/data"), std::make_pair(hsize_t(3), hsize_t(2)));
  EXPECT_GT(H5Lexists(f, "meta/scenario", H5P_DEFAULT), 0);
  H5Gclose(g);
  H5Fclose(f);
  EXPECT_TRUE(std::filesystem::exists(dir + "/r.xdmf"));
}

// Bonds in the results file: the bond network per frame (pairs of row indices, consistent with the
// per-particle bond counts), one broken_bonds row per broken bond, the bonds sensor, and the XDMF
// grids ParaView shows (lines for bonds, points where they broke).
TEST(Output, BondNetworkAndBrokenBondsAreWritten) {
  const std::string dir = std::filesystem::temp_directory_path() / "dibble_bond_output";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/r.h5";
  // A weakly bonded block thrown obliquely onto the floor: the impact and the floor's friction break
  // bonds. (A straight drop of a perfect lattice would break bonds only through round-off.)
  const std::string t = std::string(kBox) + R"([run]
end_time = 0.08
frame_interval = 0.02
progress_interval = 0.0
[time]
dt = 1e-5
[[pairs]]
materials = ["soil", "soil"]
bond = "parallel"
restitution = 0.45
friction = 0.4
bond_normal_stiffness = 1e8
bond_shear_stiffness = 1e8
bond_normal_strength = 2e3
bond_shear_strength = 2e3
bond_time = 0.0
[[factories]]
type = "lattice"
material = "soil"
region_min = [-0.005, -0.005, 0.02]
region_max = [0.005, 0.005, 0.026]
radius = 0.001
spacing = 0.002
velocity = [0.05, 0.0, -0.3]
[[sensors]]
name = "bonds"
type = "bonds"
interval = 0.001
)";
  auto sc = app::load_scenario_text(t, "bonds");
  auto sim = app::build_simulation(sc, 1);
  long broken = 0, intact = 0;
  {
    dem::H5Writer out(path, sc.text, sim->system().model().describe(), 1);
    std::ostringstream log;
    sim->run(&out, log);
    broken = sim->system().bonds().broken();
    intact = static_cast<long>(sim->system().bonds().size());
  }
  ASSERT_GT(broken, 10);
  ASSERT_GT(intact, 10);
  EXPECT_EQ(sim->last_rows()[0][0], double(intact));
  EXPECT_EQ(sim->last_rows()[0][2], double(broken));
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  hsize_t nframes = 0;
  hid_t g = H5Gopen2(f, "frames", H5P_DEFAULT);
  H5Gget_num_objs(g, &nframes);
  H5Gclose(g);
  char last[64];
  std::snprintf(last, sizeof last, "frames/%06d/bonds", int(nframes) - 1);
  EXPECT_EQ(dims_of(f, last), std::make_pair(hsize_t(intact), hsize_t(2)));
  std::snprintf(last, sizeof last, "frames/%06d/bond_count", int(nframes) - 1);
  std::vector<int32_t> count(dims_of(f, last).first);
  hid_t ds = H5Dopen2(f, last, H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, count.data());
  H5Dclose(ds);
  long sum = 0;
  for (int32_t c : count) sum += c;
  EXPECT_EQ(sum, 2 * intact);
  EXPECT_EQ(dims_of(f, "series/broken_bonds/data"), std::make_pair(hsize_t(broken), hsize_t(7)));
  H5Fclose(f);
  std::ifstream x(dir + "/r.xdmf");
  std::stringstream xs;
  xs << x.rdbuf();
  EXPECT_NE(xs.str().find("TopologyType=\"Polyline\" NodesPerElement=\"2\""), std::string::npos);
  const size_t grid = xs.str().find("Grid Name=\"broken_bonds\"");
  ASSERT_NE(grid, std::string::npos);
  // The XDMF describes exactly the rows in the file (broken bonds are written with the frames).
  EXPECT_NE(xs.str().find("NumberOfElements=\"" + std::to_string(broken) + "\"", grid), std::string::npos);
  EXPECT_NE(xs.str().find("Dimensions=\"" + std::to_string(broken) + " 7\"", grid), std::string::npos);
  EXPECT_NE(xs.str().find("Attribute Name=\"bond_count\""), std::string::npos);
}

// A run stopped by an error mid-way (here: bonds that form at t = 5 ms with a step that one bond
// allows, omega dt = 1.05, but 18 bonds per particle do not) exits with an error naming the numbers, and its results file stays readable with the frames
// written so far and the reason it stopped.
TEST(Output, RunStoppedByAnErrorKeepsItsFramesAndSaysWhy) {
  const std::string dir = fresh_dir("dibble_stopped_run");
  std::ofstream(dir + "/case.toml") << kBox << R"([run]
end_time = 0.02
frame_interval = 0.001
progress_interval = 0.0
[time]
dt = 2e-5
[[pairs]]
materials = ["soil", "soil"]
bond = "parallel"
restitution = 0.45
friction = 0.4
bond_normal_stiffness = 5e8
bond_shear_stiffness = 5e8
bond_time = 0.005
[[factories]]
type = "lattice"
material = "soil"
region_min = [-0.005, -0.005, 0.001]
region_max = [0.005, 0.005, 0.007]
radius = 0.001
spacing = 0.002
)";
  EXPECT_NE(run_cli(dir, "run " + dir + "/case.toml --out " + dir + "/out"), 0);
  const std::string log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("unsafe time step for the bonds formed at t = 0.005 s"), std::string::npos) << log;
  hid_t f = H5Fopen((dir + "/out/results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << "results file unreadable after the error";
  hsize_t nframes = 0;
  hid_t g = H5Gopen2(f, "frames", H5P_DEFAULT);
  H5Gget_num_objs(g, &nframes);
  H5Gclose(g);
  EXPECT_EQ(nframes, 5u);  // t = 0, 1, 2, 3, 4 ms
  hid_t ds = H5Dopen2(f, "meta/summary", H5P_DEFAULT);
  ASSERT_GE(ds, 0);
  hid_t type = H5Dget_type(ds);
  std::string summary(H5Tget_size(type), '\0');
  H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, summary.data());
  H5Tclose(type);
  H5Dclose(ds);
  H5Fclose(f);
  EXPECT_EQ(summary.rfind("run STOPPED at t = 0.005", 0), 0u) << summary;
}

// A mesh body in the results: connectivity once, world vertices per frame, per-triangle force
// and pressure averaged between frames, body loads; the XDMF shows it as a triangle surface.
TEST(Output, MeshBodiesWithTriangleForcesAndPressure) {
  const std::string dir = fresh_dir("dibble_mesh_output");
  std::ofstream(dir + "/case.toml") << kBox << R"([run]
end_time = 0.2
frame_interval = 0.05
progress_interval = 0.0
[[bodies]]
name = "tray"
material = "steel"
motion = "constant"
velocity = [0.0, 0.0, 0.01]
[[meshes]]
body = "tray"
type = "plate"
size = [0.02, 0.02, 0.0]
edge = 0.005
translate = [0.0, 0.0, 0.001]
[[factories]]
type = "lattice"
material = "soil"
region_min = [-0.004, -0.004, 0.0021]
region_max = [0.004, 0.004, 0.006]
radius = 0.001
[[sensors]]
name = "tray_load"
type = "body_load"
body = "tray"
interval = 0.01
)";
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --out " + dir + "/out"), 0) << read_text(dir + "/log.txt");
  hid_t f = H5Fopen((dir + "/out/results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(dims_of(f, "meshes/tray/triangles"), std::make_pair(hsize_t(32), hsize_t(3)));
  EXPECT_EQ(dims_of(f, "frames/000004/meshes/tray/vertices"), std::make_pair(hsize_t(25), hsize_t(3)));
  EXPECT_EQ(dims_of(f, "frames/000004/meshes/tray/force").first, 32u);
  // The tray carries the particles (lifted at 1 cm/s): the averaged triangle forces add up to
  // their weight, and the pressure is that force over the triangle areas.
  std::vector<double> force(32 * 3), pressure(32), area(32);
  auto read = [&](const char* name, std::vector<double>& v) {
    hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
  };
  read("frames/000004/meshes/tray/force", force);
  read("frames/000004/meshes/tray/pressure", pressure);
  read("meshes/tray/area", area);
  double fz = 0, pa = 0;
  for (int t = 0; t < 32; ++t) fz += force[3 * t + 2], pa += pressure[t] * area[t];
  const double n = double(dims_of(f, "frames/000004/radius").first);
  ASSERT_GT(n, 10);
  const double weight = n * 1452 * 4.0 / 3.0 * M_PI * 1e-9 * 9.81;  // soil spheres (builtin:seed density), r = 1 mm
  EXPECT_NEAR(-fz, weight, 1e-4 * weight);  // at rest on the tray by t = 0.15 s
  EXPECT_NEAR(pa, -fz, 1e-9 * weight);
  EXPECT_EQ(dims_of(f, "series/tray_load/data").second, 13u);
  H5Fclose(f);
  const std::string xs = read_text(dir + "/out/results.xdmf");
  EXPECT_NE(xs.find("<Grid Name=\"mesh_tray\""), std::string::npos);
  EXPECT_NE(xs.find("TopologyType=\"Triangle\" NumberOfElements=\"32\""), std::string::npos);
  EXPECT_NE(xs.find("results.h5:/frames/000004/meshes/tray/pressure"), std::string::npos);
}

// `dibble mechanism` writes the kinematics and loads; one revolution of three symmetric cups
// with spindle friction only costs the friction work 2 pi T_f (gravity's work cancels).
TEST(Output, MechanismRunWritesSeriesAndSummary) {
  const std::string dir = fresh_dir("dibble_mechanism_run");
  ASSERT_EQ(run_cli(dir, "mechanism --out " + dir + " --set mechanism.dt=0.002"), 0) << read_text(dir + "/log.txt");
  hid_t f = H5Fopen((dir + "/results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const auto m = dims_of(f, "series/mechanism/data");
  EXPECT_EQ(m.second, 1u + 8 + 3 * (2 + 2 * 8));  // time, 8 planter values, per cup tip + 2 jaws
  EXPECT_GT(m.first, 700u);                       // every 5 ms over 4 s
  EXPECT_EQ(dims_of(f, "series/body_cup0_jaw_front/data").second, 14u);
  H5Fclose(f);
  const std::string s = read_text(dir + "/summary.txt");
  const auto at = s.find("drive work ");
  ASSERT_NE(at, std::string::npos) << s;
  EXPECT_NEAR(std::stod(s.substr(at + 11)), 2 * M_PI * 0.2, 0.002 * 2 * M_PI * 0.2) << s;
}

// A coupled run through the CLI: the planter's cups and jaws are mesh bodies of the results, the
// mechanism's loads are written as /series/mechanism, and the summary reports the coupling.
TEST(Output, CoupledRunWritesTheMechanismSeries) {
  const std::string dir = fresh_dir("dibble_coupled_run");
  std::ofstream(dir + "/case.toml") << R"([run]
end_time = 0.05
frame_interval = 0.025
progress_interval = 0.0
[library]
materials = "builtin:seed"
[domain]
min = [-0.05, -0.05, -0.001]
max = [0.05, 0.05, 0.3]
[[walls]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
[[factories]]
type = "fill"
material = "soil"
region_min = [-0.04, -0.04, 0.001]
region_max = [0.04, 0.04, 0.03]
radius = 0.003
count = 60
[mechanism]
lambda = 1.068
omega = 1.57
radius = 0.1
cups = 2
axle_height = 0.3
phase = -10.0
[coupling]
substeps = 4
start_time = 0.01
record_interval = 0.0
)";
  ASSERT_EQ(run_cli(dir, "run " + dir + "/case.toml --out " + dir + "/out"), 0) << read_text(dir + "/log.txt");
  hid_t f = H5Fopen((dir + "/out/results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const auto m = dims_of(f, "series/mechanism/data");
  EXPECT_EQ(m.second, 1u + 8 + 2 * (2 + 2 * 8));  // the same columns as `dibble mechanism` writes
  EXPECT_GT(m.first, 5u);
  // The frame has moved at v = R omega / lambda since the planter started (t = 0.01 s, to a step).
  std::vector<double> rows(m.first * m.second);
  hid_t ds = H5Dopen2(f, "series/mechanism/data", H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data());
  H5Dclose(ds);
  const double* last = rows.data() + (m.first - 1) * m.second;
  const double v = 0.1 * 1.57 / 1.068;
  EXPECT_NEAR(last[1], v * (last[0] - 0.01), v * 2e-4);  // column 1: frame x; dt < 2e-4 s
  EXPECT_EQ(dims_of(f, "meshes/cup1_jaw_rear/triangles").second, 3u);
  H5Fclose(f);
  const std::string log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("coupling: 6 bodies, 4 DEM steps per mechanism step"), std::string::npos) << log;
}
