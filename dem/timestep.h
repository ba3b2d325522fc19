#pragma once
// Time-step choice and safety check.
#include <string>
#include <vector>

#include "contact_law.h"

namespace dibble::dem {

struct TimeStepPolicy {
  double dt = 0;                    // requested [s]; 0 = rayleigh_fraction x T_R
  double rayleigh_fraction = 0.28;  // the seed uses 28 % of T_R
  double max_rayleigh_fraction = 0.4;  // EDEM's guidance: 20-40 % of T_R
  double impact_speed = 1.0;        // largest expected impact speed for the Hertz check [m/s]
  double min_steps_per_contact = 8; // Hertz contact duration / dt must be at least this
  double max_bond_omega_dt = 1.5;   // bonded particles: omega_max dt at most this (Verlet: < 2)
  bool force = false;               // accept an unsafe step anyway
  double settle_dt = 0;             // a larger step before settle_until [s] (0: none) ...
  double settle_until = 0;          // ... [s]; checked as dt is, except for bonds (formed later)
  double run_end = 0;               // the run's end [s] (0: not known): bonds that form after it
                                    // never exist in this run and do not bound its step
};

struct TimeStepReport {
  double dt = 0;
  double rayleigh = 0;      // smallest T_R over the materials in use [s]
  double contact_time = 0;  // shortest Hertz contact duration at impact_speed [s]
  double bond_omega = 0;    // stability bound of the stiffest single bond [1/s] (0 = no bonds)
  int late_bonds = 0;       // bonded material pairs left out: their bonds form after run_end
  double settle_dt = 0;     // the step before settle_until (0: none)
  bool safe = true;
  std::string message;      // the numbers, and why it is unsafe
};

// radii_by_material[k]: smallest radius of material k in use (0 = material not used by particles).
// Throws std::invalid_argument with the numbers when unsafe and not forced.
TimeStepReport choose_time_step(const TimeStepPolicy& pol, const models::ContactModel& model,
                                const std::vector<double>& min_radius_by_material);

}  // namespace dibble::dem
