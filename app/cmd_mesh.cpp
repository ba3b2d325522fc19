// `dibble mesh export`: writes the mesh bodies of a scenario (or one procedural shape) as STL/OBJ/
// PLY/glTF files for ParaView or CAD; `dibble mesh info`: triangle count and bounds of a file.
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "mesh_io.h"
#include "scenario.h"

namespace dibble::app {

// A scenario holding one procedural shape (or the duckbill's two jaws), with the schema's defaults.
static std::string shape_scenario(const std::string& shape) {
  std::string s =
      "[domain]\nmin = [-1.0, -1.0, -1.0]\nmax = [1.0, 1.0, 1.0]\n"
      "[[materials]]\nname = \"steel\"\ndensity = 7850.0\nshear_modulus = 7e10\npoisson = 0.3\n";
  if (shape == "jaws") {
    for (const char* side : {"front", "rear"})
      s += std::string("[[bodies]]\nname = \"jaw_") + side + "\"\nmaterial = \"steel\"\n[[meshes]]\nname = \"jaw_" +
           side + "\"\nbody = \"jaw_" + side + "\"\ntype = \"jaw\"\nside = \"" + side + "\"\n";
    return s;
  }
  return s + "[[bodies]]\nname = \"" + shape + "\"\nmaterial = \"steel\"\n[[meshes]]\nname = \"" + shape +
         "\"\nbody = \"" + shape + "\"\ntype = \"" + shape + "\"\n";
}

int cmd_mesh_export(const MeshExportOptions& o) {
  Scenario sc = o.shape.empty() ? load_scenario(o.scenario, o.overrides)
                                : load_scenario_text(shape_scenario(o.shape), "shape:" + o.shape, o.overrides);
  for (const auto& n : sc.notes) std::cout << n << "\n";
  if (sc.bodies.empty()) throw std::runtime_error(sc.source + ": the scenario has no [[bodies]] with meshes to export");
  std::filesystem::create_directories(o.out);
  for (const auto& b : sc.bodies) {
    const std::string path = o.out + "/" + b.name + "." + o.format;
    dem::save_mesh(b.mesh, path, o.binary);
    std::cout << "wrote " << path << " (" << b.mesh.size() << " triangles)\n";
  }
  return 0;
}

int cmd_mesh_info(const std::string& file, double scale) {
  dem::MeshPlacement pl;
  pl.scale = scale;
  dem::MeshLoadReport rep;
  const dem::TriMesh m = dem::load_mesh(file, pl, &rep);
  size_t open_edges = 0;
  for (size_t e = 0; e < m.edges.size(); ++e) open_edges += m.edge_tri_start[e + 1] - m.edge_tri_start[e] == 1;
  std::cout << file << ": " << rep.triangles << " triangles, " << m.vertices.size() << " vertices (welded), "
            << open_edges << " boundary edges" << (open_edges ? "" : " (closed)") << "\n  bounds [" << rep.lo.x() << ", "
            << rep.lo.y() << ", " << rep.lo.z() << "] - [" << rep.hi.x() << ", " << rep.hi.y() << ", " << rep.hi.z()
            << "] m (scale " << scale << ")\n";
  if (rep.dropped) std::cout << "  warning: " << rep.dropped << " degenerate triangles (zero area) dropped\n";
  if (rep.ignored) std::cout << "  warning: " << rep.ignored << " points or lines ignored\n";
  return 0;
}

}  // namespace dibble::app
