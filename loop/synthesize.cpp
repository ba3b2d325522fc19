// dibble synthesize: twin data, measurements made by a model with a known (hidden) effect.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <random>
#include <stdexcept>

#include "campaign.h"
#include "experiment_type.h"
#include "session.h"

namespace dibble::loop {
namespace fs = std::filesystem;

int synthesize(const Request& c, const std::string& file, uint64_t noise_seed, std::ostream& log) {
  auto [ex, truth, o] = open_session(c);
  o.beds = c.out + "/" + calibration::content_id("truth-" + truth.name, {}, [&] {
    std::vector<std::string> all = truth.sets;
    for (const auto& [type, list] : truth.by_type)
      for (const auto& x : list) all.push_back(type + ":" + x);
    return all;
  }());
  o.scatter = true;
  const Response r = run_variants(ex, truth, {{"base", {}}}, o, "truth-" + truth.name, log).front();
  // A lab states the repeatability of its test: the instrument's noise (the template's uncertainty,
  // added as Gaussian noise) and the soil's own test-to-test scatter, here that of the truth model
  // over its replicate packings (RMS over the channel).
  const Scatter soil = model_scatter(ex, truth, r, o, log);
  std::mt19937_64 rng(noise_seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  size_t k = 0;
  for (auto& e : ex) {
    for (auto& s : e.scalars) {
      s.value = r[k].model[0] + s.uncertainty * gauss(rng);
      s.uncertainty = std::sqrt(s.uncertainty * s.uncertainty + soil[k][0] * soil[k][0]);
      ++k;
    }
    for (auto& s : e.series) {
      double ms = 0;
      for (double x : soil[k]) ms += x * x / soil[k].size();
      const double instrument = s.uncertainty;
      s.uncertainty = std::sqrt(instrument * instrument + ms);
      for (size_t i = 0; i < s.t.size(); ++i) {
        if (!std::isfinite(r[k].model[i]))
          throw std::runtime_error("synthesize: experiment '" + e.name + "' channel " + s.channel + ": the model has no value at t = " +
                                   std::to_string(s.t[i]) + " s");
        s.values[i] = r[k].model[i] + instrument * gauss(rng);
      }
      ++k;
    }
  }
  // A declared type stays declared where it was: the synthesized file names the template for it.
  bool declared = false;
  for (const auto& e : ex) declared |= !experiments::experiment_types().contains(e.type);
  std::ofstream(file + ".partial") << measurements_toml(
      ex, "Synthetic measurements (dibble synthesize): the model in " + c.model + " run on the experiments of " + c.measurements +
              ",\nwith Gaussian instrument noise of the template's uncertainty (noise seed " + std::to_string(noise_seed) +
              "); the uncertainties stated here add the soil's test-to-test scatter (the model over replicate packings).",
      declared ? fs::absolute(c.measurements).lexically_normal().string() : "");
  fs::rename(file + ".partial", file);
  load_measurements(file);  // it reads back
  log << "wrote " << file << "\n";
  return 0;
}

}  // namespace dibble::loop
