#pragma once
// Seeded random numbers with a fixed algorithm (SplitMix64; Steele, Lea & Flood 2014), so that a
// packing is the same on every platform and standard library (std distributions are not).
#include <cstdint>

namespace dibble {

class Rng {
 public:
  explicit Rng(uint64_t seed) : s_(seed) {}
  uint64_t next() {
    uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint64_t state() const { return s_; }  // checkpoints
  void set_state(uint64_t s) { s_ = s; }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }

 private:
  uint64_t s_;
};

}  // namespace dibble

// The DEM's packings and the calibration's designs draw from it.
namespace dibble::dem {
using dibble::Rng;
}  // namespace dibble::dem
