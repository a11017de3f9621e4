// HDF5 tables of the run files (ecs/io/snapshot.cpp writes them, ecs/io/restart.cpp reads them back):
// Vec3 columns as [n, 3], integer columns as int64, and one pair field of any table type.
#pragma once
#include <type_traits>
#include <vector>

#include "ecs/io/h5.hpp"
#include "ecs/components/vec3.hpp"

namespace densus::h5_tables {

inline void attr_ints(hid_t obj, const std::string& name, const std::vector<int>& v) {
  const hsize_t n = v.size();
  h5::Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  if (!space) throw h5::Error("HDF5: dataspace of " + name);
  if (H5Aexists(obj, name.c_str()) > 0 && H5Adelete(obj, name.c_str()) < 0) throw h5::Error("HDF5: replace " + name);
  h5::Handle a(H5Acreate2(obj, name.c_str(), H5T_NATIVE_INT, space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a || H5Awrite(a.id(), H5T_NATIVE_INT, v.data()) < 0) throw h5::Error("HDF5: write attribute " + name);
}

inline const double* flat(const std::vector<Vec3>& v) { return v.empty() ? nullptr : &v[0].x; }

inline void write_vec3(hid_t g, const std::string& name, const std::vector<Vec3>& v) {
  std::vector<double> buf(v.size() * 3);
  for (std::size_t k = 0; k < v.size(); ++k) {
    buf[3 * k] = v[k].x;
    buf[3 * k + 1] = v[k].y;
    buf[3 * k + 2] = v[k].z;
  }
  h5::write(g, name, {hsize_t(v.size()), 3}, buf.data());
}

inline std::vector<Vec3> read_vec3(hid_t g, const std::string& name) {
  const auto d = h5::read_double(g, name);
  std::vector<Vec3> v(d.size() / 3);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = {d[3 * k], d[3 * k + 1], d[3 * k + 2]};
  return v;
}

template <class T>
inline void write_ints(hid_t g, const std::string& name, const std::vector<T>& v) {
  std::vector<int64_t> buf(v.begin(), v.end());
  h5::write(g, name, {hsize_t(v.size())}, buf.data());
}

template <class T>
std::vector<T> read_ints(hid_t g, const std::string& name) {
  const auto d = h5::read_int(g, name);
  return std::vector<T>(d.begin(), d.end());
}

// One pair field of any table type: Vec3 as [n, 3], double as [n] or [n, width], integers as int64.
inline void write_field(hid_t g, const std::string& name, const std::vector<Vec3>& v, int) { write_vec3(g, name, v); }
inline void write_field(hid_t g, const std::string& name, const std::vector<double>& v, int width) {
  const hsize_t rows = v.size() / std::size_t(width);
  h5::write(g, name, width == 1 ? std::vector<hsize_t>{rows} : std::vector<hsize_t>{rows, hsize_t(width)}, v.data());
}
template <class T>
inline void write_field(hid_t g, const std::string& name, const std::vector<T>& v, int) {
  write_ints(g, name, v);
}

template <class T>
std::vector<T> read_field(hid_t g, const std::string& name, std::size_t expected) {
  std::vector<T> v;
  if constexpr (std::is_same_v<T, Vec3>)
    v = read_vec3(g, name);
  else if constexpr (std::is_same_v<T, double>)
    v = h5::read_double(g, name);
  else
    v = read_ints<T>(g, name);
  if (v.size() != expected)
    throw h5::Error("/restart/" + name + " holds " + std::to_string(v.size()) + " values, expected " +
                    std::to_string(expected));
  return v;
}


}  // namespace densus::h5_tables
