#pragma once
// Files a later command reads (tables, summaries, markers) are written whole or not at all:
// the text goes to PATH.partial, is flushed, and is renamed over PATH (rename is atomic on one
// file system). A crash, a Ctrl-C or a full disk leaves the old file or none, never half a table.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dibble {

inline void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot create the file (does its folder exist and is it writable?)");
    out << text;
    if (!out.flush()) {
      out.close();
      std::remove(partial.c_str());
      throw std::runtime_error(path + ": cannot write the file (disk full?)");
    }
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) {
    std::remove(partial.c_str());
    throw std::runtime_error(path + ": cannot replace the file with its new contents");
  }
}

// A table built line by line and written with write_file_atomically at commit() (which may be
// called again as rows are added: each call replaces the file with all the rows so far).
class AtomicFileStream : public std::ostringstream {
 public:
  explicit AtomicFileStream(std::string path) : path_(std::move(path)) {}
  void commit() { write_file_atomically(path_, str()); }

 private:
  std::string path_;
};

}  // namespace dibble
