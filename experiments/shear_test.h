#pragma once
// The virtual direct-shear test (the seed's lab test, its eq. 1): a square shear box of two
// halves. The soil is filled in and settles; a lid, force-controlled (a servo body), consolidates
// it to the normal stress sigma; then the lower half moves at a constant rate while the upper half
// and the lid stay, and the shear stress is the horizontal force the soil puts on the upper half
// and the lid over the box's area. Per normal stress the peak shear stress; over the stresses the
// Coulomb line tau = C + sigma tan(phi) (calibration/lab.h).
// Defaults (all parameters of `dibble calibrate shear --param`): a 30 mm box (15 diameters of the
// seed's 1 mm particles), halves of 10 and 30 mm with a 0.2 mm gap, filled loosely (solid fraction
// 0.3) to 38 mm so that the settled sample stands about 19 mm, twice the shear plane's height (before
// the lid presses it: at 200-400 kPa the seed's soil sinks to the plane, see ShearSample); the lid
// 1 mm short of the walls each side, pressing from 0.25 s (at most 0.1 m/s); 4 mm of travel at
// 20 mm/s from 1.0 s; the seed's stresses 100-400 kPa. At these stresses the
// seed's soft soil (G = 1 MPa) overlaps by 15-40 % of a radius (Hertz contact far from small
// strain): the test reports what the contact law gives, and a time step of 10 % of the Rayleigh
// time keeps the stiffened contacts stable.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "h5_reader.h"

namespace dibble::experiments {

struct ShearSpec {
  double box = 0.03;            // inner side L [m]
  double lower = 0.01;          // lower half height [m] (the shear plane's height)
  double upper = 0.03;          // upper half height [m] (room for the loose fill above the shear plane)
  double gap = 2e-4;            // between the halves [m]
  std::string psd_file, psd_keys;  // --param psd_file=FILE: a size distribution (psd_file.h) instead of radius +-5 %;
                                   // radius then only scales the geometry's margins and the measurement's bins
  double radius = 0.001;        // particle radius [m] (+-5 %)
  double fill_height = 0.038;   // the random fill reaches ... above the floor [m] (at most the lid's height)
  double packing = 0.3;         // solid fraction of the fill (it settles to about 0.6: half the fill height)
  double settle = 0.25;         // the lid starts pressing at ... [s]
  double shear_start = 1.0;     // the lower half starts moving at ... [s] (the lid has consolidated the soil)
  double shear_speed = 0.02;    // [m/s]
  double lid_speed = 0.1;       // the lid's servo speed limit [m/s] (its gain allows at most 0.2)
  double travel = 0.004;        // shear displacement [m]
  double rayleigh_fraction = 0.1;
  // The test soil's stiffnesses (the soil's G, the soil-soil bonds' normal and shear stiffness) times
  // this, a fixed time step divided by its square root (stiffened_sets): a soft soil (the seed's
  // G = 1 MPa, softened for speed) is pressed far past Hertz's small overlaps at a lab test's
  // 100-400 kPa; the strengths (friction, bond strengths in Pa) are the calibration's, kept as given.
  double stiffness_scale = 1;
  std::vector<double> stresses{100e3, 200e3, 300e3, 400e3};  // normal stresses [Pa]
  long seed = 1;
};

std::string shear_scenario(const ShearSpec& s, double sigma);

struct ShearCurve {
  std::vector<double> displacement, tau, sigma;  // [m], [Pa], [Pa] while shearing
  double peak_tau = 0, peak_at = 0, mean_sigma = 0;
};
// From the results' series "upper" and "lid" (body_load sensors of the scenario).
ShearCurve shear_curve(const dem::SeriesData& upper, const dem::SeriesData& lid, const ShearSpec& s);

void set_shear_param(ShearSpec& s, const std::string& assignment);

// The consolidated sample when shearing starts. A direct shear test measures the soil's strength
// only when soil stands on both sides of the shear plane; a soft soil (the seed's G = 1 MPa) pressed
// at the seed's 100-400 kPa can sink below it (found in issue #19: at 3 mm, 400 kPa, the top stood at
// 15.6 mm under a 20 mm lower half, and the upper half carried no load: the lid sheared the soil).
struct ShearSample {
  double top = 0;             // the highest particle surface [m] (under the lid)
  double plane = 0;           // the shear plane: where the upper half starts (lower + gap) [m]
  double layers_above = 0;    // (top - plane) / mean particle diameter
  double solid_fraction = 0;  // sphere volume / (L^2 top): over 0.74 (the densest packing of equal
                              // spheres, Kepler) only with overlaps of a large part of a radius
  double mean_overlap = 0;    // over touching pairs in the box: overlap / the pair's mean radius
  double max_overlap = 0;     // the largest of them
  long contacts = 0;          // touching pairs in the box
  std::vector<std::string> warnings;  // what makes the test's result not the soil's strength
};
// From the particles' centres and radii (those inside the box's footprint count).
ShearSample shear_sample(const std::vector<Eigen::Vector3d>& x, const std::vector<double>& r, const ShearSpec& s);
// The mean overlap (relative to the pair's mean radius) above which the sample check warns. Hertz's
// theory is a small-strain one (contact radius a << R; Johnson 1985, Contact Mechanics, ch. 4): two
// equal spheres overlapping by 0.1 R touch over a = sqrt(R* delta) = 0.22 R. Stiffness reduction
// leaves the bulk behaviour unchanged only while overlaps stay small (Lommen et al. 2014,
// Particuology 12: 107-112). 10 % is our line, not a published one.
constexpr double kMaxMeanOverlap = 0.10;

// The --set lines that make a test soil k times stiffer (ShearSpec::stiffness_scale): the soil's
// shear modulus G, the soil-soil bonds' normal and shear stiffness (each skipped when 0: none given)
// times k, a fixed time step dt divided by sqrt(k) (Hertz and bond oscillations: omega ~ sqrt(k)).
std::vector<std::string> stiffened_sets(double k, double soil_shear_modulus, double bond_normal_stiffness,
                                        double bond_shear_stiffness, double dt);

}  // namespace dibble::experiments
