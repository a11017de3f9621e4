#include "ecs/io/h5.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numeric>

namespace densus::h5 {
namespace {

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw Error("HDF5: " + what);
  return id;
}

Handle make_dataset(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
                    const std::vector<hsize_t>& maxdims, const std::vector<hsize_t>& chunk, bool deflate = false) {
  Handle space(check(H5Screate_simple(int(dims.size()), dims.data(), maxdims.empty() ? nullptr : maxdims.data()),
                     "dataspace " + name),
               H5Sclose);
  Handle plist(check(H5Pcreate(H5P_DATASET_CREATE), "plist"), H5Pclose);
  if (!chunk.empty()) check(H5Pset_chunk(plist.id(), int(chunk.size()), chunk.data()), "chunk " + name);
  if (deflate) {
    check(H5Pset_shuffle(plist.id()), "shuffle filter " + name);
    check(H5Pset_deflate(plist.id(), 4), "deflate filter " + name);
  }
  return Handle(check(H5Dcreate2(loc, name.c_str(), type, space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT),
                      "create dataset " + name),
                H5Dclose);
}

template <class T>
std::vector<T> read_all(hid_t loc, const std::string& name, hid_t type, std::vector<hsize_t>* dims) {
  Handle d(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "open dataset " + name), H5Dclose);
  Handle space(check(H5Dget_space(d.id()), "dataspace of " + name), H5Sclose);
  const int rank = int(check(H5Sget_simple_extent_ndims(space.id()), "rank of " + name));
  std::vector<hsize_t> ext(rank);
  check(H5Sget_simple_extent_dims(space.id(), ext.data(), nullptr), "extent of " + name);
  const hsize_t count = std::accumulate(ext.begin(), ext.end(), hsize_t(1), std::multiplies<>());
  std::vector<T> out(count);
  if (count) check(H5Dread(d.id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "read " + name);
  if (dims) *dims = ext;
  return out;
}

Handle open_attr_for_write(hid_t obj, const std::string& name, hid_t type, hid_t space) {
  if (check(H5Aexists(obj, name.c_str()), "attribute " + name) > 0)
    check(H5Adelete(obj, name.c_str()), "replace attribute " + name);
  return Handle(check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), "attribute " + name),
                H5Aclose);
}

}  // namespace

Handle create_file(const std::string& path) {
  // No raw-data chunk cache: densus only appends to the files it creates (a frame is one chunk, written whole
  // and never read back by the writer), and HDF5's default 1 MiB cache per dataset kept every written frame
  // chunk in memory until it was full: resident memory grew with the frames written (bench/RESULTS.md,
  // Reliability IV).
  Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), "file access plist"), H5Pclose);
  check(H5Pset_cache(fapl.id(), 0, 0, 0, 1.0), "chunk cache of " + path);
  errno = 0;
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id());
  if (id < 0) {
    const int err = errno;
    throw Error("HDF5: cannot create " + path + (err ? std::string(": ") + std::strerror(err) : ""));
  }
  return Handle(id, H5Fclose);
}

Handle open_file(const std::string& path) {
  return Handle(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "cannot open " + path), H5Fclose);
}

namespace {
std::string file_name(hid_t file) {
  const ssize_t n = H5Fget_name(file, nullptr, 0);
  if (n <= 0) return "run file";
  std::string s(std::size_t(n) + 1, '\0');
  H5Fget_name(file, s.data(), s.size());
  s.resize(std::size_t(n));
  return s;
}
// errno after a failed HDF5 write is the system call's (the sec2 driver calls write/pwrite directly).
std::string cannot_write(const std::string& path, int err) {
  return "cannot write " + path + ": " + (err ? std::strerror(err) : "HDF5 error");
}
}  // namespace

void flush(hid_t file) {
  errno = 0;
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) {
    const int err = errno;
    throw Error(cannot_write(file_name(file), err));
  }
  // HDF5 keeps freed blocks on its own free lists for reuse, per block size; the pair tables change size at
  // every snapshot, so the lists grew with the snapshots written. Returned to the allocator here (once per
  // flush: per snapshot, not per step).
  H5garbage_collect();
}

void close(Handle& file, const std::string& path) {
  if (!file) return;
  const hid_t id = file.release();  // never closed twice, whatever H5Fclose says (a failed close left to HDF5's exit
                    // handler crashed in H5F__close_cb)
  errno = 0;
  if (H5Fclose(id) < 0) {
    const int err = errno;
    throw Error(cannot_write(path, err));
  }
}

void ensure_space(const std::string& file, std::size_t bytes) {
  std::string dir = std::filesystem::path(file).parent_path().string();
  struct statvfs fs {};
  if (::statvfs(dir.empty() ? "." : dir.c_str(), &fs) != 0) return;  // unknown: the write itself is checked
  const unsigned long long avail = (unsigned long long)fs.f_bavail * fs.f_frsize;
  if (avail >= bytes) return;
  throw Error("cannot write " + file + ": " + std::strerror(ENOSPC) + " (" + std::to_string(avail) +
              " bytes free, the next write needs about " + std::to_string(bytes) + "; nothing of it was written)");
}

