#pragma once
// Experiment types as plug-ins. Each built-in type is one self-registered file of experiments/
// (repose.cpp, shear.cpp, penetration.cpp, blade.cpp, planting.cpp); a measurement file can
// declare more with no C++ ([[experiment_types]], declared_type.h). A type says everything the
// model-vs-measurement loop needs of it:
//   - its default scenario, and how a run of it is started (run arguments);
//   - its channels with units and meaning;
//   - how each channel is read from a finished run (by sensor name and column);
//   - its phases (the parts of the measured span errors are broken down by);
//   - whether it has a settled bed to reuse (its scenario writes a checkpoint at the end of settling);
//   - whether it has a planter mechanism (mechanism effects are then diagnosis candidates).
// Adding a built-in type: one file here that defines a subclass (its TypeInfo and its readers) and
// registers it with `static const TypeRegistrar reg(std::make_shared<MyType>());`.
#include <memory>
#include <string>
#include <vector>

#include "experiment.h"
#include "registry.h"

namespace dibble::experiments {

// What a type is, as data: its name and meaning, the scenario it runs when a measurement file names
// none ("builtin:penetration"; "" when it generates its own, as repose and shear), whether that
// scenario writes a settled bed (a checkpoint at the end of settling, run.checkpoint_at, that
// model versions and perturbations continue from), whether a planter mechanism runs in it (its
// mechanism effects become diagnosis candidates), and its channels.
//
// `results_version` is raised when a change of dibble changes what the type's runs compute for the
// same scenario and overrides (their physics or their metrics). It goes into the run pool's ids and
// the beds' records, so a pool's runs made before the change are run again, not reused (a run's id
// names its arguments and overrides, not the code that ran it).
struct TypeInfo {
  std::string name, doc, default_scenario;
  bool has_bed = false, has_mechanism = false;
  std::vector<ChannelSpec> channels;
  int results_version = 1;
};

class ExperimentType {
 public:
  explicit ExperimentType(TypeInfo info) : info_(std::move(info)) {}
  virtual ~ExperimentType() = default;
  const std::string& name() const { return info_.name; }
  const std::string& doc() const { return info_.doc; }
  const std::string& default_scenario() const { return info_.default_scenario; }
  bool has_bed() const { return info_.has_bed; }
  bool has_mechanism() const { return info_.has_mechanism; }
  int results_version() const { return info_.results_version; }
  const std::vector<ChannelSpec>& channels() const { return info_.channels; }
  // The dibble arguments that run experiment `e` (the run pool's ids are made of them).
  virtual std::vector<std::string> run_args(const Experiment& e) const { return {"run", e.scenario}; }
  // The model's value of scalar `channel`, from the finished run's folder `dir`. Throws naming the
  // file and what is missing.
  virtual double model_scalar(const Experiment& e, const std::string& channel, const std::string& dir) const = 0;
  // The model's series `channel` (types without series channels never get asked).
  virtual Series model_series(const Experiment& e, const std::string& channel, const std::string& dir) const;
  // The phases of measured series `m` (default: the one phase "all").
  virtual std::vector<Phase> phases(const Experiment& e, const MeasuredSeries& m, const std::string& dir) const;
  // What the finished run in `dir` says against its own result (a virtual test whose sample failed
  // its checks): a line each, none when it has nothing to say. The loop prints them with the
  // experiment's name, so that a number its run cannot stand behind is never taken silently.
  virtual std::vector<std::string> run_warnings(const Experiment& e, const std::string& dir) const { return {}; }
  // Before anything runs: throws std::invalid_argument naming `file`, the experiment and the
  // channel when one of its channels cannot be compared.
  virtual void check(const Experiment& e, const std::string& file) const {}
  // The scenario a type without a scenario file generates for experiment `e` under `overrides`
  // (the virtual lab tests: their test.NAME overrides set the test's parameters), as TOML; "" for
  // types that run e.scenario. What the loop reads the model's soil pairs and materials from.
  virtual std::string generated_scenario(const Experiment& e, const std::vector<std::string>& overrides) const { return ""; }
  // For a type that packs its own soil (no bed): the overrides that give replicate r = 1, 2, ...
  // another packing under `overrides` (the loop's model scatter); none: it is not replicated.
  // Types with a bed are replicated through their scenario's factory seeds instead.
  virtual std::vector<std::string> packing_sets(const Experiment& e, const std::vector<std::string>& overrides, int r) const {
    return {};
  }

  const ChannelSpec* channel(const std::string& name) const;
  std::vector<std::string> channel_names() const;

 protected:
  TypeInfo info_;
};

using TypePtr = std::shared_ptr<const ExperimentType>;

// The built-in types, by name.
Registry<TypePtr>& experiment_types();

struct TypeRegistrar {
  explicit TypeRegistrar(TypePtr t) {
    const std::string name = t->name();  // before t is moved into the registry
    experiment_types().add(name, std::move(t));
  }
};

// The phase "all" over the measured span of `m`.
std::vector<Phase> whole_span(const MeasuredSeries& m);

}  // namespace dibble::experiments
