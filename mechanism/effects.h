#pragma once
// Mechanism effects: physics of the planter that can be switched on per scenario
// ([mechanism] effects = [...]), each with its parameter (name, unit, range) - the mechanism's
// counterpart of the soil effect library. planter.cpp applies them.
#include <string>
#include <vector>

namespace dibble::mechanism {

struct MechanismEffect {
  std::string name;    // as listed in [mechanism] effects
  std::string param;   // its parameter key in [mechanism]
  std::string unit;
  double min, max;
  std::string summary;
  double diagnosis_max;  // top of the range a diagnosis searches (dibble diagnose --range overrides it)
};

inline const std::vector<MechanismEffect>& mechanism_effects() {
  static const std::vector<MechanismEffect> e{
      {"spindle_friction", "spindle_friction", "N m", 0, 1e5,
       "Coulomb friction torque in the spindle bearing, opposing the disc's rotation (adds to the drive torque)", 5.0},
      {"jaw_hinge_friction", "hinge_friction", "N m", 0, 1e5,
       "Coulomb friction torque in every jaw hinge, opposing the jaw's rotation (prescribed: adds to the cam "
       "torque; compliant: resists opening and closing)", 5.0}};
  return e;
}

}  // namespace dibble::mechanism
