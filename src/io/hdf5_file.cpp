#include "io/hdf5_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace kilonova::hdf5 {

void check(herr_t status, const char* what) {
  if (status < 0) throw std::runtime_error(std::string("HDF5 error while accessing ") + what);
}

hid_t check_id(hid_t id, const char* what) {
  if (id < 0) throw std::runtime_error(std::string("HDF5 error while opening ") + what);
  return id;
}

hid_t create_group(hid_t parent, const char* name) {
  return check_id(H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name);
}

void write_string_attribute(hid_t object, const char* name, const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(value.size(), 1));
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = check_id(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(attr, type, value.empty() ? " " : value.c_str()), name);
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

namespace {

// A fixed-length string attribute (as written above), NUL padding removed.
std::string read_string(hid_t attr, const char* name) {
  hid_t type = H5Aget_type(attr);
  const bool is_string = H5Tget_class(type) == H5T_STRING && !H5Tis_variable_str(type);
  const std::size_t size = is_string ? H5Tget_size(type) : 0;
  std::string value(size, '\0');
  const herr_t status = is_string ? H5Aread(attr, type, value.data()) : -1;
  H5Tclose(type);
  check(status, name);
  value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
  return value == " " ? std::string() : value;
}

}  // namespace

std::string read_string_attribute(hid_t object, const char* name) {
  hid_t attr = check_id(H5Aopen(object, name, H5P_DEFAULT), name);
  try {
    std::string value = read_string(attr, name);
    H5Aclose(attr);
    return value;
  } catch (...) {
    H5Aclose(attr);
    throw;
  }
}

std::vector<std::pair<std::string, std::string>> read_string_attributes(hid_t object) {
  H5O_info_t info;
  check(H5Oget_info2(object, &info, H5O_INFO_NUM_ATTRS), "attributes");
  std::vector<std::pair<std::string, std::string>> out;
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    hid_t attr = check_id(
        H5Aopen_by_idx(object, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT),
        "attribute");
    const ssize_t length = H5Aget_name(attr, 0, nullptr);
    std::string name(static_cast<std::size_t>(std::max<ssize_t>(length, 0)), '\0');
    H5Aget_name(attr, name.size() + 1, name.data());
    try {
      out.emplace_back(name, read_string(attr, name.c_str()));
    } catch (...) {
      H5Aclose(attr);
      throw;
    }
    H5Aclose(attr);
  }
  return out;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), temporary_(path_ + ".tmp") {
  file_ = H5Fcreate(temporary_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw std::runtime_error("cannot create file " + temporary_);
}

AtomicFile::~AtomicFile() {
  if (file_ < 0) return;
  H5Fclose(file_);
  std::remove(temporary_.c_str());
}

namespace {
void sync_to_disk(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  const bool ok = fd >= 0 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!ok) throw std::runtime_error("cannot sync " + path + " to disk");
}
}  // namespace

void AtomicFile::commit(bool durable) {
  const hid_t file = file_;
  file_ = -1;
  const bool flushed = H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0;
  if (H5Fclose(file) < 0 || !flushed) {
    std::remove(temporary_.c_str());
    throw std::runtime_error("cannot write file " + temporary_);
  }
  if (durable) sync_to_disk(temporary_, O_RDONLY);
  std::filesystem::rename(temporary_, path_);
  if (durable) {
    const std::filesystem::path directory = std::filesystem::path(path_).parent_path();
    sync_to_disk(directory.empty() ? "." : directory.string(), O_RDONLY | O_DIRECTORY);
  }
}

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietErrors::~QuietErrors() {
  H5Eset_auto2(H5E_DEFAULT, function_, data_);
}

}  // namespace kilonova::hdf5
