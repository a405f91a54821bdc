#include "io/snapshot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <variant>

#include "io/hdf5_file.hpp"

namespace kilonova {

namespace {

using hdf5::create_group, hdf5::RowBlock, hdf5::Rows, hdf5::write_attribute,
    hdf5::write_string_attribute;

// A number as SWIFT writes it: an array of one value. swiftsimio reads these
// (the /Units factors, the /Header Time, Redshift and Dimension, the datasets'
// unit exponents) as value[0]; yt's GADGET reader reduces one-element arrays
// to scalars, and HDF5 readers of one value read either shape.
template <class T>
void write_swift_attribute(hid_t object, const char* name, T value) {
  const hsize_t one = 1;
  hid_t space = H5Screate_simple(1, &one, nullptr);
  hid_t attr = hdf5::check_id(
      H5Acreate2(object, name, hdf5::native_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT), name);
  hdf5::check(H5Awrite(attr, hdf5::native_type<T>(), &value), name);
  H5Aclose(attr);
  H5Sclose(space);
}

template <class T>
void write_dataset(hid_t group, const FieldColumn& c, const std::vector<T>& values,
                   const Rows& rows) {
  hid_t set = hdf5::create_dataset(group, c.name.c_str(), values, c.width, rows);
  write_string_attribute(set, "Description", c.description);
  write_swift_attribute(set, "U_M exponent", c.unit_exponents[0]);
  write_swift_attribute(set, "U_L exponent", c.unit_exponents[1]);
  write_swift_attribute(set, "U_t exponent", c.unit_exponents[2]);
  write_swift_attribute(set, "U_I exponent", 0.0f);
  write_swift_attribute(set, "U_T exponent", 0.0f);
  write_swift_attribute(set, "h-scale exponent", 0.0f);
  write_swift_attribute(set, "a-scale exponent", 0.0f);
  // No expansion factor: every value is physical (swiftsimio's default is comoving).
  write_swift_attribute(set, "Value stored as physical", 1);
  H5Dclose(set);
}

// `total`: the particles in the file (of all ranks).
void write_header(hid_t file, const SnapshotData& data, std::uint64_t total) {
  hid_t header = create_group(file, "/Header");
  const int n_this[6] = {static_cast<int>(total), 0, 0, 0, 0, 0};
  const unsigned n_total[6] = {static_cast<unsigned>(total & 0xffffffffu), 0, 0, 0, 0, 0};
  const unsigned n_high[6] = {static_cast<unsigned>(total >> 32), 0, 0, 0, 0, 0};
  const double mass_table[6] = {0, 0, 0, 0, 0, 0};
  write_attribute(header, "NumPart_ThisFile", n_this, 6);
  write_attribute(header, "NumPart_Total", n_total, 6);
  write_attribute(header, "NumPart_Total_HighWord", n_high, 6);
  write_attribute(header, "MassTable", mass_table, 6);
  write_attribute(header, "NumFilesPerSnapshot", 1);
  write_swift_attribute(header, "Time", data.time);
  write_swift_attribute(header, "Redshift", 0.0);
  write_swift_attribute(header, "Scale-factor", 1.0);  // no cosmology
  // yt's GADGET reader wants a scalar box: the largest side holds every particle.
  write_attribute(header, "BoxSize",
                  *std::max_element(data.box_lengths.begin(), data.box_lengths.end()));
  write_attribute(header, "BoxLengths", data.box_lengths.data(), 3);
  const int periodic[3] = {data.periodic[0], data.periodic[1], data.periodic[2]};
  write_attribute(header, "Periodic", periodic, 3);
  write_swift_attribute(header, "Dimension", data.dimension);
  write_string_attribute(header, "Code", "kilonova");
  write_string_attribute(header, "KernelName", data.kernel_name);
  write_attribute(header, "KernelSupportRadius", data.kernel_support);
  write_string_attribute(header, "Scheme", data.scheme);
  write_string_attribute(header, "RunIdentifier", data.run_identifier);
  write_string_attribute(header, "UnitSystem", data.units.description());
  H5Gclose(header);
}

void write_units(hid_t file, const Units& code_units) {
  // SWIFT's convention: cgs value of one code unit; with the per-dataset
  // exponents a reader converts any field. Code units (dimensionless) write 1.
  // /Units holds these five only (swiftsimio takes every attribute there for
  // a unit); the system's name is the header's UnitSystem. The run computes
  // in the units it writes, so its internal units are the same.
  for (const char* name : {"/Units", "/InternalCodeUnits"}) {
    hid_t units = create_group(file, name);
    write_swift_attribute(units, "Unit mass in cgs (U_M)", code_units.mass());
    write_swift_attribute(units, "Unit length in cgs (U_L)", code_units.length());
    write_swift_attribute(units, "Unit time in cgs (U_t)", code_units.time());
    write_swift_attribute(units, "Unit current in cgs (U_I)", 1.0);
    write_swift_attribute(units, "Unit temperature in cgs (U_T)", 1.0);
    H5Gclose(units);
  }
}

// The groups SWIFT's readers (swiftsimio) look for, with what is true of a
// kilonova run: no cosmology (a = 1, z = 0), the code's name, and the SPH
// scheme and kernel (its support is the header's KernelSupportRadius, in h);
// the adiabatic index only for an ideal gas. No Policy
// or SubgridScheme group: kilonova has no such switches or models to list.
void write_swift_groups(hid_t file, const SnapshotData& data) {
  hid_t cosmology = create_group(file, "/Cosmology");
  write_swift_attribute(cosmology, "Cosmological run", 0);
  write_swift_attribute(cosmology, "Scale-factor", 1.0);
  write_swift_attribute(cosmology, "Redshift", 0.0);
  H5Gclose(cosmology);

  hid_t code = create_group(file, "/Code");
  write_string_attribute(code, "Code", "kilonova");
  H5Gclose(code);

  hid_t hydro = create_group(file, "/HydroScheme");
  write_string_attribute(hydro, "Scheme", data.scheme);
  write_string_attribute(hydro, "Kernel function", data.kernel_name);
  write_swift_attribute(hydro, "Dimension", data.dimension);
  const auto parameter = [&](const std::string& key) -> const std::string* {
    for (const auto& [name, value] : data.parameters)
      if (name == key) return &value;
    return nullptr;
  };
  const std::string* eos = parameter("EOS:type");
  const std::string* gamma = parameter("EOS:gamma");
  if (eos && *eos == "ideal_gas" && gamma)
    write_swift_attribute(hydro, "Adiabatic index", std::stod(*gamma));
  H5Gclose(hydro);
}

void write_parameters(hid_t file, const SnapshotData& data) {
  hid_t group = create_group(file, "/Parameters");
  for (const auto& [name, value] : data.parameters)
    write_string_attribute(group, name.c_str(), value);
  H5Gclose(group);
}

// Throws std::logic_error unless every column has one row per particle.
void check_lengths(const SnapshotData& data) {
  const std::size_t n = data.size();
  for (const FieldColumn& c : data.fields)
    if (c.value_count() != c.width * n)
      throw std::logic_error("snapshot: " + c.name + " has the wrong length");
}

void write_particles(hid_t file, const SnapshotData& data, const Rows& rows) {
  hid_t group = create_group(file, "/PartType0");
  for (const FieldColumn& c : data.fields)
    std::visit([&](const auto& values) { write_dataset(group, c, values, rows); }, c.values);
  H5Gclose(group);
}

}  // namespace

void write_snapshot(const std::string& path, const SnapshotData& local, const Communicator& comm) {
  // A rank's bad input fails every rank before the first collective HDF5 call.
  hdf5::on_every_rank(comm, [&] { check_lengths(local); });
  const RowBlock rows = hdf5::row_block(local.size(), comm);
  hdf5::AtomicFile file(path, comm);
  write_header(file.id(), local, rows.total);
  write_units(file.id(), local.units);
  write_swift_groups(file.id(), local);
  write_parameters(file.id(), local);
  write_particles(file.id(), local, {rows, file.transfer()});
  file.commit(false);
}

void write_snapshot(const std::string& path, const SnapshotData& data) {
  write_snapshot(path, data, Communicator::single());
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
