// The virtual lab tests (repose, shear) in the model-vs-measurement loop (issue #19): their soil
// (the pairs and materials a diagnosis takes its parameter candidates from) comes from the scenario
// the type generates with its test.NAME parameters, and their replicate packings from their seed.
#include <gtest/gtest.h>

#include <algorithm>

#include "experiment_type.h"
#include "measurements.h"
#include "model_info.h"
#include "model_version.h"

using namespace dibble;
using namespace dibble::loop;

namespace {
double value_of(const PairInfo& p, const std::string& name) {
  for (const auto& [k, v] : p.values)
    if (k == name) return v;
  return NAN;
}
}  // namespace

TEST(LabTestsInTheLoop, TheirSoilComesFromTheScenarioTheirTypeGenerates) {
  const auto ex = load_measurements(std::string(DIBBLE_SOURCE_DIR) + "/examples/seed/measurements.toml");
  const std::vector<Experiment> lab{ex[0], ex[1]};  // repose, shear: no scenario file, no bed
  ModelVersion m;
  m.sets = {"pairs.soil-soil.bond=parallel", "pairs.soil-soil.friction=0.45"};  // the file sets when bonds form
  const auto pairs = soil_pairs(lab, m);
  const auto ss = std::find_if(pairs.begin(), pairs.end(), [](auto& p) { return p.name == "soil-soil"; });
  const auto sw = std::find_if(pairs.begin(), pairs.end(), [](auto& p) { return p.name == "soil-steel"; });
  ASSERT_NE(ss, pairs.end());
  ASSERT_NE(sw, pairs.end());
  EXPECT_TRUE(ss->particle_particle);
  EXPECT_FALSE(sw->particle_particle);
  EXPECT_DOUBLE_EQ(value_of(*ss, "friction"), 0.45);          // the model's set
  EXPECT_DOUBLE_EQ(value_of(*ss, "rolling_friction"), 0.3);   // builtin:seed, the seed's Table 2
  EXPECT_DOUBLE_EQ(value_of(*sw, "friction"), 0.85);          // its optimum
  const auto moduli = soil_moduli(lab, m);
  ASSERT_EQ(moduli.size(), 1u);
  EXPECT_EQ(moduli[0].first, "soil");
  EXPECT_NEAR(moduli[0].second, 1e6, 1.0);  // Table 2: G = E / (2 (1 + nu)) = 1 MPa
  // The generated scenario carries the test's parameters (the 90 mm box: domain from -L).
  const auto& shear = ex[1].type_of();
  const std::string text = shear.generated_scenario(ex[1], m.overrides_for(ex[1]));
  EXPECT_NE(text.find("min = [-0.09, -0.09"), std::string::npos) << text.substr(0, 400);
}

TEST(LabTestsInTheLoop, ReplicatePackingsComeFromTheTestSeed) {
  const auto ex = load_measurements(std::string(DIBBLE_SOURCE_DIR) + "/examples/seed/measurements.toml");
  ModelVersion m;
  EXPECT_EQ(ex[0].type_of().packing_sets(ex[0], m.overrides_for(ex[0]), 2), (std::vector<std::string>{"test.seed=2001"}));
  m.sets = {"test.seed=7"};
  EXPECT_EQ(ex[1].type_of().packing_sets(ex[1], m.overrides_for(ex[1]), 3), (std::vector<std::string>{"test.seed=3007"}));
  // A type with a bed is replicated through its scenario's factory seeds, not here.
  EXPECT_TRUE(ex[2].type_of().packing_sets(ex[2], m.overrides_for(ex[2]), 1).empty());
}
