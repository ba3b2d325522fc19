// The repose-angle experiment (the seed's Fig. 3; repose_test.h): a funnel discharging onto a
// cylinder chassis, the angle of the heap. Run as `dibble calibrate repose`; its one channel read
// from OUT/repose.csv ("angle [deg]", the mean over replicates). No settled bed: every run makes
// its own heap.
#include <cmath>
#include "atomic_file.h"
#include <filesystem>
#include <fstream>
#include <ostream>

#include "csv.h"
#include "experiment_type.h"
#include "h5_writer.h"
#include "plot.h"
#include "repose_test.h"
#include "run_reader.h"
#include "scenario.h"
#include "virtual_tests.h"

namespace dibble::experiments {
namespace fs = std::filesystem;
namespace {

class Repose final : public ExperimentType {
 public:
  Repose()
      : ExperimentType({"repose", "angle of repose of a heap from a funnel (dibble calibrate repose)", "", false, false,
                        {{"repose_angle", "deg", "angle of repose of the heap"}}}) {}
  std::string generated_scenario(const Experiment&, const std::vector<std::string>& overrides) const override {
    ReposeSpec spec;
    for (const auto& o : overrides)
      if (o.rfind("test.", 0) == 0) set_repose_param(spec, o.substr(5));
    return repose_scenario(spec);
  }
  // Replicate r packs with test seed + 1000 r (the seed a condition gives, or the test's default).
  std::vector<std::string> packing_sets(const Experiment&, const std::vector<std::string>& overrides, int r) const override {
    ReposeSpec spec;
    for (const auto& o : overrides)
      if (o.rfind("test.seed=", 0) == 0) set_repose_param(spec, o.substr(5));
    return {"test.seed=" + std::to_string(spec.seed + 1000L * r)};
  }
  std::vector<std::string> run_args(const Experiment&) const override { return {"calibrate", "repose"}; }
  double model_scalar(const Experiment&, const std::string&, const std::string& dir) const override {
    return csv_column(dir + "/repose.csv", "angle", true);
  }
};

const TypeRegistrar reg(std::make_shared<Repose>());

}  // namespace

std::vector<double> repose_angles(const std::string& dir) {
  const std::string path = dir + "/repose.csv";
  std::ifstream r(path);
  std::string l;
  std::getline(r, l);
  const auto head = split_csv(l);
  const auto col = std::find(head.begin(), head.end(), "angle [deg]") - head.begin();
  std::vector<double> a;
  for (int row = 2; std::getline(r, l); ++row) {
    const auto c = split_csv(l);
    if (static_cast<size_t>(col) < c.size()) a.push_back(parse_number(c[col], path + ":" + std::to_string(row)));
  }
  return a;
}

int run_repose_test(const VirtualTestOptions& o, std::ostream& log) {
  ReposeSpec spec;
  for (const auto& a : o.params) set_repose_param(spec, a);
  fs::create_directories(o.out);
  AtomicFileStream csv(o.out + "/repose.csv");
  csv << "replicate,seed,angle [deg],spread [deg],particles on chassis";
  for (int k = 0; k < spec.slices; ++k) csv << ",slice " << k << " [deg]";
  csv << "\n";
  double sum = 0;
  int n = 0;
  for (int rep = 0; rep < o.replicates; ++rep) {
    ReposeSpec s = spec;
    s.seed = spec.seed + rep;
    const std::string dir = o.out + "/replicate" + std::to_string(rep);
    fs::create_directories(dir);
    const std::string text = repose_scenario(s);
    write_file_atomically(dir + "/repose.toml", text);
    app::Scenario sc = app::load_scenario_text(text, dir + "/repose.toml", o.overrides);
    auto sim = app::build_simulation(sc, o.threads);
    dem::H5Writer out(dir + "/results.h5", sc.text, sim->system().model().describe(), o.threads);
    log << "repose test, replicate " << rep + 1 << "/" << o.replicates << " (seed " << s.seed << "): D = H = " << s.diameter * 1e3
        << " mm, outlet " << s.outlet * 1e3 << " mm, " << s.mass << " kg of soil\n";
    const dem::RunResult r = sim->run(&out, log);
    const ReposeResult m = measure_repose(sim->system().particles(), s);
    AtomicFileStream prof(dir + "/profile.csv");
    prof << "slice,r [m],z top above chassis [m]\n";
    for (size_t k = 0; k < m.profile.size(); ++k)
      for (size_t i = 0; i + 1 < m.profile[k].size(); i += 2) prof << k << "," << m.profile[k][i] << "," << m.profile[k][i + 1] << "\n";
    prof.commit();
    AtomicFileStream fitf(dir + "/slices.csv");
    fitf << "slice,angle [deg],a [m],slope [-]\n";
    for (size_t k = 0; k < m.slice_deg.size(); ++k) fitf << k << "," << m.slice_deg[k] << "," << m.fit_a[k] << "," << m.fit_slope[k] << "\n";
    csv << rep << "," << s.seed << "," << m.angle_deg << "," << m.spread_deg << "," << m.particles_on_chassis;
    for (double d : m.slice_deg) csv << "," << d;
    fitf.commit();
    csv << "\n";
    csv.commit();  // after every replicate: the finished ones stay readable if a later one fails
    char b[200];
    std::snprintf(b, sizeof b, "repose angle %.2f deg (spread %.2f over %d slices, %ld particles on the chassis; %s at t = %.3f s)\n",
                  m.angle_deg, m.spread_deg, spec.slices, m.particles_on_chassis, r.at_rest ? "at rest" : "ended", r.sim_time);
    log << b;
    if (std::isfinite(m.angle_deg)) sum += m.angle_deg, ++n;
    if (r.interrupted) return 130;
  }
  log << "repose angle over " << n << " replicate(s): " << (n ? sum / n : NAN) << " deg -> " << o.out << "/repose.csv\n";
  plot_with("plot_repose.py", o.out + "/replicate0", log);
  return n ? 0 : 1;
}

}  // namespace dibble::experiments
