// Fuzz target: the mesh loader (assimp import, our triangle checks, welding, degenerate
// triangles). The first byte picks the format (STL, OBJ, PLY, OFF, glTF), the rest is the file.
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExt[] = {".stl", ".obj", ".ply", ".off", ".gltf"};
  const std::string path = dibble::fuzz::write_input(data + 1, size - 1, kExt[data[0] % 5]);
  try {
    dibble::dem::MeshLoadReport report;
    dibble::dem::load_mesh(path, {}, &report);
  } catch (const std::exception&) {
  }
  return 0;
}
