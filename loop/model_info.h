#pragma once
// What a model holds that a diagnosis can add to: the pairs of the particles' materials with their
// effects and values, and the planter's mechanism effects.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model_version.h"
#include "scenario.h"

namespace dibble::loop {

// The materials used by particles (factories) of the experiment scenarios, and the pairs' effects.
struct PairInfo {
  std::string name;                 // "soil-steel"
  bool particle_particle = false;   // both materials are particles' (else one is a wall's)
  std::vector<std::string> extras;  // the extras it already has
  std::vector<std::pair<std::string, double>> values;  // its parameter values
  // Its bonds form in at least one experiment's run (a bond_time before the run's end): only then
  // can a bond parameter change what the experiments measure (a repose test whose bonds never
  // form gives no bond-strength diagnosis candidate).
  bool bonds_form = false;
};
std::vector<PairInfo> soil_pairs(const std::vector<Experiment>& ex, const ModelVersion& m);
// The scenario experiment `e` runs under model `m`: its file, or the one its type generates (the
// virtual lab tests); none for a type that neither has a bed nor generates one.
std::optional<app::Scenario> model_scenario(const Experiment& e, const ModelVersion& m);
// The particles' materials with their shear modulus G [Pa] (a stiffness a diagnosis may recalibrate).
std::vector<std::pair<std::string, double>> soil_moduli(const std::vector<Experiment>& ex, const ModelVersion& m);
// The planter's mechanism effects switched on, with their values, in the first experiment whose
// type has a mechanism (none: no mechanism candidates).
struct MechanismInfo {
  bool present = false;
  std::vector<std::string> effects;
  std::vector<std::pair<std::string, double>> values;
};
MechanismInfo mechanism_info(const std::vector<Experiment>& ex, const ModelVersion& m);

}  // namespace dibble::loop
