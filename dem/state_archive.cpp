#include "state_archive.h"

#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

namespace dibble::dem {
namespace {

struct H5Types {
  hid_t mem, file;
};

H5Types h5_types(StateArchive::Type t) {
  switch (t) {
    case StateArchive::Type::F64: return {H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE};
    case StateArchive::Type::I64: return {H5T_NATIVE_INT64, H5T_STD_I64LE};
    case StateArchive::Type::I32: return {H5T_NATIVE_INT32, H5T_STD_I32LE};
    case StateArchive::Type::U32: return {H5T_NATIVE_UINT32, H5T_STD_U32LE};
    default: return {H5T_NATIVE_UINT8, H5T_STD_U8LE};
  }
}

size_t elem_size(StateArchive::Type t) {
  switch (t) {
    case StateArchive::Type::F64:
    case StateArchive::Type::I64: return 8;
    case StateArchive::Type::I32:
    case StateArchive::Type::U32: return 4;
    default: return 1;
  }
}

std::runtime_error fail(const std::string& path, const std::string& what) {
  return std::runtime_error("checkpoint " + path + ": " + what);
}

}  // namespace

void StateArchive::raw(const std::string& key, Type t, const void* data, size_t bytes) {
  Entry& e = e_[key];
  e.type = t;
  e.bytes.resize(bytes);
  if (bytes) std::memcpy(e.bytes.data(), data, bytes);
}

const StateArchive::Entry& StateArchive::entry(const std::string& key, Type t) const {
  auto it = e_.find(key);
  if (it == e_.end()) throw fail(source_, "missing '" + key + "' (written by another dibble version, or not a checkpoint)");
  if (it->second.type != t) throw fail(source_, "'" + key + "' has another type than expected");
  return it->second;
}

void StateArchive::get(const std::string& key, std::vector<Vec3>& v) const {
  const Entry& e = entry(key, Type::F64);
  if (e.bytes.size() % 24) throw fail(source_, "'" + key + "' is not a list of 3-vectors");
  v.resize(e.bytes.size() / 24);
  if (!v.empty()) std::memcpy(v.data(), e.bytes.data(), e.bytes.size());
}

std::string StateArchive::get_text(const std::string& key) const {
  const Entry& e = entry(key, Type::Text);
  return std::string(e.bytes.begin(), e.bytes.end());
}

double StateArchive::get_double(const std::string& key) const {
  std::vector<double> v;
  get(key, v);
  if (v.size() != 1) throw fail(source_, "'" + key + "' is not one number");
  return v[0];
}

int64_t StateArchive::get_int(const std::string& key) const {
  std::vector<int64_t> v;
  get(key, v);
  if (v.size() != 1) throw fail(source_, "'" + key + "' is not one integer");
  return v[0];
}

Vec3 StateArchive::get_vec(const std::string& key) const {
  std::vector<double> v;
  get(key, v);
  if (v.size() != 3) throw fail(source_, "'" + key + "' is not a 3-vector");
  return {v[0], v[1], v[2]};
}

Eigen::Quaterniond StateArchive::get_quat(const std::string& key) const {
  std::vector<double> v;
  get(key, v);
  if (v.size() != 4) throw fail(source_, "'" + key + "' is not a quaternion");
  return {v[0], v[1], v[2], v[3]};
}

std::vector<std::string> StateArchive::keys(const std::string& prefix) const {
  std::vector<std::string> k;
  for (auto it = e_.lower_bound(prefix); it != e_.end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it)
    k.push_back(it->first);
  return k;
}

std::string StateArchive::checksum() const {
  // FNV-1a, 64 bit (Fowler, Noll, Vo; IETF draft-eastlake-fnv), over every key, type and byte.
  uint64_t h = 0xcbf29ce484222325ull;
  auto add = [&](const void* p, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(p)[i]) * 0x100000001b3ull;
  };
  for (const auto& [key, e] : e_) {
    add(key.data(), key.size() + 1);
    add(&e.type, 1);
    add(e.bytes.data(), e.bytes.size());
  }
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

// Layout: one dataset per key (groups from the key's slashes) and /index, a text listing
// "key<TAB>type<TAB>bytes" per line, so reading needs no traversal of the file.
void StateArchive::save(const std::string& path) const {
  const std::string tmp = path + ".partial";
  hid_t f = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) {
    std::remove(tmp.c_str());
    throw fail(path, "cannot create the file (does its folder exist, is it writable, is the disk full?)");
  }
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  std::ostringstream index;
  bool ok = true;
  auto write = [&](const std::string& name, hid_t mem, hid_t file, const void* data, hsize_t n) {
    hid_t space = n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_NULL);
    hid_t ds = H5Dcreate2(f, name.c_str(), file, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    ok = ok && ds >= 0 && (n == 0 || H5Dwrite(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
    if (ds >= 0) H5Dclose(ds);
    H5Sclose(space);
  };
  for (const auto& [key, e] : e_) {
    index << key << '\t' << static_cast<char>(e.type) << '\t' << e.bytes.size() << '\n';
    if (e.type == Type::Text) {
      write(key, H5T_NATIVE_CHAR, H5T_STD_I8LE, e.bytes.data(), e.bytes.size());
    } else {
      const H5Types t = h5_types(e.type);
      write(key, t.mem, t.file, e.bytes.data(), e.bytes.size() / elem_size(e.type));
    }
  }
  const std::string idx = index.str(), sum = checksum();
  write("index", H5T_NATIVE_CHAR, H5T_STD_I8LE, idx.data(), idx.size());
  write("checksum", H5T_NATIVE_CHAR, H5T_STD_I8LE, sum.data(), sum.size());
  H5Pclose(lcpl);
  ok = H5Fclose(f) >= 0 && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    throw fail(path, "writing failed (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

StateArchive StateArchive::load(const std::string& path) {
  if (!std::filesystem::exists(path)) throw fail(path, "no such file");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw fail(path, "not an HDF5 file");
  StateArchive a;
  a.source_ = path;
  auto read = [&](const std::string& name, hid_t mem, size_t bytes, Entry& e) {
    e.bytes.resize(bytes);
    hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    if (ds < 0) {
      H5Fclose(f);
      throw fail(path, "missing dataset '" + name + "' (not a dibble checkpoint?)");
    }
    // The dataset must hold what the index says, no more, no less: HDF5 reads the whole dataset
    // into the buffer sized from the index.
    hid_t sp = H5Dget_space(ds);
    const hssize_t points = H5Sget_simple_extent_type(sp) == H5S_NULL ? 0 : H5Sget_simple_extent_npoints(sp);
    H5Sclose(sp);
    if (points < 0 || static_cast<size_t>(points) * elem_size(e.type) != bytes) {
      H5Dclose(ds);
      H5Fclose(f);
      throw fail(path, "damaged: '" + name + "' holds " + std::to_string(points) + " values where its index says " +
                           std::to_string(bytes / std::max<size_t>(elem_size(e.type), 1)));
    }
    const herr_t r = bytes ? H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, e.bytes.data()) : 0;
    H5Dclose(ds);
    if (r < 0) {
      H5Fclose(f);
      throw fail(path, "cannot read '" + name + "'");
    }
  };
  Entry idx;
  hid_t ds = H5Dopen2(f, "index", H5P_DEFAULT);
  if (ds < 0) {
    H5Fclose(f);
    throw fail(path, "no /index: not a dibble checkpoint");
  }
  hid_t space = H5Dget_space(ds);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  H5Sclose(space);
  H5Dclose(ds);
  read("index", H5T_NATIVE_CHAR, static_cast<size_t>(n), idx);
  std::istringstream lines(std::string(idx.bytes.begin(), idx.bytes.end()));
  std::string line;
  while (std::getline(lines, line)) {
    const auto t1 = line.find('\t'), t2 = line.rfind('\t');
    if (t1 == std::string::npos || t2 == t1) throw fail(path, "bad index line '" + line + "'");
    const std::string key = line.substr(0, t1);
    const char type = line[t1 + 1];
    if (std::string("dliubs").find(type) == std::string::npos || t2 != t1 + 2 || line.find_first_not_of("0123456789", t2 + 1) != std::string::npos ||
        t2 + 1 == line.size() || line.size() - t2 - 1 > 18) {  // > 18 digits: past any file, and past stoull
      H5Fclose(f);
      throw fail(path, "damaged: bad index line '" + line + "'");
    }
    Entry& e = a.e_[key];
    e.type = static_cast<Type>(type);
    const size_t bytes = std::stoull(line.substr(t2 + 1));
    read(key, e.type == Type::Text ? H5T_NATIVE_CHAR : h5_types(e.type).mem, bytes, e);
  }
  // The checksum over every entry (written since issue #16; older checkpoints have none).
  Entry sum;
  if (H5Lexists(f, "checksum", H5P_DEFAULT) > 0) {
    sum.type = Type::Text;
    hid_t cs = H5Dopen2(f, "checksum", H5P_DEFAULT);
    hid_t sp = H5Dget_space(cs);
    const hssize_t m = H5Sget_simple_extent_npoints(sp);
    H5Sclose(sp);
    H5Dclose(cs);
    read("checksum", H5T_NATIVE_CHAR, m > 0 && m < 64 ? static_cast<size_t>(m) : 0, sum);
    const std::string stored(sum.bytes.begin(), sum.bytes.end()), now = a.checksum();
    if (stored != now) {
      H5Fclose(f);
      throw fail(path, "damaged: its checksum is " + now + ", it was written with " + stored);
    }
  }
  H5Fclose(f);
  return a;
}

}  // namespace dibble::dem
