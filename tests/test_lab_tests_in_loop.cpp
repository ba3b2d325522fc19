// The virtual lab tests (repose, shear) in the model-vs-measurement loop (issue #19): their soil
// (the pairs and materials a diagnosis takes its parameter candidates from) comes from the scenario
// the type generates with its test.NAME parameters, and their replicate packings from their seed.
#include <gtest/gtest.h>

#include <algorithm>

#include "diagnose.h"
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
  // The generated scenario carries the test's parameters (the 60 mm box: domain from -L).
  const auto& shear = ex[1].type_of();
  const std::string text = shear.generated_scenario(ex[1], m.overrides_for(ex[1]));
  EXPECT_NE(text.find("min = [-0.06, -0.06"), std::string::npos) << text.substr(0, 400);
}

TEST(LabTestsInTheLoop, ReplicatePackingsComeFromTheTestSeed) {
  const auto ex = load_measurements(std::string(DIBBLE_SOURCE_DIR) + "/examples/seed/measurements.toml");
  ModelVersion m;
  EXPECT_EQ(ex[0].type_of().packing_sets(ex[0], m.overrides_for(ex[0]), 2), (std::vector<std::string>{"test.seed=2001"}));
  m.sets = {"test.seed=7"};
  EXPECT_EQ(ex[1].type_of().packing_sets(ex[1], m.overrides_for(ex[1]), 3), (std::vector<std::string>{"test.seed=3007"}));
  // A type with a bed is replicated through its scenario's factory seeds, not here.
  EXPECT_TRUE(ex[5].type_of().packing_sets(ex[5], m.overrides_for(ex[5]), 1).empty());  // planting
}

// A bonded soil's strength is its bonds': where a pair has bonds, their normal and shear strength
// are diagnosis candidates beside friction and rolling friction (probed x 0.7 and x 1.3 of the
// model's value, loop/diagnose.cpp), and where it has none (soil-steel) there is no such candidate.
TEST(LabTestsInTheLoop, TheBondsStrengthsAreCandidatesWhereAPairHasBonds) {
  const auto ex = load_measurements(std::string(DIBBLE_SOURCE_DIR) + "/examples/seed/measurements.toml");
  const std::vector<Experiment> lab{ex[1]};  // the shear test
  ModelVersion m;
  m.sets = {"pairs.soil-soil.bond=parallel", "pairs.soil-soil.bond_normal_strength=2.35e4",
            "pairs.soil-soil.bond_shear_strength=1.86e4"};
  DiagnoseOptions o;
  o.only = {"parameters"};
  const auto cands = find_candidates(soil_pairs(lab, m), soil_moduli(lab, m), mechanism_info(lab, m), o);
  auto find = [&](const std::string& pair, const std::string& param) {
    return std::find_if(cands.begin(), cands.end(), [&](auto& c) { return c.pair == pair && c.param == param; });
  };
  const auto n = find("soil-soil", "bond_normal_strength"), t = find("soil-soil", "bond_shear_strength");
  ASSERT_NE(n, cands.end());
  ASSERT_NE(t, cands.end());
  EXPECT_EQ(n->key, "pairs.soil-soil.bond_normal_strength");
  EXPECT_EQ(n->unit, "Pa");
  EXPECT_DOUBLE_EQ(n->base, 2.35e4);
  EXPECT_DOUBLE_EQ(n->lo, 0.7 * 2.35e4);
  EXPECT_DOUBLE_EQ(n->hi, 1.3 * 2.35e4);
  EXPECT_DOUBLE_EQ(t->base, 1.86e4);
  EXPECT_EQ(find("soil-steel", "bond_normal_strength"), cands.end());
  EXPECT_NE(find("soil-soil", "friction"), cands.end());
  // The repose test's bonds never form (bond_time 1000 s, after its run's end): no bond candidate
  // from it alone; beside the shear test (bonds at 1.9 s of its 2.4 s) the candidates are back.
  const auto repose = find_candidates(soil_pairs({ex[0]}, m), soil_moduli({ex[0]}, m), mechanism_info({ex[0]}, m), o);
  EXPECT_TRUE(std::none_of(repose.begin(), repose.end(), [](auto& x) { return x.param.rfind("bond_", 0) == 0; }));
  EXPECT_NE(std::find_if(repose.begin(), repose.end(), [](auto& x) { return x.param == "friction"; }), repose.end());
  const std::vector<Experiment> both{ex[0], ex[1]};
  const auto joint = find_candidates(soil_pairs(both, m), soil_moduli(both, m), mechanism_info(both, m), o);
  EXPECT_EQ(std::count_if(joint.begin(), joint.end(), [](auto& x) { return x.param.rfind("bond_", 0) == 0; }), 2);
  // Unbonded (and without the file's condition of when bonds form), the same soil has no bond candidate.
  std::vector<Experiment> unbonded = lab;
  auto& c = unbonded[0].conditions;
  c.erase(std::remove_if(c.begin(), c.end(), [](auto& x) { return x.rfind("pairs.soil-soil.bond_time=", 0) == 0; }), c.end());
  ModelVersion plain;
  const auto none = find_candidates(soil_pairs(unbonded, plain), soil_moduli(unbonded, plain), mechanism_info(unbonded, plain), o);
  EXPECT_NE(std::find_if(none.begin(), none.end(), [](auto& x) { return x.param == "friction"; }), none.end());
  EXPECT_TRUE(std::none_of(none.begin(), none.end(), [](auto& c) { return c.param.rfind("bond_", 0) == 0; }));
}
