#include "h5_writer.h"

#include <hdf5.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "dibble_version.h"

namespace dibble::dem {
namespace {

void check(herr_t e, const char* what) {
  if (e < 0) throw std::runtime_error(std::string("HDF5 error: ") + what);
}

void write_text(hid_t loc, const char* name, const std::string& text) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, text.empty() ? 1 : text.size());
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t ds = H5Dcreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0) throw std::runtime_error(std::string("HDF5: cannot create ") + name);
  check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.empty() ? "" : text.data()), name);
  H5Dclose(ds);
  H5Sclose(space);
  H5Tclose(type);
}

void attr_text(hid_t loc, const char* name, const std::string& text) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, text.empty() ? 1 : text.size());
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, type, text.empty() ? "" : text.data()), name);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}

void attr_double(hid_t loc, const char* name, double v) {
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(loc, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &v), name);
  H5Aclose(a);
  H5Sclose(space);
}

void attr_vector(hid_t loc, const char* name, const double* v, hsize_t n) {
  hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t a = H5Acreate2(loc, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, v), "write attribute");
  H5Aclose(a);
  H5Sclose(space);
}

void write_array(hid_t loc, const char* name, hid_t mem_type, hid_t file_type, const void* data,
                 hsize_t rows, hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  hid_t ds = H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const bool ok = ds >= 0 && (!rows || H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
  if (ds >= 0) H5Dclose(ds);
  H5Sclose(space);
  if (!ok) throw std::runtime_error(std::string("cannot write '") + name + "'");
}

}  // namespace

