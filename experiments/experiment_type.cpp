#include "experiment_type.h"

#include <stdexcept>

namespace dibble::experiments {

const ExperimentType& Experiment::type_of() const {
  if (!kind) throw std::logic_error("experiment '" + name + "': its type '" + type + "' was not resolved");
  return *kind;
}

Registry<TypePtr>& experiment_types() {
  static Registry<TypePtr> r("experiment type");
  return r;
}

Series ExperimentType::model_series(const Experiment& e, const std::string& channel, const std::string&) const {
  throw std::runtime_error("experiment '" + e.name + "' (" + name() + "): no model series for channel '" + channel + "'");
}

std::vector<Phase> whole_span(const MeasuredSeries& m) { return {{"all", m.t.front(), m.t.back() + 1e-9}}; }

std::vector<Phase> ExperimentType::phases(const Experiment&, const MeasuredSeries& m, const std::string&) const {
  return whole_span(m);
}

const ChannelSpec* ExperimentType::channel(const std::string& n) const {
  for (const auto& c : channels())
    if (c.name == n) return &c;
  return nullptr;
}

std::vector<std::string> ExperimentType::channel_names() const {
  std::vector<std::string> v;
  for (const auto& c : channels()) v.push_back(c.name);
  return v;
}

}  // namespace dibble::experiments
