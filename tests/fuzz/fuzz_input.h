#pragma once
// What the fuzz targets share: the input written to a file of the name a loader expects (the
// mesh, measurement and checkpoint loaders read files), and the source folder for fixtures.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

namespace dibble::fuzz {

// One file per process (fuzzers may run several jobs at once), rewritten for each input.
inline std::string write_input(const uint8_t* data, size_t size, const std::string& ext) {
  const std::string path = "/tmp/dibble_fuzz_" + std::to_string(::getpid()) + ext;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace dibble::fuzz
