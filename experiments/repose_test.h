#pragma once
// The virtual repose-angle test of the seed (its Fig. 3): a funnel over a cylinder chassis of the
// same inner diameter and height. Particles are generated inside the funnel (its outlet closed by
// a plate) for fill_time, the plate then slides away, the soil runs out onto the chassis' top face
// and forms a heap; the run stops once the kinetic energy per particle stays below a threshold.
// The seed gives no dimensions; these defaults (all parameters, `dibble calibrate repose --param`)
// are scaled on its 1 mm particles: D = H = 40 mm (20 diameters, so the heap's flank spans about 8
// particle layers), outlet diameter 20 mm (10 diameters: with the seed's soil, rolling friction 0.3,
// outlets of 10 and 16 mm arched and the funnel stopped draining within 0.5 s), funnel 10 mm above
// the chassis. Soil that falls past the rim leaves the domain.
//
// Angle: the heap's free surface on `slices` azimuthal sectors; in each, the highest particle top in
// radial bins one diameter wide, and a least-squares line z = a - tan(theta) r through the bins
// between 25 % and 85 % of the radius (the apex and the rim excluded); mean and spread of theta over
// the sectors.
#include <string>
#include <vector>

#include "particles.h"

namespace dibble::experiments {

struct ReposeSpec {
  double diameter = 0.04;        // D: funnel top and chassis inner diameter [m]
  double height = 0.04;          // H: funnel and chassis height [m]
  double outlet = 0.02;          // funnel outlet diameter [m]
  double gap = 0.01;             // outlet above the chassis' top [m]
  std::string psd_file, psd_keys;  // --param psd_file=FILE: a size distribution (psd_file.h) instead of radius +-5 %;
                                   // radius then only scales the geometry's margins and the measurement's bins
  double radius = 0.001;         // particle radius [m] (+-5 %)
  double fill_time = 2.0;        // particles generated in the funnel for ... [s] (seed: 2 s)
  double mass = 0;               // soil generated [kg]; 0 = 80 % of the funnel's volume at a solid fraction of
                                 // 0.55 (soil density 1452 kg/m^3), several times the heap a 36 deg cone needs
  double open_time = 0.0;        // the outlet opens at ...; 0 = at fill_time
  double settle_max = 3.0;       // the run ends at the latest this long after opening [s]
  double ke_threshold = 1e-10;   // ... or once the kinetic energy per particle is below [J] (1 mm soil: 6 mm/s),
                                 // checked from 0.5 s after opening
  int slices = 8;                // azimuthal sectors of the measurement
  long seed = 1;                 // packing seed (replicates differ in it)
};

// The scenario (TOML) of the test; pair properties come from the library (builtin:seed) and can be
// overridden with --set as in any run.
std::string repose_scenario(const ReposeSpec& s);

struct ReposeResult {
  double angle_deg = 0, spread_deg = 0;     // mean and standard deviation over the slices
  std::vector<double> slice_deg;            // per slice (NaN: too few bins)
  std::vector<std::vector<double>> profile; // per slice: r, z_top pairs, flattened
  std::vector<double> fit_a, fit_slope;     // per slice: z = a + slope r
  long particles_on_chassis = 0;
};
ReposeResult measure_repose(const dem::Particles& p, const ReposeSpec& s);

// Applies "key=value" parameter overrides to a spec (names as in ReposeSpec); throws naming the key.
void set_repose_param(ReposeSpec& s, const std::string& assignment);

}  // namespace dibble::experiments
