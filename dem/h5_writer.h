#pragma once
// One HDF5 file per run, plus an XDMF file beside it that ParaView opens directly.
// Layout:  /meta          attributes: program version, git, threads; datasets: scenario (text),
//                          model (effects with parameter values, text), summary (text, at close)
//          /frames/NNNNNN  position, velocity, angular_velocity (N x 3), radius, id, material;
//                          attribute time [s]
//                          with bonds also: bonds (M x 2 row indices), bond_count (N)
//                          with mesh bodies also: meshes/BODY/{vertices (V x 3, world), force
//                          (T x 3: force on each triangle averaged since the previous frame),
//                          pressure (T: |force . normal| / area)}, attributes position,
//                          orientation (w x y z), force, torque (body, averaged likewise)
//          /meshes/BODY    triangles (T x 3 vertex indices), area (T), reference_point
//          /series/NAME    data (rows x columns, appended), attribute columns ("name [unit]");
//                          broken_bonds: one row per broken bond (time, x, y, z, id_i, id_j, mode)
// Every frame and every series flush ends with H5Fflush, so the file is readable after a crash.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "system.h"

namespace dibble::dem {

// Call first in main(): HDF5 then installs no exit-time cleanup. After a write fails (a full disk)
// HDF5 keeps a half-closed file that its exit handler crashed on (SIGSEGV after a clean message);
// every file of ours is closed (or flushed frame by frame) before exit, so nothing is lost.
void hdf5_process_setup();


class H5Writer {
 public:
  H5Writer(const std::string& path, const std::string& scenario_text, const std::string& model_text,
           int threads);
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  void write_frame(const System& sys);
  // Appends (t, row...) to /series/NAME/data; creates it on first use.
  void append_row(const std::string& series, const std::vector<std::string>& columns, double t,
                  const std::vector<double>& row);
  // Appends several rows at once (one HDF5 extent change): data holds rows x (1 + columns) values,
  // each row starting with its time.
  void append_rows(const std::string& series, const std::vector<std::string>& columns,
                   const std::vector<double>& data);
  void flush();
  void close(const std::string& summary);
  int frames() const { return static_cast<int>(frame_times_.size()); }
  const std::string& path() const { return path_; }

 private:
  void write_xdmf() const;
  struct Series {
    int64_t ds = -1;
    size_t rows = 0, cols = 0;
  };
  std::string path_, xdmf_path_;
  int64_t file_ = -1;
  std::vector<double> frame_times_;
  std::vector<size_t> frame_counts_;
  std::vector<size_t> frame_bonds_;
  bool has_bonds_ = false;
  void write_meshes(int64_t frame_group, const System& sys);
  struct MeshMark {  // a body's load sums at the previous frame (for averages between frames)
    BodyLoad load;
    std::vector<Vec3> tri;
    long steps = 0;
  };
  std::vector<MeshMark> mesh_marks_;
  std::vector<std::pair<std::string, std::pair<size_t, size_t>>> mesh_sizes_;  // name, (vertices, triangles)
  std::map<std::string, Series> series_;
};

}  // namespace dibble::dem
