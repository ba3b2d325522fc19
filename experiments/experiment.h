#pragma once
// An experiment of a measurement file: what to simulate (its type and scenario, the conditions it
// ran at) and what was measured (scalar and time-series channels, each with its uncertainty and
// unit). The measurement file's format is loop/measurements.h; what each type can be compared on
// is its ExperimentType (experiment_type.h).
#include <memory>
#include <cmath>
#include <string>
#include <vector>

namespace dibble::experiments {

class ExperimentType;

struct MeasuredScalar {
  std::string channel, unit;
  double value = 0, uncertainty = 0;
};

struct MeasuredSeries {
  std::string channel, unit;
  double uncertainty = 0;        // one standard deviation for every sample, or
  std::vector<double> t, values;
  std::vector<double> sigma = {};     // one per sample (when not empty)
  // The test-to-test repeatability (a soil sample stiffer than another pushes back all along): a
  // part of the noise correlated in time, beside the white `uncertainty`; one or per sample.
  double repeatability = 0;
  std::vector<double> repeat = {};
  // [s] of the repeatability (exponential kernel); without a repeatability, of the uncertainty.
  double correlation_time = 0;
  // The degrees of freedom of the repeatability as an estimate (replicate tests - 1, more when
  // pooled over samples); +inf: known exactly. The loop's p-values allow for it (noise_model.h).
  double repeatability_dof = INFINITY;
  double sigma_at(size_t i) const { return sigma.empty() ? uncertainty : sigma[i]; }
  double repeat_at(size_t i) const { return repeat.empty() ? repeatability : repeat[i]; }
};

struct Experiment {
  std::string name, type, scenario;
  std::vector<std::string> conditions;  // "key=value", as --set
  std::vector<MeasuredScalar> scalars;
  std::vector<MeasuredSeries> series;
  // The type itself (a built-in one from the registry, or one the measurement file declares).
  std::shared_ptr<const ExperimentType> kind;
  const ExperimentType& type_of() const;  // throws when unresolved
};

// A channel an experiment type can be compared on.
struct ChannelSpec {
  std::string name, unit, doc;
  bool series = false;
};

// A part of the measured span the errors are broken down by: [from, to), in seconds.
struct Phase {
  std::string name;
  double from, to;
};

// A model time series read from a finished run.
struct Series {
  std::vector<double> t, v;
};

}  // namespace dibble::experiments