void commit_file(const std::string& tmp, const std::string& path) {
  auto fail = [&](const std::string& what) { throw Error(what + ": " + std::strerror(errno)); };
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd < 0) fail("cannot open " + tmp);
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    errno = err;
    fail("cannot write " + tmp);
  }
  ::close(fd);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename " + tmp + " to " + path);
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {  // makes the rename durable; the rename itself is already atomic
    ::fsync(dfd);
    ::close(dfd);
  }
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp") { file_ = create_file(tmp_); }

AtomicFile::~AtomicFile() {
  if (!file_) return;
  file_.reset();
  std::remove(tmp_.c_str());
}

void AtomicFile::commit() {
  close(file_, tmp_);
  commit_file(tmp_, path_);
}

bool exists(hid_t loc, const std::string& path) {
  std::size_t at = 0;
  while (true) {
    at = path.find('/', at + 1);
    const std::string part = path.substr(0, at);
    if (!part.empty() && part != "/" && check(H5Lexists(loc, part.c_str(), H5P_DEFAULT), "look up " + part) == 0)
      return false;
    if (at == std::string::npos) return true;
  }
}

Handle group(hid_t loc, const std::string& path) {
  if (exists(loc, path)) return Handle(check(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), "open group " + path), H5Gclose);
  Handle lcpl(check(H5Pcreate(H5P_LINK_CREATE), "plist"), H5Pclose);
  check(H5Pset_create_intermediate_group(lcpl.id(), 1), "plist");
  return Handle(check(H5Gcreate2(loc, path.c_str(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), "create group " + path),
                H5Gclose);
}

void remove(hid_t loc, const std::string& path) {
  if (exists(loc, path)) check(H5Ldelete(loc, path.c_str(), H5P_DEFAULT), "delete " + path);
}

std::vector<std::string> children(hid_t g) {
  std::vector<std::string> out;
  hsize_t at = 0;
  auto add = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
  };
  check(H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, &at, add, &out), "list group members");
  return out;
}

void attr(hid_t obj, const std::string& name, const std::string& value) {
  Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  check(H5Tset_size(type.id(), std::max<std::size_t>(value.size(), 1)), "string type");
  check(H5Tset_strpad(type.id(), H5T_STR_NULLPAD), "string type");
  Handle space(check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
  Handle a = open_attr_for_write(obj, name, type.id(), space.id());
  std::string buf = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(a.id(), type.id(), buf.data()), "write attribute " + name);
}

void attr(hid_t obj, const std::string& name, const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  std::string buf(width * values.size(), '\0');
  for (std::size_t k = 0; k < values.size(); ++k) buf.replace(k * width, values[k].size(), values[k]);
  Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  check(H5Tset_size(type.id(), width), "string type");
  check(H5Tset_strpad(type.id(), H5T_STR_NULLPAD), "string type");
  const hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"), H5Sclose);
  Handle a = open_attr_for_write(obj, name, type.id(), space.id());
  check(H5Awrite(a.id(), type.id(), buf.data()), "write attribute " + name);
}

void attr(hid_t obj, const std::string& name, const std::vector<double>& values) {
  const hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"), H5Sclose);
  Handle a = open_attr_for_write(obj, name, H5T_NATIVE_DOUBLE, space.id());
  check(H5Awrite(a.id(), H5T_NATIVE_DOUBLE, values.data()), "write attribute " + name);
}

