#include "response_noise.h"

#include <algorithm>
#include <cmath>

namespace dibble::loop {

NoiseModel response_noise(const Response& stated, const Scatter& scatter, const Response& rep) {
  Vec t, sw, sm, sn;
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
    blocks.push_back(b);
  }
  return NoiseModel(t, sw, sm, sn, blocks);
}

}  // namespace dibble::loop
