#include "mesh_io.h"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace dibble::dem {

TriMesh load_mesh(const std::string& path, const MeshPlacement& place, MeshLoadReport* report) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error(path + ": mesh file not found");
  if (fs::is_directory(path, ec)) throw std::runtime_error(path + ": is a directory, not a mesh file");
  if (!std::ifstream(path)) throw std::runtime_error(path + ": cannot open the mesh file (permissions?)");
  if (fs::file_size(path, ec) == 0) throw std::runtime_error(path + ": the mesh file is empty");
  Assimp::Importer imp;
  // Node transforms applied (PreTransformVertices) and polygons split into triangles; welding
  // and degenerate triangles are handled by TriMesh::finalize so they can be counted.
  const aiScene* sc = imp.ReadFile(path, aiProcess_Triangulate | aiProcess_PreTransformVertices);
  if (!sc || !sc->mRootNode) throw std::runtime_error(path + ": cannot read the mesh: " + imp.GetErrorString());
  TriMesh m;
  size_t ignored = 0;
  for (unsigned k = 0; k < sc->mNumMeshes; ++k) {
    const aiMesh* am = sc->mMeshes[k];
    const auto base = static_cast<uint32_t>(m.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      m.vertices.push_back({am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z});
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) {
        ++ignored;
        continue;
      }
      m.tris.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
    }
  }
  // NaN or inf coordinates would otherwise reach the welding and be reported as zero-area triangles.
  size_t bad = 0, first_bad = 0;
  for (size_t v = 0; v < m.vertices.size(); ++v)
    if (!m.vertices[v].allFinite() && bad++ == 0) first_bad = v;
  if (bad) {
    const auto& p = m.vertices[first_bad];
    throw std::runtime_error(path + ": " + std::to_string(bad) + " of " + std::to_string(m.vertices.size()) +
                             " vertices have non-finite coordinates (NaN or inf), the first vertex " + std::to_string(first_bad) +
                             " = (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                             "); a mesh file must hold finite coordinates");
  }
  if (m.tris.empty())
    throw std::runtime_error(path + ": the mesh has no triangles" +
                             (ignored ? " (only " + std::to_string(ignored) + " points or lines)" : std::string()));
  m.transform(place.scale, place.axis, place.angle, place.translate);
  const size_t dropped = m.finalize();
  if (m.tris.empty()) throw std::runtime_error(path + ": every triangle of the mesh is degenerate (zero area)");
  if (report) {
    report->triangles = m.size();
    report->dropped = dropped;
    report->ignored = ignored;
    m.bounds(report->lo, report->hi);
  }
  return m;
}

void save_mesh(const TriMesh& m, const std::string& path, bool binary) {
  const std::string ext = std::filesystem::path(path).extension().string();
  std::string fmt;
  if (ext == ".stl") fmt = binary ? "stlb" : "stl";
  else if (ext == ".obj") fmt = "obj";
  else if (ext == ".ply") fmt = binary ? "plyb" : "ply";
  else if (ext == ".gltf") fmt = "gltf2";
  else if (ext == ".glb") fmt = "glb2";
  else throw std::runtime_error(path + ": unknown mesh format '" + ext + "' (use .stl, .obj, .ply, .gltf or .glb)");
  // A one-mesh scene; aiScene's destructor frees what is allocated here with new.
  aiScene sc;
  sc.mRootNode = new aiNode();
  sc.mRootNode->mNumMeshes = 1;
  sc.mRootNode->mMeshes = new unsigned[1]{0};
  sc.mNumMaterials = 1;
  sc.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  sc.mNumMeshes = 1;
  sc.mMeshes = new aiMesh*[1]{new aiMesh()};
  aiMesh* am = sc.mMeshes[0];
  am->mMaterialIndex = 0;
  am->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  // One vertex per triangle corner with the face normal (flat shading): STL is a triangle soup
  // anyway, facet normals come out right in every format, and load_mesh welds the corners again.
  am->mNumVertices = static_cast<unsigned>(3 * m.tris.size());
  am->mVertices = new aiVector3D[am->mNumVertices];
  am->mNormals = new aiVector3D[am->mNumVertices];
  am->mNumFaces = static_cast<unsigned>(m.tris.size());
  am->mFaces = new aiFace[am->mNumFaces];
  auto ai = [](const Vec3& v) {
    return aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()), static_cast<ai_real>(v.z()));
  };
  for (size_t t = 0; t < m.tris.size(); ++t) {
    const Vec3 n = m.normal(t);
    for (int k = 0; k < 3; ++k) am->mVertices[3 * t + k] = ai(m.corner(t, k)), am->mNormals[3 * t + k] = ai(n);
    aiFace& f = am->mFaces[t];
    f.mNumIndices = 3;
    const auto v0 = static_cast<unsigned>(3 * t);
    f.mIndices = new unsigned[3]{v0, v0 + 1, v0 + 2};
  }
  Assimp::Exporter ex;
  if (ex.Export(&sc, fmt, path) != aiReturn_SUCCESS)
    throw std::runtime_error(path + ": cannot write the mesh: " + ex.GetErrorString());
}

}  // namespace dibble::dem
