#pragma once
// Reading a results file written by H5Writer: its series (columns by name) and text datasets.
// Used by the sweep's comparison table and the model-vs-measurement tools.
#include <string>
#include <vector>

namespace dibble::dem {

struct SeriesData {
  std::vector<std::string> columns;  // "time [s]" first, then "name [unit]"
  std::vector<double> data;          // rows x columns
  size_t rows() const { return columns.empty() ? 0 : data.size() / columns.size(); }
  // Index of the column whose name (with or without its unit) is `name`; -1 when absent.
  int column(const std::string& name) const;
  double at(size_t row, int col) const { return data[row * columns.size() + col]; }
  std::vector<double> column_values(int col) const;
};

class H5Reader {
 public:
  explicit H5Reader(const std::string& path);  // throws naming the file when it cannot be read
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  bool has(const std::string& object) const;  // e.g. "series/mechanism"
  std::vector<std::string> series_names() const;
  SeriesData series(const std::string& name) const;  // throws naming the file and series when absent
  std::string text(const std::string& dataset) const;  // e.g. "meta/summary"; "" when absent
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  long long file_ = -1;
};

}  // namespace dibble::dem
