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
    ChannelResult c{e.name, s.channel, s.unit, true, s.t, s.values, std::vector<double>(s.t.size(), s.uncertainty),
                    calibration::resample(m.t, m.v, s.t), type.phases(e, s, dir)};
    out.push_back(c);
  }
  return out;
}

}  // namespace dibble::loop
