#pragma once
// Particle size distributions (PSDs) for the factories: discrete sizes with mass or number
// fractions, uniform, normal and log-normal (truncated to [d_min, d_max]) by mass or by number,
// and a measured sieve curve (cumulative mass passing against sieve size, the form a soil
// laboratory reports, e.g. ISO 17892-4 / ASTM D6913).
//
// Sizes are DIAMETERS [m], as sieve analyses give them. A distribution "by mass" is the mass
// fraction carried by each size: particles of diameter d are then drawn with the number density
//   n(d) ∝ f_M(d) / d^3                 (the mass of one sphere is rho pi d^3 / 6),
// so that the inserted mass, not the count, follows f_M (Allen, Particle Size Measurement, 1997,
// ch. 4: conversion between number and mass distributions).
//
// Internally every distribution is a list of cells [a, b] with a number probability each and a
// shape inside the cell: a point (a == b, discrete sizes), uniform in d by number, or uniform in d
// by mass (number density ∝ d^-3). Each is sampled exactly by inversion; normal and log-normal
// become 256 cells per reporting bin, so the tabulation's error in the CDF is below 1e-6.
#include <string>
#include <utility>
#include <vector>

#include "rng.h"

namespace dibble::dem {

class SizeDistribution {
 public:
  enum class Basis { Mass, Number };
  // Rows of (diameter [m], fraction); fractions need not sum to 1 (they are normalised).
  static SizeDistribution discrete(const std::vector<std::pair<double, double>>& sizes, Basis basis);
  static SizeDistribution uniform(double d_min, double d_max, Basis basis);
  // Normal in d with mean and standard deviation [m], truncated to [d_min, d_max].
  static SizeDistribution normal(double mean, double sd, double d_min, double d_max, Basis basis);
  // Log-normal: ln d normal with median d50 [m] and standard deviation sigma of ln d [-], truncated.
  static SizeDistribution lognormal(double median, double sigma, double d_min, double d_max, Basis basis);
  // A sieve curve: rows of (sieve size [m], cumulative mass fraction passing [0..1]), sizes
  // increasing, passing non-decreasing; the mass between two sieves is spread uniformly in d (the
  // usual linear interpolation of the curve). Mass below the smallest or above the largest sieve
  // is outside what can be drawn: the curve is renormalised to its range (see notes()).
  static SizeDistribution sieve(const std::vector<std::pair<double, double>>& curve);

  double sample_diameter(Rng& rng) const;
  double d_min() const { return d_min_; }
  double d_max() const { return d_max_; }
  double mean_volume() const;         // expected sphere volume per particle [m^3]
  double number_cdf(double d) const;  // fraction of particles with diameter <= d
  double mass_cdf(double d) const;    // fraction of the mass in particles with diameter <= d

  // The classes the end-of-fill report compares: the discrete sizes, the sieve intervals, or ten
  // bins of equal width in ln d, with their target fractions.
  struct Bin {
    double lo, hi;  // diameters [m] (lo == hi: a discrete size)
    double mass_fraction, number_fraction;
  };
  const std::vector<Bin>& bins() const { return bins_; }
  int bin_of(double d) const;  // the bin holding d (the nearest for a size outside them all)
  const std::string& describe() const { return text_; }
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  enum class Shape { Point, NumberUniform, MassUniform };
  struct Cell {
    double a, b;
    Shape shape;
    double p = 0;   // number probability
    double m = 0;   // mass share (∝ p E[d^3 | cell])
  };
  static double mean_d3(const Cell& c);
  static double within_number_cdf(const Cell& c, double d);
  static double within_mass_cdf(const Cell& c, double d);
  // Cells with weights by `basis` (mass or number share each); normalises, fills p, m, cum.
  void finish(Basis basis);
  void make_bins(int per_bin);  // bins_ from groups of `per_bin` consecutive cells

  std::vector<Cell> cells_;
  std::vector<double> cum_;  // cumulative number probability at each cell's end
  std::vector<Bin> bins_;
  double d_min_ = 0, d_max_ = 0;
  std::string text_;
  std::vector<std::string> notes_;
};

// What a factory inserted against its distribution's target, per bin.
struct SizeReport {
  std::vector<SizeDistribution::Bin> target;
  std::vector<long> count;     // inserted particles per bin
  std::vector<double> mass;    // inserted mass per bin [kg]
  void add(const SizeDistribution& d, double diameter, double mass);
  // A table: bin, target and inserted fractions by mass and by number, and the largest deviation.
  std::string text(const std::string& factory) const;
  // Rows for /series/psd_FACTORY: lo, hi, target mass, inserted mass, target number, inserted number, count.
  static std::vector<std::string> columns();
  std::vector<double> rows(double t) const;
};

}  // namespace dibble::dem
