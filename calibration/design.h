#pragma once
// Designs of experiments: which combinations of factor levels to run.
// Coded levels run from -1 (low) to +1 (high); actual = centre + coded x half range.
//   box_behnken       Box & Behnken (1960): for every pair of factors the 2^2 corners (+-1, +-1)
//                     with the other factors at 0, plus centre points. For 3, 4 and 5 factors this
//                     is their tabled design (12, 24, 40 runs + centres; the seed's 4 factors with
//                     5 centre points give 29 runs); beyond 5 it is the same pairwise construction
//                     (more runs than their incomplete-block tables).
//   central_composite 2^k corners, 2k axial points at +-alpha, centre points (Montgomery 2017,
//                     sect. 11.4): alpha = (2^k)^(1/4) rotatable, or 1 face-centred.
//   full_factorial    every combination of n equally spaced levels per factor.
//   latin_hypercube   n runs, each factor's range cut into n strata used once each (McKay et al.
//                     1979), points at random within strata, seeded.
//   value_grid        every combination of listed values (strings: numbers, file names): sweeps.
#include <cstdint>
#include <string>
#include <vector>

namespace dibble::calibration {

struct Factor {
  std::string key;   // scenario key it sets, e.g. "pairs.soil-soil.rolling_friction"
  double low = -1, high = 1;
  std::string unit = "-";
  double centre() const { return 0.5 * (low + high); }
  double half() const { return 0.5 * (high - low); }
  double actual(double coded) const { return centre() + coded * half(); }
  double coded(double actual) const { return half() != 0 ? (actual - centre()) / half() : 0.0; }
};

struct Design {
  std::string kind;
  std::vector<Factor> factors;
  std::vector<std::vector<double>> coded;  // runs x factors
  std::vector<std::string> point;          // per run: "corner", "edge", "axial", "centre", "grid", "lhs"
  size_t runs() const { return coded.size(); }
  std::vector<double> actual(size_t run) const;
  // One "key=value" override per factor for a run (values with 10 significant digits).
  std::vector<std::string> overrides(size_t run) const;
};

Design box_behnken(const std::vector<Factor>& f, int centre_points);
Design central_composite(const std::vector<Factor>& f, int centre_points, bool face_centred = false);
Design full_factorial(const std::vector<Factor>& f, int levels);
Design latin_hypercube(const std::vector<Factor>& f, int runs, uint64_t seed);

// A sweep's grid: keys with their listed values; every combination, the first key slowest. Each
// combination is a run: more than kMaxCombinations (or kMaxValues for one key) is refused, naming
// the count, before any is listed (a range 1:2:1000000000 was a typo that filled the memory).
constexpr int kMaxValues = 10000;
constexpr int kMaxCombinations = 100000;
struct ValueGrid {
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> values;  // per key
  std::vector<std::vector<std::string>> combinations() const;  // rows of values, one per key
};
// "1.0,1.034,1.068" or a range "1.0:1.1:5" (from:to:count, both ends included). Throws naming
// the text when malformed.
std::vector<std::string> parse_values(const std::string& text);

}  // namespace dibble::calibration
