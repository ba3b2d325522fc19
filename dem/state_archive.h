#pragma once
// A checkpoint's contents: named arrays (doubles, integers, bytes, text) that every stateful part
// of a run (particles, neighbour list, bonds, mesh bodies, factories, sensors, the coupling and the
// mechanism) writes and reads back exactly, bit for bit, so a continued run repeats the
// uninterrupted one. Stored as an HDF5 file with one dataset per key ("dem/particles/x" becomes
// the dataset x in group dem/particles), readable with h5py. save() writes a temporary file and
// renames it, so a crash while saving never leaves a truncated checkpoint behind. load() refuses a
// damaged file (a dataset of another size than its index says, a checksum that differs) with a
// message naming it, before anything reads out of bounds.
#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "vec.h"

namespace dibble::dem {

class StateArchive {
 public:
  enum class Type : char { F64 = 'd', I64 = 'l', I32 = 'i', U32 = 'u', U8 = 'b', Text = 's' };

  void put(const std::string& key, const std::vector<double>& v) { raw(key, Type::F64, v.data(), v.size() * 8); }
  void put(const std::string& key, const std::vector<int64_t>& v) { raw(key, Type::I64, v.data(), v.size() * 8); }
  void put(const std::string& key, const std::vector<int32_t>& v) { raw(key, Type::I32, v.data(), v.size() * 4); }
  void put(const std::string& key, const std::vector<uint32_t>& v) { raw(key, Type::U32, v.data(), v.size() * 4); }
  void put(const std::string& key, const std::vector<uint8_t>& v) { raw(key, Type::U8, v.data(), v.size()); }
  void put(const std::string& key, const std::vector<Vec3>& v) { raw(key, Type::F64, v.data(), v.size() * 24); }
  void put_text(const std::string& key, const std::string& s) { raw(key, Type::Text, s.data(), s.size()); }
  void put_double(const std::string& key, double x) { put(key, std::vector<double>{x}); }
  void put_int(const std::string& key, int64_t x) { put(key, std::vector<int64_t>{x}); }
  void put_vec(const std::string& key, const Vec3& x) { put(key, std::vector<double>{x.x(), x.y(), x.z()}); }
  void put_quat(const std::string& key, const Eigen::Quaterniond& q) {
    put(key, std::vector<double>{q.w(), q.x(), q.y(), q.z()});
  }

  bool has(const std::string& key) const { return e_.count(key) > 0; }
  // FNV-1a of every key, type and byte (hex): saved beside the entries, checked by load().
  std::string checksum() const;
  void get(const std::string& key, std::vector<double>& v) const { typed(key, Type::F64, v); }
  void get(const std::string& key, std::vector<int64_t>& v) const { typed(key, Type::I64, v); }
  void get(const std::string& key, std::vector<int32_t>& v) const { typed(key, Type::I32, v); }
  void get(const std::string& key, std::vector<uint32_t>& v) const { typed(key, Type::U32, v); }
  void get(const std::string& key, std::vector<uint8_t>& v) const { typed(key, Type::U8, v); }
  void get(const std::string& key, std::vector<Vec3>& v) const;
  std::string get_text(const std::string& key) const;
  double get_double(const std::string& key) const;
  int64_t get_int(const std::string& key) const;
  Vec3 get_vec(const std::string& key) const;
  Eigen::Quaterniond get_quat(const std::string& key) const;

  // Keys under a prefix ("dem/bodies/"), in order.
  std::vector<std::string> keys(const std::string& prefix = "") const;
  void save(const std::string& path) const;
  static StateArchive load(const std::string& path);
  const std::string& source() const { return source_; }  // the file it was loaded from (for errors)

 private:
  struct Entry {
    Type type = Type::U8;
    std::vector<unsigned char> bytes;
  };
  void raw(const std::string& key, Type t, const void* data, size_t bytes);
  const Entry& entry(const std::string& key, Type t) const;
  template <class T>
  void typed(const std::string& key, Type t, std::vector<T>& v) const {
    const Entry& e = entry(key, t);
    v.resize(e.bytes.size() / sizeof(T));
    if (!v.empty()) std::memcpy(v.data(), e.bytes.data(), e.bytes.size());
  }
  std::map<std::string, Entry> e_;
  std::string source_ = "(in memory)";
};

}  // namespace dibble::dem
