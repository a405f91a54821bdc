#pragma once
// Small helpers over the HDF5 C API shared by the snapshot and checkpoint
// writers: typed attributes and datasets, and files written under a temporary
// name and renamed once complete (a killed run never leaves a half-written
// file under the final name).
#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace kilonova::hdf5 {

void check(herr_t status, const char* what);
hid_t check_id(hid_t id, const char* what);

// The HDF5 memory type of T.
template <class T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, double>)
    return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, float>)
    return H5T_NATIVE_FLOAT;
  else if constexpr (std::is_same_v<T, int>)
    return H5T_NATIVE_INT;
  else if constexpr (std::is_same_v<T, unsigned>)
    return H5T_NATIVE_UINT;
  else if constexpr (std::is_same_v<T, long>)
    return H5T_NATIVE_LONG;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return H5T_NATIVE_UINT64;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return H5T_NATIVE_UINT8;
  else
    static_assert(sizeof(T) == 0, "no HDF5 type for T");
}

hid_t create_group(hid_t parent, const char* name);

template <class T>
void write_attribute(hid_t object, const char* name, const T* values, hsize_t count) {
  hid_t space = count == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr);
  hid_t attr =
      check_id(H5Acreate2(object, name, native_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(attr, native_type<T>(), values), name);
  H5Aclose(attr);
  H5Sclose(space);
}

template <class T>
void write_attribute(hid_t object, const char* name, T value) {
  write_attribute(object, name, &value, 1);
}

// Fixed-length strings: yt and GADGET readers do not accept variable-length ones.
void write_string_attribute(hid_t object, const char* name, const std::string& value);

// A dataset of values.size() / columns rows (1D if columns == 1), left open
// for attributes: the caller closes it with H5Dclose.
template <class T>
hid_t create_dataset(hid_t group, const char* name, const std::vector<T>& values, hsize_t columns) {
  const hsize_t dims[2] = {values.size() / columns, columns};
  hid_t space = H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr);
  hid_t set = check_id(
      H5Dcreate2(group, name, native_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      name);
  H5Sclose(space);
  if (!values.empty())
    check(H5Dwrite(set, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), name);
  return set;
}

// Reading. Every failure throws std::runtime_error naming the object; the
// caller turns it into a one-line message.
template <class T>
T read_attribute(hid_t object, const char* name) {
  T value{};
  hid_t attr = check_id(H5Aopen(object, name, H5P_DEFAULT), name);
  const herr_t status = H5Aread(attr, native_type<T>(), &value);
  H5Aclose(attr);
  check(status, name);
  return value;
}

template <class T>
std::vector<T> read_attribute_array(hid_t object, const char* name, std::size_t count) {
  std::vector<T> values(count);
  hid_t attr = check_id(H5Aopen(object, name, H5P_DEFAULT), name);
  hid_t space = H5Aget_space(attr);
  const bool right_size = H5Sget_simple_extent_npoints(space) == static_cast<hssize_t>(count);
  H5Sclose(space);
  const herr_t status = right_size ? H5Aread(attr, native_type<T>(), values.data()) : -1;
  H5Aclose(attr);
  check(status, name);
  return values;
}

std::string read_string_attribute(hid_t object, const char* name);

// Every string attribute of `object`, as (name, value), in name order.
std::vector<std::pair<std::string, std::string>> read_string_attributes(hid_t object);

// A dataset that must hold exactly rows x columns values.
template <class T>
std::vector<T> read_dataset(hid_t group, const char* name, std::size_t rows, std::size_t columns) {
  hid_t set = check_id(H5Dopen2(group, name, H5P_DEFAULT), name);
  hid_t space = H5Dget_space(set);
  const bool right_size =
      H5Sget_simple_extent_npoints(space) == static_cast<hssize_t>(rows * columns);
  H5Sclose(space);
  std::vector<T> values(rows * columns);
  herr_t status = right_size ? 0 : -1;
  if (right_size && !values.empty())
    status = H5Dread(set, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(set);
  if (status < 0) throw std::runtime_error(std::string("cannot read dataset ") + name);
  return values;
}

// An HDF5 file created as `path`.tmp and renamed to `path` by commit(); if
// commit() is never reached (an exception), the temporary file is removed.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  hid_t id() const { return file_; }
  // Flushes and closes the file and renames it to its final name. With
  // `durable`, the data and the rename are also forced to disk (fsync), so
  // that not even a crash of the machine leaves a half-written file there.
  void commit(bool durable);

 private:
  std::string path_, temporary_;
  hid_t file_ = -1;
};

// Turns off HDF5's printing of its error stack for this object's lifetime:
// a file that cannot be read is reported in one line by the caller.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

}  // namespace kilonova::hdf5