void hdf5_process_setup() {
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

H5Writer::H5Writer(const std::string& path, const std::string& scenario_text, const std::string& model_text,
                   int threads)
    : path_(path) {
  xdmf_path_ = path.substr(0, path.rfind('.')) + ".xdmf";
  // Errors are reported as messages of ours (naming the file), not HDF5's stack dump on stderr.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0)
    throw std::runtime_error("cannot create results file " + path +
                             " (does its folder exist and is it writable? is the file open in another program, e.g. ParaView?)");
  hid_t meta = H5Gcreate2(file_, "meta", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  attr_text(meta, "program", std::string("dibble ") + DIBBLE_VERSION);
  attr_text(meta, "git", DIBBLE_GIT);
  attr_double(meta, "threads", threads);
  write_text(meta, "scenario", scenario_text);
  write_text(meta, "model", model_text);
  H5Gclose(meta);
  H5Gclose(H5Gcreate2(file_, "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Gclose(H5Gcreate2(file_, "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  flush();
}

H5Writer::~H5Writer() {
  if (file_ >= 0) {
    for (auto& [n, s] : series_) H5Dclose(s.ds);
    H5Fclose(file_);
  }
}

void H5Writer::write_frame(const System& sys) {
  const Particles& p = sys.particles();
  char name[32];
  std::snprintf(name, sizeof name, "frames/%06d", frames());
  hid_t g = H5Gcreate2(file_, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0)
    throw std::runtime_error("results file " + path_ + ": cannot write frame " + std::to_string(frames()) + " at t = " +
                             std::to_string(sys.time()) + " s (disk full?); the frames before it stay readable");
  const hsize_t n = p.size();
  size_t nb = 0;
  try {
    attr_double(g, "time", sys.time());
    write_array(g, "position", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, p.x.data(), n, 3);
    write_array(g, "velocity", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, p.v.data(), n, 3);
    write_array(g, "angular_velocity", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, p.w.data(), n, 3);
    write_array(g, "radius", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, p.r.data(), n, 1);
    write_array(g, "id", H5T_NATIVE_INT64, H5T_STD_I64LE, p.id.data(), n, 1);
    write_array(g, "material", H5T_NATIVE_INT, H5T_STD_I32LE, p.mat.data(), n, 1);
    if (sys.model().has_bonds()) {
      // The bond network: pairs of row indices into this frame's arrays (XDMF Polyline topology).
      const BondList& b = sys.bonds();
      nb = b.size();
      std::vector<int32_t> links(2 * nb);
      for (size_t k = 0; k < nb; ++k) links[2 * k] = int32_t(b.si[k]), links[2 * k + 1] = int32_t(b.sj[k]);
      write_array(g, "bonds", H5T_NATIVE_INT32, H5T_STD_I32LE, links.data(), nb, 2);
      const auto count = b.count_per_particle(n);
      write_array(g, "bond_count", H5T_NATIVE_INT32, H5T_STD_I32LE, count.data(), n, 1);
      has_bonds_ = true;
    }
    if (!sys.mesh_bodies().empty()) write_meshes(g, sys);
  } catch (const std::exception& e) {
    H5Gclose(g);
    throw std::runtime_error("results file " + path_ + ": frame " + std::to_string(frames()) + " at t = " + std::to_string(sys.time()) +
                             " s: " + e.what() + " (disk full?); the frames before it stay readable");
  }
  H5Gclose(g);
  frame_times_.push_back(sys.time());
  frame_counts_.push_back(n);
  frame_bonds_.push_back(nb);
  flush();
  write_xdmf();
}

// Mesh bodies: connectivity once, then per frame the world vertices and the loads averaged
// since the previous frame (the first frame holds the loads of its own step).
void H5Writer::write_meshes(int64_t frame_group, const System& sys) {
  const auto& bodies = sys.mesh_bodies();
  if (mesh_sizes_.empty()) {
    hid_t top = H5Gcreate2(file_, "meshes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (const MeshBody& b : bodies) {
      hid_t bg = H5Gcreate2(top, b.name().c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      const auto& tris = b.mesh().tris;
      std::vector<int32_t> idx;
      std::vector<double> area;
      for (size_t t = 0; t < tris.size(); ++t) {
        for (uint32_t v : tris[t]) idx.push_back(static_cast<int32_t>(v));
        area.push_back(b.area(t));
      }
      write_array(bg, "triangles", H5T_NATIVE_INT32, H5T_STD_I32LE, idx.data(), tris.size(), 3);
      write_array(bg, "area", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, area.data(), tris.size(), 1);
      H5Gclose(bg);
      mesh_sizes_.push_back({b.name(), {b.world_vertices().size(), tris.size()}});
      mesh_marks_.push_back({BodyLoad{}, std::vector<Vec3>(tris.size(), Vec3::Zero()), 0});
    }
    H5Gclose(top);
  }
  hid_t mg = H5Gcreate2(frame_group, "meshes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (size_t k = 0; k < bodies.size() && k < mesh_marks_.size(); ++k) {
    const MeshBody& b = bodies[k];
    MeshMark& mark = mesh_marks_[k];
    hid_t bg = H5Gcreate2(mg, b.name().c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const auto& W = b.world_vertices();
    write_array(bg, "vertices", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, W.data(), W.size(), 3);
    const long steps = b.steps_total - mark.steps;
    const double inv = steps > 0 ? 1.0 / double(steps) : 0.0;
    std::vector<Vec3> force(b.triangles());
    std::vector<double> pressure(b.triangles());
    for (size_t t = 0; t < force.size(); ++t) {
      force[t] = steps > 0 ? Vec3((b.tri_force_total[t] - mark.tri[t]) * inv) : b.tri_force[t];
      pressure[t] = std::fabs(force[t].dot(b.world_normal(t))) / b.area(t);
    }
    write_array(bg, "force", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, force.data(), force.size(), 3);
    write_array(bg, "pressure", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, pressure.data(), pressure.size(), 1);
    const Vec3 f = steps > 0 ? Vec3((b.load_total.force - mark.load.force) * inv) : b.load.force;
    const Vec3 tq = steps > 0 ? Vec3((b.load_total.torque - mark.load.torque) * inv) : b.load.torque;
    const Quat& q = b.orientation();
    const double quat[4] = {q.w(), q.x(), q.y(), q.z()};
    attr_vector(bg, "position", b.position().data(), 3);
    attr_vector(bg, "orientation", quat, 4);
    attr_vector(bg, "force", f.data(), 3);
    attr_vector(bg, "torque", tq.data(), 3);
    H5Gclose(bg);
    mark.load = b.load_total;
    mark.tri = b.tri_force_total;
    mark.steps = b.steps_total;
  }
  H5Gclose(mg);
}

void H5Writer::append_row(const std::string& name, const std::vector<std::string>& columns, double t,
                          const std::vector<double>& row) {
  std::vector<double> data{t};
  data.insert(data.end(), row.begin(), row.end());
  append_rows(name, columns, data);
}

void H5Writer::append_rows(const std::string& name, const std::vector<std::string>& columns,
                           const std::vector<double>& data) {
  const size_t width = columns.size() + 1;
  if (data.empty()) return;
  if (data.size() % width) throw std::logic_error("series " + name + ": data is not whole rows");
  auto it = series_.find(name);
  if (it == series_.end()) {
    hid_t g = H5Gcreate2(file_, ("series/" + name).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    std::string cols = "time [s]";
    for (const auto& c : columns) cols += ";" + c;
    attr_text(g, "columns", cols);
    hsize_t dims[2] = {0, width}, maxd[2] = {H5S_UNLIMITED, width}, chunk[2] = {256, width};
    hid_t space = H5Screate_simple(2, dims, maxd);
    hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(plist, 2, chunk);
    Series s;
    s.ds = H5Dcreate2(g, "data", H5T_IEEE_F64LE, space, H5P_DEFAULT, plist, H5P_DEFAULT);
    s.cols = width;
    H5Pclose(plist);
    H5Sclose(space);
    H5Gclose(g);
    it = series_.emplace(name, s).first;
  }
  Series& s = it->second;
  if (width != s.cols) throw std::logic_error("series width changed: " + name);
  const hsize_t rows = data.size() / width;
  hsize_t newdims[2] = {s.rows + rows, s.cols};
  check(H5Dset_extent(s.ds, newdims), "extend series");
  hid_t fs = H5Dget_space(s.ds);
  hsize_t start[2] = {s.rows, 0}, count[2] = {rows, s.cols};
  H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
  hid_t ms = H5Screate_simple(2, count, nullptr);
  check(H5Dwrite(s.ds, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, data.data()), "write series");
  H5Sclose(ms);
  H5Sclose(fs);
  s.rows += rows;
}

void H5Writer::flush() { H5Fflush(file_, H5F_SCOPE_GLOBAL); }

void H5Writer::close(const std::string& summary) {
  if (file_ < 0) return;
  // The handles are closed even when the summary cannot be written (a full disk): then the error.
  std::string failed;
  hid_t meta = H5Gopen2(file_, "meta", H5P_DEFAULT);
  try {
    write_text(meta, "summary", summary);
  } catch (const std::exception& e) {
    failed = e.what();
  }
  H5Gclose(meta);
  for (auto& [n, s] : series_) H5Dclose(s.ds);
  series_.clear();
  if (H5Fclose(file_) < 0 && failed.empty()) failed = "closing failed";
  file_ = -1;
  if (!failed.empty())
    throw std::runtime_error("results file " + path_ + ": " + failed + " (disk full?); the frames written before stay readable");
}

void H5Writer::write_xdmf() const {
  const std::string h5 = path_.substr(path_.rfind('/') + 1);
  std::ofstream x(xdmf_path_ + ".tmp");
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t k = 0; k < frame_times_.size(); ++k) {
    char g[32];
    std::snprintf(g, sizeof g, "/frames/%06zu", k);
    const size_t n = frame_counts_[k];
    x << "   <Grid Name=\"frame" << k << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << frame_times_[k] << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"" << n
      << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << g
      << "/position</DataItem></Geometry>\n";
    auto attr = [&](const char* name, const char* type, int dim, const char* nt, int prec) {
      x << "    <Attribute Name=\"" << name << "\" AttributeType=\"" << type << "\" Center=\"Node\">"
        << "<DataItem Dimensions=\"" << n << (dim == 3 ? " 3" : "") << "\" NumberType=\"" << nt
        << "\" Precision=\"" << prec << "\" Format=\"HDF\">" << h5 << ":" << g << "/" << name
        << "</DataItem></Attribute>\n";
    };
    attr("velocity", "Vector", 3, "Float", 8);
    attr("angular_velocity", "Vector", 3, "Float", 8);
    attr("radius", "Scalar", 1, "Float", 8);
    attr("id", "Scalar", 1, "Int", 8);
    attr("material", "Scalar", 1, "Int", 4);
    if (has_bonds_) attr("bond_count", "Scalar", 1, "Int", 4);
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n";
  if (has_bonds_) {
    // The bond network as lines between particle centres, one grid per frame.
    x << "  <Grid Name=\"bonds\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (size_t k = 0; k < frame_times_.size(); ++k) {
      char g[32];
      std::snprintf(g, sizeof g, "/frames/%06zu", k);
      const size_t n = frame_counts_[k], nb = frame_bonds_[k];
      x << "   <Grid Name=\"bonds" << k << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << frame_times_[k] << "\"/>\n";
      if (nb)
        x << "    <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" << nb
          << "\"><DataItem Dimensions=\"" << nb << " 2\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5
          << ":" << g << "/bonds</DataItem></Topology>\n";
      else
        x << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"0\"/>\n";
      x << "    <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"" << n
        << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << g
        << "/position</DataItem></Geometry>\n   </Grid>\n";
    }
    x << "  </Grid>\n";
  }
  // Each mesh body as a triangle surface over time, with the per-triangle force and pressure.
  for (const auto& [name, sizes] : mesh_sizes_) {
    const auto [nv, nt] = sizes;
    x << "  <Grid Name=\"mesh_" << name << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (size_t k = 0; k < frame_times_.size(); ++k) {
      char g[32];
      std::snprintf(g, sizeof g, "/frames/%06zu", k);
      const std::string base = h5 + ":" + g + "/meshes/" + name;
      x << "   <Grid Name=\"" << name << k << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << frame_times_[k] << "\"/>\n"
        << "    <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << nt << "\"><DataItem Dimensions=\"" << nt
        << " 3\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5 << ":/meshes/" << name
        << "/triangles</DataItem></Topology>\n"
        << "    <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"" << nv
        << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << base << "/vertices</DataItem></Geometry>\n"
        << "    <Attribute Name=\"force\" AttributeType=\"Vector\" Center=\"Cell\"><DataItem Dimensions=\"" << nt
        << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << base << "/force</DataItem></Attribute>\n"
        << "    <Attribute Name=\"pressure\" AttributeType=\"Scalar\" Center=\"Cell\"><DataItem Dimensions=\"" << nt
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << base << "/pressure</DataItem></Attribute>\n"
        << "   </Grid>\n";
    }
    x << "  </Grid>\n";
  }
  auto broken = series_.find("broken_bonds");
  if (broken != series_.end() && broken->second.rows > 0) {
    // Where bonds broke (all so far), as points with the time and mode (1 tension, 2 shear) of breaking;
    // columns of /series/broken_bonds/data: time, x, y, z, id_i, id_j, mode.
    const size_t m = broken->second.rows, c = broken->second.cols;
    auto column = [&](int first, int count) {
      x << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << m << (count > 1 ? " " + std::to_string(count) : "")
        << "\"><DataItem Dimensions=\"3 2\" Format=\"XML\">0 " << first << " 1 1 " << m << " " << count
        << "</DataItem><DataItem Dimensions=\"" << m << " " << c << "\" NumberType=\"Float\" Precision=\"8\" "
        << "Format=\"HDF\">" << h5 << ":/series/broken_bonds/data</DataItem></DataItem>";
    };
    x << "  <Grid Name=\"broken_bonds\" GridType=\"Uniform\">\n"
      << "   <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << m << "\"/>\n   <Geometry GeometryType=\"XYZ\">";
    column(1, 3);
    x << "</Geometry>\n   <Attribute Name=\"time\" AttributeType=\"Scalar\" Center=\"Node\">";
    column(0, 1);
    x << "</Attribute>\n   <Attribute Name=\"mode\" AttributeType=\"Scalar\" Center=\"Node\">";
    column(6, 1);
    x << "</Attribute>\n  </Grid>\n";
  }
  x << " </Domain>\n</Xdmf>\n";
  x.close();
  // Replaced only by a complete file: a full disk leaves the previous one, not an empty one.
  if (!x) {
    std::remove((xdmf_path_ + ".tmp").c_str());
    throw std::runtime_error("cannot write " + xdmf_path_ + " (disk full?); the previous one is kept");
  }
  std::rename((xdmf_path_ + ".tmp").c_str(), xdmf_path_.c_str());
}

}  // namespace dibble::dem
