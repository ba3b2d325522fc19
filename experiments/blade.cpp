// The blade draft test (examples/blade_test.toml): a vertical blade dragged through a settled
// bed. Channels: its draft (the soil's load against the travel, read from the body_load sensor
// "blade") and the mean draft once it is steady. Phases: start-up (the first quarter of the
// measured span: the blade and the soil ahead of it get going), steady.
#include "experiment_type.h"
#include "run_reader.h"

namespace dibble::experiments {
namespace {

class Blade final : public ExperimentType {
 public:
  Blade()
      : ExperimentType({"blade", "vertical blade dragged through a settled bed (examples/blade_test.toml)", "builtin:blade", true,
                        false, {{"draft", "N", "blade draft vs time", true}, {"mean_draft", "N", "mean draft"}}}) {}
  // The blade moves along +x: the draft is minus the interval mean of the x load.
  Series model_series(const Experiment&, const std::string&, const std::string& dir) const override {
    return sensor_column(dir + "/results.h5", "blade", "fx_mean", -1.0);
  }
  // The mean after the draft has risen: from onset + a quarter of the rest of the run.
  double model_scalar(const Experiment& e, const std::string&, const std::string& dir) const override {
    const Series s = model_series(e, "draft", dir);
    const double t0 = onset(s);
    return series_mean(s, t0 + 0.25 * (s.t.back() - t0));
  }
  std::vector<Phase> phases(const Experiment&, const MeasuredSeries& m, const std::string&) const override {
    const double lo = m.t.front(), t1 = lo + 0.25 * (m.t.back() - lo);
    return {{"start-up", lo, t1}, {"steady", t1, m.t.back() + 1e-9}};
  }
};

const TypeRegistrar reg(std::make_shared<Blade>());

}  // namespace
}  // namespace dibble::experiments
