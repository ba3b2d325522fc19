// The direct-shear experiment (the seed's lab test, its eq. 1; shear_test.h): peak shear stress
// at each normal stress and the Coulomb line through them. Run as `dibble calibrate shear`; its
// channels read from OUT/coulomb.csv by column name. No settled bed: every run fills its own box.
#include <cmath>
#include "atomic_file.h"
#include <filesystem>
#include <fstream>
#include <ostream>

#include "experiment_type.h"
#include "h5_reader.h"
#include "h5_writer.h"
#include "lab.h"
#include "plot.h"
#include "run_reader.h"
#include "scenario.h"
#include "shear_test.h"
#include "virtual_tests.h"

namespace dibble::experiments {
namespace fs = std::filesystem;
namespace {

class Shear final : public ExperimentType {
 public:
  Shear()
      : ExperimentType({"shear", "direct shear at several normal stresses, Coulomb fit (dibble calibrate shear)", "", false, false,
                        {{"cohesion", "Pa", "Coulomb cohesion C"},
                         {"friction_angle", "deg", "internal friction angle phi"},
                         {"peak_shear_stress", "Pa", "peak shear stress at the experiment's one normal stress (test.stresses = one value)"}}}) {}
  std::string generated_scenario(const Experiment&, const std::vector<std::string>& overrides) const override {
    ShearSpec spec;
    for (const auto& o : overrides)
      if (o.rfind("test.", 0) == 0) set_shear_param(spec, o.substr(5));
    return shear_scenario(spec, spec.stresses.front());
  }
  // Replicate r packs with test seed + 1000 r (the seed a condition gives, or the test's default).
  std::vector<std::string> packing_sets(const Experiment&, const std::vector<std::string>& overrides, int r) const override {
    ShearSpec spec;
    for (const auto& o : overrides)
      if (o.rfind("test.seed=", 0) == 0) set_shear_param(spec, o.substr(5));
    return {"test.seed=" + std::to_string(spec.seed + 1000L * r)};
  }
  std::vector<std::string> run_args(const Experiment&) const override { return {"calibrate", "shear"}; }
  // C and phi from the Coulomb fit (coulomb.csv); the peak from the one row of shear.csv (check()
  // lets peak_shear_stress be compared only where the experiment runs one normal stress).
  double model_scalar(const Experiment&, const std::string& channel, const std::string& dir) const override {
    if (channel == "peak_shear_stress") return csv_column(dir + "/shear.csv", "peak shear stress", false);
    return csv_column(dir + "/coulomb.csv", channel == "cohesion" ? "cohesion" : "phi", false);
  }
  // The lines run_shear_test wrote into coulomb.txt for a sample that failed its checks.
  std::vector<std::string> run_warnings(const Experiment&, const std::string& dir) const override {
    std::vector<std::string> out;
    std::ifstream in(dir + "/coulomb.txt");
    for (std::string line; std::getline(in, line);)
      if (line.rfind("warning ", 0) == 0) out.push_back(line.substr(8));
    return out;
  }
  // A peak belongs to one normal stress: an experiment that compares it runs exactly one (the seed's
  // four stresses are four experiments, and the loop then says at which stress the model fails).
  // The Coulomb line needs two or more.
  void check(const Experiment& e, const std::string& file) const override {
    ShearSpec spec;
    for (const auto& o : e.conditions)
      if (o.rfind("test.stresses=", 0) == 0) {
        try {
          set_shear_param(spec, o.substr(5));
        } catch (const std::invalid_argument& x) {
          throw std::invalid_argument(file + ": experiment '" + e.name + "': condition " + o + ": " + x.what());
        }
      }
    const size_t n = spec.stresses.size();
    for (const auto& c : e.scalars) {
      if (c.channel == "peak_shear_stress" && n != 1)
        throw std::invalid_argument(file + ": experiment '" + e.name + "': channel peak_shear_stress is the peak at one normal "
                                    "stress, and this experiment runs " + std::to_string(n) + " (give \"test.stresses\" = \"100e3\" "
                                    "in its conditions: one experiment per normal stress)");
      if ((c.channel == "cohesion" || c.channel == "friction_angle") && n < 2)
        throw std::invalid_argument(file + ": experiment '" + e.name + "': channel " + c.channel + " comes from a Coulomb line, "
                                    "which needs two or more normal stresses; this experiment runs one (compare its "
                                    "peak_shear_stress, or give \"test.stresses\" two or more)");
    }
  }
};

const TypeRegistrar reg(std::make_shared<Shear>());

}  // namespace

std::vector<std::string> stiffened_overrides(const std::string& text, const std::string& source,
                                             std::vector<std::string> overrides, double k) {
  if (k == 1) return overrides;
  const app::Scenario sc = app::load_scenario_text(text, source, overrides);
  double G = 0, kn = 0, ks = 0;
  for (const auto& m : sc.materials)
    if (m.name == "soil") G = m.shear_modulus;
  for (const auto& p : sc.pairs)
    if (p.a == "soil" && p.b == "soil") {
      if (auto it = p.values.find("bond_normal_stiffness"); it != p.values.end()) kn = it->second;
      if (auto it = p.values.find("bond_shear_stiffness"); it != p.values.end()) ks = it->second;
    }
  if (G <= 0) throw std::invalid_argument(source + ": test.stiffness_scale: the scenario has no material 'soil' with a shear modulus");
  for (auto& x : stiffened_sets(k, G, kn, ks, sc.time.dt)) overrides.push_back(x);
  return overrides;
}

int run_shear_test(const VirtualTestOptions& o, std::ostream& log) {
  ShearSpec spec;
  for (const auto& a : o.params) set_shear_param(spec, a);
  fs::create_directories(o.out);
  AtomicFileStream table(o.out + "/shear.csv"), curves(o.out + "/curves.csv");
  table << "normal stress target [Pa],normal stress measured [Pa],peak shear stress [Pa],at displacement [m]\n";
  curves << "normal stress target [Pa],displacement [m],shear stress [Pa],normal stress [Pa]\n";
  AtomicFileStream sample(o.out + "/sample.csv");  // the consolidated sample per stress (shear_sample)
  sample << "normal stress target [Pa],sample top [m],shear plane [m],layers above the plane,solid fraction,"
            "mean overlap [r],largest overlap [r],contacts,warnings\n";
  if (spec.stiffness_scale != 1)
    log << "the test soil " << spec.stiffness_scale << " x as stiff as the model's (test.stiffness_scale: its G and bond "
        << "stiffnesses; a fixed step / sqrt of it)\n";
  std::vector<std::string> warnings;
  std::vector<double> sig, tau;
  for (double sigma : spec.stresses) {
    const std::string dir = o.out + "/sigma_" + std::to_string(int(std::lround(sigma / 1e3))) + "kPa";
    fs::create_directories(dir);
    const std::string text = shear_scenario(spec, sigma);
    write_file_atomically(dir + "/shear.toml", text);
    app::Scenario sc = app::load_scenario_text(
        text, dir + "/shear.toml", stiffened_overrides(text, dir + "/shear.toml", o.overrides, spec.stiffness_scale));
    auto sim = app::build_simulation(sc, o.threads);
    ShearSample q;
    {
      dem::H5Writer out(dir + "/results.h5", sc.text, sim->system().model().describe(), o.threads);
      log << "direct shear at " << sigma / 1e3 << " kPa: " << sim->system().particles().size() << " particles\n";
      sim->start(&out, log);
      // The sample as the lid left it, before the lower half moves; an interrupted run stops here
      // (no further step after Ctrl-C).
      if (sim->advance(spec.shear_start)) {
        q = shear_sample(sim->system().particles().x, sim->system().particles().r, spec);
        sim->advance(sim->end_time());
      }
      const dem::RunResult r = sim->finish();
      if (r.interrupted) return 130;
    }
    sample << sigma << "," << q.top << "," << q.plane << "," << q.layers_above << "," << q.solid_fraction << "," << q.mean_overlap
           << "," << q.max_overlap << "," << q.contacts << "," << q.warnings.size() << "\n";
    for (const auto& w : q.warnings) {
      log << "  warning at " << sigma / 1e3 << " kPa: " << w << "\n";
      warnings.push_back("at " + std::to_string(int(std::lround(sigma / 1e3))) + " kPa: " + w);
    }
    dem::H5Reader rd(dir + "/results.h5");
    const ShearCurve c = shear_curve(rd.series("upper"), rd.series("lid"), spec);
    for (size_t i = 0; i < c.tau.size(); ++i) curves << sigma << "," << c.displacement[i] << "," << c.tau[i] << "," << c.sigma[i] << "\n";
    table << sigma << "," << c.mean_sigma << "," << c.peak_tau << "," << c.peak_at << "\n";
    char b[200];
    std::snprintf(b, sizeof b, "  normal stress %.1f kPa (target %.0f), peak shear stress %.2f kPa at %.2f mm\n", c.mean_sigma / 1e3,
                  sigma / 1e3, c.peak_tau / 1e3, c.peak_at * 1e3);
    log << b;
    sig.push_back(c.mean_sigma), tau.push_back(c.peak_tau);
  }
  table.commit(), curves.commit(), sample.commit();  // the plot reads them
  // One normal stress (an experiment comparing its peak_shear_stress): a peak, no Coulomb line.
  std::string summary;
  if (sig.size() >= 2) {
    const calibration::CoulombFit f = calibration::coulomb_fit(sig, tau);
    char b[200];
    std::snprintf(b, sizeof b, "Coulomb fit (seed eq. 1): C = %.2f kPa, phi = %.2f deg, R2 = %.4f (the seed measured C = 20.46 "
                  "kPa, phi = 15.64 deg)\n", f.cohesion / 1e3, f.phi_deg, f.r2);
    log << b;
    summary = b;
    std::ostringstream csv;
    csv << "cohesion [Pa],phi [deg],r2\n" << f.cohesion << "," << f.phi_deg << "," << f.r2 << "\n";
    write_file_atomically(o.out + "/coulomb.csv", csv.str());
  } else {
    summary = "one normal stress: a peak, no Coulomb line (give two or more stresses for C and phi)\n";
    log << summary;
    fs::remove(o.out + "/coulomb.csv");  // a line from an earlier run here would not be this run's
  }
  // The test's own verdict on itself goes with its result (the loop's runs keep coulomb.txt).
  for (const auto& w : warnings) summary += "warning " + w + "\n";
  if (!warnings.empty())
    log << "warning: the shear test's result is not the soil's strength where the sample failed its checks (" << o.out
        << "/sample.csv)\n";
  write_file_atomically(o.out + "/coulomb.txt", summary);
  plot_with("plot_shear.py", o.out, log);
  return 0;
}

}  // namespace dibble::experiments
