// The plate penetration test (examples/penetration.toml): a plate pushed into a settled bed and
// withdrawn. Channels: its vertical load, read from the scenario's body_load sensor "plate", and
// the peak of it. Phases: loading (to the measured peak force), withdrawal.
#include "experiment_type.h"
#include "run_reader.h"

namespace dibble::experiments {
namespace {

class Penetration final : public ExperimentType {
 public:
  Penetration()
      : ExperimentType({"penetration", "plate pushed into a settled bed and withdrawn (examples/penetration.toml)",
                        "builtin:penetration", true, false,
                        {{"force", "N", "penetration force vs time", true}, {"peak_force", "N", "largest force"}}}) {}
  // Positive when the soil pushes the plate up: the interval mean of the sensor "plate".
  Series model_series(const Experiment&, const std::string&, const std::string& dir) const override {
    return sensor_column(dir + "/results.h5", "plate", "fz_mean");
  }
  double model_scalar(const Experiment& e, const std::string& channel, const std::string& dir) const override {
    return series_max(model_series(e, "force", dir));  // peak_force
  }
  std::vector<Phase> phases(const Experiment&, const MeasuredSeries& m, const std::string&) const override {
    const double peak = time_of_max({m.t, m.values}) + 1e-9;  // the peak sample belongs to loading
    return {{"loading", m.t.front(), peak}, {"withdrawal", peak, m.t.back() + 1e-9}};
  }
};

const TypeRegistrar reg(std::make_shared<Penetration>());

}  // namespace
}  // namespace dibble::experiments
