#include "response_noise.h"

#include <algorithm>
#include <cmath>

namespace dibble::loop {

NoiseModel response_noise(const Response& stated, const Scatter& scatter, const Response& rep) {
  Vec t, sw, sm, sn, dof_meas, dof_model;
  bool meas_estimated = false;
  std::vector<NoiseBlock> blocks;
  for (size_t c = 0; c < stated.size(); ++c) {
    const auto& ch = stated[c];
    NoiseBlock b{t.size(), t.size() + ch.t.size(), ch.correlation_time, 0.0};
    for (size_t i = 0; i < ch.t.size(); ++i) {
      // sigma = hypot(white, repeatability); with a correlation time and no repeatability, all of
      // it is correlated.
      const double r = !ch.repeat.empty() ? ch.repeat[i] : ch.correlation_time > 0 ? ch.sigma[i] : 0.0;
      t.push_back(ch.t[i]), sm.push_back(r), sw.push_back(std::sqrt(std::max(0.0, ch.sigma[i] * ch.sigma[i] - r * r)));
      sn.push_back(scatter.empty() ? 0.0 : scatter[c][i]);
    }
    if (!rep.empty()) {
      Vec diff(ch.t.size());
      for (size_t i = 0; i < diff.size(); ++i) diff[i] = rep[c].model[i] - ch.model[i];
      b.tau_model = correlation_time(ch.t, diff);
    }
    // The scatter is an estimate from a few packings: its degrees of freedom (runs.h).
    const Vec nu = scatter_dof(ch.t, b.tau_model);
    dof_model.insert(dof_model.end(), nu.begin(), nu.end());
    dof_meas.insert(dof_meas.end(), ch.t.size(), ch.repeat_dof);
    meas_estimated |= std::isfinite(ch.repeat_dof);
    blocks.push_back(b);
  }
  NoiseModel noise(t, sw, sm, sn, blocks);
  noise.set_dof(meas_estimated ? dof_meas : Vec{}, scatter.empty() ? Vec{} : dof_model);
  return noise;
}

}  // namespace dibble::loop
