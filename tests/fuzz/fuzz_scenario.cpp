// Fuzz target: the scenario loader (TOML parse, schema validation, library merge, procedural and
// file meshes, every cross-key check). Any input must end in a Scenario or a ScenarioError /
// std::exception with a message, never a crash, a hang or an unbounded allocation.
#include <cstdint>
#include <string>

#include "scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // The corpus folder as the base: [library] and mesh files named by inputs resolve there.
    dibble::app::load_scenario_text(text, "fuzz.toml", {}, DIBBLE_SOURCE_DIR "/tests/bad_inputs");
  } catch (const std::exception&) {
  }
  return 0;
}
