#include "h5_reader.h"

#include <hdf5.h>

#include <sstream>
#include <stdexcept>

namespace dibble::dem {

int SeriesData::column(const std::string& name) const {
  for (size_t c = 0; c < columns.size(); ++c) {
    const std::string& col = columns[c];
    if (col == name || col.substr(0, col.find(" [")) == name) return static_cast<int>(c);
  }
  return -1;
}

std::vector<double> SeriesData::column_values(int col) const {
  std::vector<double> v(rows());
  for (size_t r = 0; r < v.size(); ++r) v[r] = at(r, col);
  return v;
}

H5Reader::H5Reader(const std::string& path) : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw std::runtime_error(path + ": cannot open as an HDF5 results file");
}

H5Reader::~H5Reader() {
  if (file_ >= 0) H5Fclose(file_);
}

bool H5Reader::has(const std::string& object) const {
  std::string at;
  std::istringstream parts(object);
  std::string p;
  while (std::getline(parts, p, '/')) {
    at += (at.empty() ? "" : "/") + p;
    if (H5Lexists(file_, at.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

static herr_t collect(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->push_back(name);
  return 0;
}

std::vector<std::string> H5Reader::series_names() const {
  std::vector<std::string> names;
  if (!has("series")) return names;
  hid_t g = H5Gopen2(file_, "series", H5P_DEFAULT);
  H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names);
  H5Gclose(g);
  return names;
}

SeriesData H5Reader::series(const std::string& name) const {
  const std::string g = "series/" + name;
  if (!has(g + "/data")) throw std::runtime_error(path_ + ": no series '" + name + "'");
  SeriesData s;
  hid_t grp = H5Gopen2(file_, g.c_str(), H5P_DEFAULT);
  hid_t a = H5Aopen(grp, "columns", H5P_DEFAULT);
  hid_t t = H5Aget_type(a);
  std::string cols(H5Tget_size(t), '\0');
  H5Aread(a, t, cols.data());
  H5Tclose(t);
  H5Aclose(a);
  H5Gclose(grp);
  cols.resize(cols.find('\0') == std::string::npos ? cols.size() : cols.find('\0'));
  std::istringstream cs(cols);
  for (std::string c; std::getline(cs, c, ';');) s.columns.push_back(c);
  hid_t ds = H5Dopen2(file_, (g + "/data").c_str(), H5P_DEFAULT);
  hid_t sp = H5Dget_space(ds);
  hsize_t d[2] = {0, 0};
  H5Sget_simple_extent_dims(sp, d, nullptr);
  H5Sclose(sp);
  s.data.resize(d[0] * d[1]);
  if (d[1] != s.columns.size()) s.columns.resize(d[1], "?");
  if (!s.data.empty()) H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data.data());
  H5Dclose(ds);
  return s;
}

std::string H5Reader::text(const std::string& dataset) const {
  if (!has(dataset)) return "";
  hid_t ds = H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT);
  hid_t t = H5Dget_type(ds);
  std::string s(H5Tget_size(t), '\0');
  H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data());
  H5Tclose(t);
  H5Dclose(ds);
  return s.substr(0, s.find('\0'));
}

}  // namespace dibble::dem
