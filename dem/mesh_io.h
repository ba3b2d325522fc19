#pragma once
// Reading CAD meshes (STL ASCII and binary, OBJ, PLY, glTF and whatever else assimp reads) and
// writing meshes for inspection (STL, OBJ, PLY, glTF), both through assimp.
#include <string>

#include "trimesh.h"

namespace dibble::dem {

// How a loaded mesh is placed: x -> scale * R(axis, angle) x + translate (CAD files are often mm:
// scale 0.001).
struct MeshPlacement {
  double scale = 1.0;
  Vec3 axis = Vec3::UnitZ();
  double angle = 0.0;  // [rad]
  Vec3 translate = Vec3::Zero();
};

struct MeshLoadReport {
  size_t triangles = 0;  // kept
  size_t dropped = 0;    // degenerate triangles dropped (zero area after welding)
  size_t ignored = 0;    // points and lines in the file (not surfaces)
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // bounds after placement [m]
};

// Throws std::runtime_error naming the file and the reason (missing, unreadable, no triangles).
TriMesh load_mesh(const std::string& path, const MeshPlacement& place = {}, MeshLoadReport* report = nullptr);
// Format from the extension: .stl (ASCII; binary with binary = true), .obj, .ply, .gltf, .glb.
// Throws std::runtime_error naming the file and the reason.
void save_mesh(const TriMesh& m, const std::string& path, bool binary = false);

}  // namespace dibble::dem