void attr(hid_t obj, const std::string& name, double value) {
  Handle space(check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
  Handle a = open_attr_for_write(obj, name, H5T_NATIVE_DOUBLE, space.id());
  check(H5Awrite(a.id(), H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
}

void attr(hid_t obj, const std::string& name, int64_t value) {
  Handle space(check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
  Handle a = open_attr_for_write(obj, name, H5T_NATIVE_INT64, space.id());
  check(H5Awrite(a.id(), H5T_NATIVE_INT64, &value), "write attribute " + name);
}

std::string attr_string(hid_t obj, const std::string& name) {
  Handle a(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "no attribute " + name), H5Aclose);
  Handle type(check(H5Aget_type(a.id()), "type of attribute " + name), H5Tclose);
  if (check(H5Tis_variable_str(type.id()), "type of attribute " + name) > 0) {
    char* s = nullptr;
    Handle mem(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
    check(H5Tset_size(mem.id(), H5T_VARIABLE), "string type");
    check(H5Aread(a.id(), mem.id(), &s), "read attribute " + name);
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  const std::size_t size = H5Tget_size(type.id());
  if (size == 0) throw Error("HDF5: size of attribute " + name);
  std::string buf(size, '\0');
  check(H5Aread(a.id(), type.id(), buf.data()), "read attribute " + name);
  return buf.substr(0, buf.find('\0'));
}

double attr_double(hid_t obj, const std::string& name) {
  Handle a(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "no attribute " + name), H5Aclose);
  double v = 0;
  check(H5Aread(a.id(), H5T_NATIVE_DOUBLE, &v), "read attribute " + name);
  return v;
}

int64_t attr_int(hid_t obj, const std::string& name) {
  Handle a(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "no attribute " + name), H5Aclose);
  int64_t v = 0;
  check(H5Aread(a.id(), H5T_NATIVE_INT64, &v), "read attribute " + name);
  return v;
}

namespace {
// 64 KiB chunks of whole rows along the first axis (none for an empty dataset: a chunk must not be 0).
std::vector<hsize_t> row_chunks(const std::vector<hsize_t>& dims, bool compressed) {
  if (!compressed || dims.empty() || dims[0] == 0) return {};
  hsize_t row = 1;
  for (std::size_t k = 1; k < dims.size(); ++k) row *= std::max<hsize_t>(dims[k], 1);
  std::vector<hsize_t> c(dims);
  c[0] = std::min(dims[0], std::max<hsize_t>(1, 8192 / row));
  for (std::size_t k = 1; k < c.size(); ++k) c[k] = std::max<hsize_t>(c[k], 1);
  return c;
}
}  // namespace

void write(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims, const double* data, bool compressed) {
  const auto chunk = row_chunks(dims, compressed);
  Handle d = make_dataset(loc, name, H5T_NATIVE_DOUBLE, dims, {}, chunk, !chunk.empty());
  check(H5Dwrite(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write " + name);
}

void write(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims, const int64_t* data, bool compressed) {
  const auto chunk = row_chunks(dims, compressed);
  Handle d = make_dataset(loc, name, H5T_NATIVE_INT64, dims, {}, chunk, !chunk.empty());
  check(H5Dwrite(d.id(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write " + name);
}

std::vector<double> read_double(hid_t loc, const std::string& name, std::vector<hsize_t>* dims) {
  return read_all<double>(loc, name, H5T_NATIVE_DOUBLE, dims);
}

std::vector<int64_t> read_int(hid_t loc, const std::string& name, std::vector<hsize_t>* dims) {
  return read_all<int64_t>(loc, name, H5T_NATIVE_INT64, dims);
}

Series::Series(hid_t parent, const std::string& name, std::vector<hsize_t> frame_dims, bool integer)
    : dims_(std::move(frame_dims)), integer_(integer) {
  group_ = group(parent, name);
  const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk1 = 256;
  step_ = make_dataset(group_.id(), "step", H5T_NATIVE_INT64, {zero}, {unlimited}, {chunk1});
  time_ = make_dataset(group_.id(), "time", H5T_NATIVE_DOUBLE, {zero}, {unlimited}, {chunk1});
  std::vector<hsize_t> d{0}, m{H5S_UNLIMITED}, c{1};
  for (hsize_t x : dims_) {
    d.push_back(x);
    m.push_back(x);
    c.push_back(std::max<hsize_t>(x, 1));
  }
  // Scalar observables: many frames per chunk. Particle frames: one frame per chunk, so that an append never
  // rewrites (and moves: a compressed chunk that grows is reallocated) a chunk holding earlier frames; with
  // several frames per chunk a kill mid-append lost up to 13 earlier flushed frames (tools/crash-test).
  if (dims_.empty()) c[0] = 256;
  // frames (not the scalar observables) compressed: shuffle + deflate
  value_ = make_dataset(group_.id(), "value", integer_ ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE, d, m, c, !dims_.empty());
}

void Series::append_many(std::size_t count, const int64_t* steps, const double* times, const void* frames) {
  if (count == 0) return;
  auto extend_write = [&](const Handle& d, hid_t type, const std::vector<hsize_t>& fdims, const void* data) {
    std::vector<hsize_t> ext{n_ + count}, start{n_}, rows{count};
    for (hsize_t x : fdims) {
      ext.push_back(x);
      start.push_back(0);
      rows.push_back(x);
    }
    check(H5Dset_extent(d.id(), ext.data()), "extend");
    Handle fs(check(H5Dget_space(d.id()), "dataspace"), H5Sclose);
    check(H5Sselect_hyperslab(fs.id(), H5S_SELECT_SET, start.data(), nullptr, rows.data(), nullptr), "select");
    Handle ms(check(H5Screate_simple(int(rows.size()), rows.data(), nullptr), "dataspace"), H5Sclose);
    check(H5Dwrite(d.id(), type, ms.id(), fs.id(), H5P_DEFAULT, data), "append");
  };
  extend_write(step_, H5T_NATIVE_INT64, {}, steps);
  extend_write(time_, H5T_NATIVE_DOUBLE, {}, times);
  extend_write(value_, integer_ ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE, dims_, frames);
  n_ += count;
}

}  // namespace densus::h5
