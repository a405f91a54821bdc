#include "io/snapshot.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace kilonova {

namespace {

void check(herr_t status, const char* what) {
  if (status < 0) throw std::runtime_error(std::string("HDF5 error while writing ") + what);
}

hid_t check_id(hid_t id, const char* what) {
  if (id < 0) throw std::runtime_error(std::string("HDF5 error while creating ") + what);
  return id;
}

template <class T>
hid_t native_type();
template <>
hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t native_type<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
hid_t native_type<int>() {
  return H5T_NATIVE_INT;
}
template <>
hid_t native_type<unsigned>() {
  return H5T_NATIVE_UINT;
}
template <>
hid_t native_type<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}
template <>
hid_t native_type<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}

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

// Exponents of mass, length and time (SWIFT's convention for unit attributes).
struct UnitExponents {
  float mass, length, time;
};

template <class T>
void write_dataset(hid_t group, const char* name, const std::vector<T>& values, hsize_t columns,
                   const char* description, UnitExponents units) {
  const hsize_t dims[2] = {values.size() / columns, columns};
  hid_t space = H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr);
  hid_t set = check_id(
      H5Dcreate2(group, name, native_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      name);
  if (!values.empty())
    check(H5Dwrite(set, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), name);
  write_string_attribute(set, "Description", description);
  write_attribute(set, "U_M exponent", units.mass);
  write_attribute(set, "U_L exponent", units.length);
  write_attribute(set, "U_t exponent", units.time);
  write_attribute(set, "U_I exponent", 0.0f);
  write_attribute(set, "U_T exponent", 0.0f);
  write_attribute(set, "h-scale exponent", 0.0f);
  write_attribute(set, "a-scale exponent", 0.0f);
  H5Dclose(set);
  H5Sclose(space);
}

void write_header(hid_t file, const SnapshotData& data) {
  hid_t header =
      check_id(H5Gcreate2(file, "/Header", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "/Header");
  const int n_this[6] = {static_cast<int>(data.size()), 0, 0, 0, 0, 0};
  const unsigned n_total[6] = {static_cast<unsigned>(data.size() & 0xffffffffu), 0, 0, 0, 0, 0};
  const unsigned n_high[6] = {static_cast<unsigned>(data.size() >> 32), 0, 0, 0, 0, 0};
  const double mass_table[6] = {0, 0, 0, 0, 0, 0};
  write_attribute(header, "NumPart_ThisFile", n_this, 6);
  write_attribute(header, "NumPart_Total", n_total, 6);
  write_attribute(header, "NumPart_Total_HighWord", n_high, 6);
  write_attribute(header, "MassTable", mass_table, 6);
  write_attribute(header, "NumFilesPerSnapshot", 1);
  write_attribute(header, "Time", data.time);
  write_attribute(header, "Redshift", 0.0);
  // yt's GADGET reader wants a scalar box: the largest side holds every particle.
  write_attribute(header, "BoxSize",
                  *std::max_element(data.box_lengths.begin(), data.box_lengths.end()));
  write_attribute(header, "BoxLengths", data.box_lengths.data(), 3);
  const int periodic[3] = {data.periodic[0], data.periodic[1], data.periodic[2]};
  write_attribute(header, "Periodic", periodic, 3);
  write_attribute(header, "Dimension", data.dimension);
  write_string_attribute(header, "Code", "kilonova");
  write_string_attribute(header, "KernelName", data.kernel_name);
  write_attribute(header, "KernelSupportRadius", data.kernel_support);
  write_string_attribute(header, "Scheme", data.scheme);
  H5Gclose(header);
}

void write_units(hid_t file, const Units& code_units) {
  // SWIFT's convention: cgs value of one code unit; with the per-dataset
  // exponents a reader converts any field. Code units (dimensionless) write 1.
  hid_t units =
      check_id(H5Gcreate2(file, "/Units", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "/Units");
  write_attribute(units, "Unit mass in cgs (U_M)", code_units.mass());
  write_attribute(units, "Unit length in cgs (U_L)", code_units.length());
  write_attribute(units, "Unit time in cgs (U_t)", code_units.time());
  write_attribute(units, "Unit current in cgs (U_I)", 1.0);
  write_attribute(units, "Unit temperature in cgs (U_T)", 1.0);
  write_string_attribute(units, "System", code_units.description());
  H5Gclose(units);
}

void write_parameters(hid_t file, const SnapshotData& data) {
  hid_t group = check_id(H5Gcreate2(file, "/Parameters", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                         "/Parameters");
  for (const auto& [name, value] : data.parameters)
    write_string_attribute(group, name.c_str(), value);
  H5Gclose(group);
}

void write_particles(hid_t file, const SnapshotData& data) {
  hid_t group =
      check_id(H5Gcreate2(file, "/PartType0", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "/PartType0");
  constexpr UnitExponents none{0, 0, 0}, length{0, 1, 0}, velocity{0, 1, -1}, mass{1, 0, 0},
      density{1, -3, 0}, specific_energy{0, 2, -2}, pressure{1, -1, -2};
  write_dataset(group, "Coordinates", data.coordinates, 3, "Particle positions", length);
  write_dataset(group, "Velocities", data.velocities, 3, "Particle velocities", velocity);
  write_dataset(group, "Masses", data.masses, 1, "Particle masses", mass);
  write_dataset(group, "Density", data.density, 1, "Summation densities", density);
  write_dataset(group, "InternalEnergy", data.internal_energy, 1, "Specific internal energies",
                specific_energy);
  write_dataset(group, "Pressure", data.pressure, 1, "Pressures", pressure);
  write_dataset(group, "SmoothingLength", data.smoothing_length, 1,
                "Smoothing lengths h (kernel support is KernelSupportRadius * h)", length);
  write_dataset(group, "SoundSpeed", data.sound_speed, 1, "Sound speeds", velocity);
  write_dataset(group, "ParticleIDs", data.ids, 1, "Unique particle identifiers", none);
  write_dataset(group, "Frozen", data.frozen, 1, "1 for frozen boundary particles", none);
  for (const SchemeField& f : data.scheme_fields) {
    if (f.values.size() != f.columns * data.size())
      throw std::logic_error("snapshot: scheme field " + f.name + " has the wrong length");
    write_dataset(group, f.name.c_str(), f.values, f.columns, f.description.c_str(),
                  {f.unit_exponents[0], f.unit_exponents[1], f.unit_exponents[2]});
  }
  H5Gclose(group);
}

}  // namespace

void write_snapshot(const std::string& path, const SnapshotData& data) {
  const std::string temporary = path + ".tmp";
  hid_t file = H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw std::runtime_error("cannot create snapshot file " + temporary);
  try {
    write_header(file, data);
    write_units(file, data.units);
    write_parameters(file, data);
    write_particles(file, data);
  } catch (...) {
    H5Fclose(file);
    std::remove(temporary.c_str());
    throw;
  }
  if (H5Fclose(file) < 0) throw std::runtime_error("cannot close snapshot file " + temporary);
  std::filesystem::rename(temporary, path);
}

void write_text_file_atomically(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + temporary);
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace kilonova
