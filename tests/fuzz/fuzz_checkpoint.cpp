// Fuzz target: continuing from a checkpoint, as `dibble run base.toml --from FILE` does: the
// scenario comparison, the archive's index, sizes and checksum, the structure checks, the
// restore into a built system, then a few steps. The seeds are real checkpoints (see
// bench/fuzz.sh); libFuzzer mutates their bytes.
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "h5_writer.h"
#include "scenario.h"
#include "simulation.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const dibble::app::Scenario sc = [] {
    dibble::dem::hdf5_process_setup();  // HDF5's error stack off, as in the CLI
    return dibble::app::load_scenario(DIBBLE_SOURCE_DIR "/tests/bad_inputs/base.toml");
  }();
  const std::string path = dibble::fuzz::write_input(data, size, ".h5");
  try {
    dibble::app::checkpoint_changes(sc, path);
    auto sim = dibble::app::build_simulation(sc, 1, nullptr, false);
    sim->restore(path);
    for (int k = 0; k < 5; ++k) sim->system().step();
  } catch (const std::exception&) {
  }
  return 0;
}
