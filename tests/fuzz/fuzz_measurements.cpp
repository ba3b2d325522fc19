// Fuzz target: the measurement-file loader (experiments, channels, units, uncertainties, series
// inline or from CSV files, declared experiment types). Any input ends in experiments or an error.
#include <cstdint>
#include <filesystem>
#include <string>

#include "fuzz_input.h"
#include "measurements.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Beside the corpus' series files, so that inputs naming force_series.csv reach the CSV reader.
  static const std::string dir = [] {
    const std::string d = "/tmp/dibble_fuzz_meas_" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    for (const char* f : {"force_series.csv", "force_series_nan.csv", "force_series_bad_row.csv"})
      std::filesystem::copy_file(DIBBLE_SOURCE_DIR "/tests/bad_inputs/" + std::string(f), d + "/" + f,
                                 std::filesystem::copy_options::overwrite_existing);
    return d;
  }();
  const std::string path = dir + "/input.toml";
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    dibble::loop::load_measurements(path);
  } catch (const std::exception&) {
  }
  return 0;
}
