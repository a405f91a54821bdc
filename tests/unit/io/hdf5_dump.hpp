#pragma once
// Everything an HDF5 file holds, as data: every group and dataset, every
// attribute, with its type, shape and raw bytes, keyed by path ("/Header",
// "/Header@Time"). Two files with equal dumps hold the same datasets and
// attributes, however differently they are laid out on disk.
#include <hdf5.h>

#include <map>
#include <string>
#include <vector>

namespace kilonova::testing {

struct Hdf5Entry {
  std::string kind;  // "group", "dataset" or "attribute"
  std::string type;  // class, size, sign, byte order, string padding
  std::vector<hsize_t> dims;
  std::vector<unsigned char> bytes;

  bool operator==(const Hdf5Entry&) const = default;
};

using Hdf5Dump = std::map<std::string, Hdf5Entry>;

namespace detail {

inline std::string describe_type(hid_t type) {
  const H5T_class_t type_class = H5Tget_class(type);
  std::string text = "class " + std::to_string(type_class) + " size " +
                     std::to_string(H5Tget_size(type)) + " order " +
                     std::to_string(H5Tget_order(type));
  if (type_class == H5T_INTEGER) text += " sign " + std::to_string(H5Tget_sign(type));
  if (type_class == H5T_STRING)
    text += " pad " + std::to_string(H5Tget_strpad(type)) + " cset " +
            std::to_string(H5Tget_cset(type)) + " variable " +
            std::to_string(H5Tis_variable_str(type));
  return text;
}

inline void describe_space(hid_t space, Hdf5Entry& entry) {
  const int rank = H5Sget_simple_extent_ndims(space);
  entry.dims.assign(static_cast<std::size_t>(rank > 0 ? rank : 0), 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, entry.dims.data(), nullptr);
  entry.type += " space " + std::to_string(H5Sget_simple_extent_type(space));
}

inline herr_t add_attribute(hid_t object, const char* name, const H5A_info_t*, void* data) {
  auto& [dump, path] = *static_cast<std::pair<Hdf5Dump*, std::string>*>(data);
  hid_t attr = H5Aopen(object, name, H5P_DEFAULT);
  hid_t type = H5Aget_type(attr), space = H5Aget_space(attr);
  Hdf5Entry entry{"attribute", describe_type(type), {}, {}};
  describe_space(space, entry);
  entry.bytes.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)) *
                     H5Tget_size(type));
  const herr_t status = H5Aread(attr, type, entry.bytes.data());
  H5Sclose(space), H5Tclose(type), H5Aclose(attr);
  (*dump)[path + "@" + name] = entry;
  return status;
}

inline herr_t add_object(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  Hdf5Dump& dump = *static_cast<Hdf5Dump*>(data);
  const std::string path = std::string(name) == "." ? "/" : "/" + std::string(name);
  hid_t object = H5Oopen(root, name, H5P_DEFAULT);
  if (object < 0) return -1;
  herr_t status = 0;
  if (info->type == H5O_TYPE_DATASET) {
    hid_t type = H5Dget_type(object), space = H5Dget_space(object);
    Hdf5Entry entry{"dataset", describe_type(type), {}, {}};
    describe_space(space, entry);
    entry.bytes.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)) *
                       H5Tget_size(type));
    if (!entry.bytes.empty())
      status = H5Dread(object, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, entry.bytes.data());
    H5Sclose(space), H5Tclose(type);
    dump[path] = entry;
  } else {
    dump[path] = Hdf5Entry{info->type == H5O_TYPE_GROUP ? "group" : "other", {}, {}, {}};
  }
  std::pair<Hdf5Dump*, std::string> where{&dump, path};
  if (status >= 0)
    status = H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, nullptr, add_attribute, &where);
  H5Oclose(object);
  return status;
}

}  // namespace detail

// The dump of the file at `path`; empty if it cannot be read.
inline Hdf5Dump dump_hdf5(const std::string& path) {
  Hdf5Dump dump;
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return dump;
  const herr_t status =
      H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, detail::add_object, &dump, H5O_INFO_BASIC);
  H5Fclose(file);
  if (status < 0) dump.clear();
  return dump;
}

// Paths whose entries differ between a and b (or that only one has).
inline std::vector<std::string> hdf5_differences(const Hdf5Dump& a, const Hdf5Dump& b) {
  std::vector<std::string> out;
  for (const auto& [path, entry] : a)
    if (!b.count(path) || !(b.at(path) == entry)) out.push_back(path);
  for (const auto& [path, entry] : b)
    if (!a.count(path)) out.push_back(path);
  return out;
}

}  // namespace kilonova::testing
