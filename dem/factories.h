#pragma once
// Particle factories: a lattice, a random fill of a box (target count or packing fraction, no
// overlaps with particles or mesh triangles), and a pour that generates particles at a mass rate over a time window.
#include <cstdint>
#include <memory>
#include <string>

#include "rng.h"
#include "size_distribution.h"
#include "system.h"

namespace dibble::dem {

struct RadiusDistribution {
  double r_min = 1e-3, r_max = 1e-3;  // radii uniform in [r_min, r_max] [m] (with a psd: its bounds / 2)
  // A size distribution (size_distribution.h); null: radii uniform by number in [r_min, r_max],
  // drawn anew at every insertion attempt (the original behaviour, kept so that earlier packings
  // stay bit for bit; near a full region it favours small sizes, which a psd does not).
  std::shared_ptr<const SizeDistribution> psd;
  double mean_volume() const;         // expected sphere volume [m^3]
  double sample(Rng& rng) const {
    if (psd) return 0.5 * psd->sample_diameter(rng);
    return r_min == r_max ? r_min : rng.uniform(r_min, r_max);
  }
};

struct FactorySpec {
  std::string name;
  std::string type;  // "lattice", "fill", "pour"
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // region [m]
  int material = 0;
  RadiusDistribution radius;
  Vec3 velocity = Vec3::Zero();  // initial velocity [m/s]
  double spacing = 0;            // lattice spacing [m]; 0 = 2 r_max
  long count = 0;                // fill: target count (0 = use packing_fraction)
  double packing_fraction = 0;   // fill: target solid fraction of the region
  double mass_rate = 0;          // pour [kg/s]
  double start = 0, end = 0;     // pour window [s]
  double interval = 0.01;        // pour: insertion every `interval` seconds
  uint64_t seed = 1;
};

// About how many particles a factory makes, computed from its spec alone (no insertion): the
// lattice's points, a fill's count or packing fraction, a pour's mass over its window (particles
// of the material's density at the mean volume). For a memory estimate before anything runs.
double estimated_particles(const FactorySpec& s, double density);

class Factory {
 public:
  explicit Factory(FactorySpec s);
  const FactorySpec& spec() const { return s_; }
  // lattice and fill: insert everything now. pour: insert what is due at the system's time.
  // Returns the number inserted.
  long insert(System& sys);
  bool finished() const { return done_; }
  void finish() { done_ = true; }  // inserts nothing more
  long inserted() const { return inserted_; }
  double inserted_mass() const { return inserted_mass_; }
  long failed() const { return failed_; }  // pour: particles that found no free place
  // With a size distribution: what was inserted per size class against the target.
  const SizeReport* size_report() const { return s_.radius.psd ? &report_ : nullptr; }
  void save(StateArchive& a, const std::string& key) const;  // checkpoint.cpp
  void load(const StateArchive& a, const std::string& key);

 private:
  long lattice(System& sys);
  long random(System& sys, long target_count, double target_mass);

  FactorySpec s_;
  Rng rng_;
  long inserted_ = 0, failed_ = 0;
  double inserted_mass_ = 0;
  double next_time_ = 0;
  SizeReport report_;
  bool done_ = false;
};

}  // namespace dibble::dem
