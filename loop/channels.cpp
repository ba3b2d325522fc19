#include "channels.h"

#include <cmath>

#include "experiment_type.h"
#include "misfit.h"

namespace dibble::loop {

void check_channels(const Experiment& e, const std::string& file) { e.type_of().check(e, file); }

std::vector<ChannelResult> read_channels(const Experiment& e, const std::string& dir) {
  const experiments::ExperimentType& type = e.type_of();
  std::vector<ChannelResult> out;
  for (const auto& s : e.scalars) {
    ChannelResult c{e.name, s.channel, s.unit, false, {0.0}, {s.value}, {s.uncertainty}, {type.model_scalar(e, s.channel, dir)}, {}};
    c.phases = {{"all", -INFINITY, INFINITY}};
    out.push_back(c);
  }
  for (const auto& s : e.series) {
    const experiments::Series m = type.model_series(e, s.channel, dir);
    // The total one-sigma of a sample: the white uncertainty and the repeatability in quadrature.
    std::vector<double> sigma(s.t.size()), repeat;
    const bool has_repeat = !s.repeat.empty() || s.repeatability > 0;
    for (size_t i = 0; i < sigma.size(); ++i) {
      sigma[i] = std::hypot(s.sigma_at(i), s.repeat_at(i));
      if (has_repeat) repeat.push_back(s.repeat_at(i));
    }
    ChannelResult c{e.name, s.channel, s.unit, true, s.t, s.values, sigma, calibration::resample(m.t, m.v, s.t), type.phases(e, s, dir),
                    s.correlation_time, repeat, s.repeatability_dof};
    out.push_back(c);
  }
  return out;
}

}  // namespace dibble::loop
