// dibble synthesize: twin data, measurements made by a model with a known (hidden) effect.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <random>
#include <stdexcept>

#include "campaign.h"
#include "experiment_type.h"
#include "noise_model.h"
#include "session.h"

namespace dibble::loop {
namespace fs = std::filesystem;

int synthesize(const Request& c, const std::string& file, uint64_t noise_seed, std::ostream& log) {
  auto [ex, truth, o] = open_session(c);
  o.beds = c.out + "/" + calibration::content_id("truth-" + truth.name, {}, [&truth = truth] {  // clang 14: no bindings in [&]
    std::vector<std::string> all = truth.sets;
    for (const auto& [type, list] : truth.by_type)
      for (const auto& x : list) all.push_back(type + ":" + x);
    return all;
  }());
  o.scatter = true;
  const Response r = run_variants(ex, truth, {{"base", {}}}, o, "truth-" + truth.name, log).front();
  // A lab states the repeatability of its test: the instrument's noise (the template's uncertainty,
  // added as Gaussian noise) and the soil's own test-to-test scatter, here that of the truth model
  // over its replicate packings (per sample).
  const Scatter soil = model_scatter(ex, truth, r, o, log);
  // The soil's scatter is correlated in time (one packing is stiffer all along): its correlation
  // time, from a replicate packing minus the truth's own, is the repeatability's (noise_model.h).
  const Response rep = replicate_response(ex, truth, o, log);
  std::mt19937_64 rng(noise_seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  size_t k = 0;
  for (auto& e : ex) {
    for (auto& s : e.scalars) {
      s.value = r[k].model[0] + s.uncertainty * gauss(rng);
      s.uncertainty = std::sqrt(s.uncertainty * s.uncertainty + (soil.empty() ? 0.0 : soil[k][0] * soil[k][0]));
      ++k;
    }
    for (auto& s : e.series) {
      // Per sample: the soil's scatter is not stationary (none before the tool meets the soil). It
      // is stated as the repeatability, correlated in time; the instrument's noise stays white.
      std::vector<double> repeat(s.t.size());
      for (size_t i = 0; i < s.t.size(); ++i) repeat[i] = soil.empty() ? 0.0 : soil[k][i];
      if (!rep.empty()) {
        std::vector<double> diff(s.t.size());
        for (size_t i = 0; i < diff.size(); ++i) diff[i] = rep[k].model[i] - r[k].model[i];
        s.correlation_time = std::max(s.correlation_time, correlation_time(s.t, diff));
      }
      // The scatter is itself an estimate over a few packings, as a lab's over a few replicate
      // tests: its degrees of freedom go with it (the smallest over the samples with scatter).
      if (!soil.empty()) {
        const auto nu = scatter_dof(s.t, s.correlation_time);
        for (size_t i = 0; i < s.t.size(); ++i)
          if (repeat[i] > 0) s.repeatability_dof = std::min(s.repeatability_dof, nu[i]);
      }
      for (size_t i = 0; i < s.t.size(); ++i) {
        const double instrument = s.sigma_at(i);
        if (!std::isfinite(r[k].model[i]))
          throw std::runtime_error("synthesize: experiment '" + e.name + "' channel " + s.channel + ": the model has no value at t = " +
                                   std::to_string(s.t[i]) + " s");
        s.values[i] = r[k].model[i] + instrument * gauss(rng);
      }
      s.repeat = repeat;
      ++k;
    }
  }
  // A declared type stays declared where it was: the synthesized file names the template for it.
  bool declared = false;
  for (const auto& e : ex) declared |= !experiments::experiment_types().contains(e.type);
  std::ofstream(file + ".partial") << measurements_toml(
      ex, "Synthetic measurements (dibble synthesize): the model in " + c.model + " run on the experiments of " + c.measurements +
              ",\nwith Gaussian instrument noise of the template's uncertainty (noise seed " + std::to_string(noise_seed) +
              "); each series states that noise as its white uncertainty and the soil's test-to-test scatter (the model over\nreplicate packings) as its repeatability, with the correlation time of that scatter and its degrees of freedom.",
      declared ? fs::absolute(c.measurements).lexically_normal().string() : "");
  fs::rename(file + ".partial", file);
  load_measurements(file);  // it reads back
  log << "wrote " << file << "\n";
  return 0;
}

}  // namespace dibble::loop
