#pragma once
// Helpers of the tests that run the dibble CLI and read its results files.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

// Dimensions (rows, columns) of a dataset in an open HDF5 file; (0, 0) when it does not exist.
inline std::pair<hsize_t, hsize_t> dims_of(hid_t f, const std::string& name) {
  hsize_t d[2] = {0, 0};
  if (H5Lexists(f, name.substr(0, name.rfind('/')).c_str(), H5P_DEFAULT) <= 0 || H5Lexists(f, name.c_str(), H5P_DEFAULT) <= 0)
    return {0, 0};
  hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  hid_t sp = H5Dget_space(ds);
  H5Sget_simple_extent_dims(sp, d, nullptr);
  H5Sclose(sp);
  H5Dclose(ds);
  return {d[0], d[1]};
}

// A fresh, empty directory under the system's temp directory.
inline std::string fresh_dir(const std::string& name) {
  const std::string dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Runs the dibble CLI with `args`, output into DIR/log.txt; returns the exit status. The
// environment's DIBBLE_TEST_CLI, when set, names another binary (a copy, while the build goes on).
// How many entries a folder holds (0 when it does not exist).
inline size_t entries(const std::string& folder) {
  if (!std::filesystem::exists(folder)) return 0;
  size_t n = 0;
  for ([[maybe_unused]] const auto& f : std::filesystem::directory_iterator(folder)) ++n;
  return n;
}

inline int run_cli(const std::string& dir, const std::string& args) {
  const char* other = std::getenv("DIBBLE_TEST_CLI");
  const std::string cmd = std::string(other ? other : DIBBLE_CLI) + " " + args + " > " + dir + "/log.txt 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A whole dataset of a file as doubles; a missing file or dataset fails the test (and gives empty).
inline std::vector<double> file_dataset(const std::string& file, const std::string& name) {
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  std::vector<double> v;
  if (f < 0) return v;
  hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(ds, 0) << file << ": " << name;
  if (ds >= 0) {
    hid_t sp = H5Dget_space(ds);
    v.resize(H5Sget_simple_extent_npoints(sp));
    H5Sclose(sp);
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
  }
  H5Fclose(f);
  return v;
}

// A whole dataset as doubles (empty when it does not exist).
inline std::vector<double> read_doubles(hid_t f, const std::string& name) {
  const auto d = dims_of(f, name);
  std::vector<double> v(d.first * (d.second ? d.second : 1));
  if (v.empty()) return v;
  hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Dclose(ds);
  return v;
}
