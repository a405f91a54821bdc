#pragma once
// GADGET/SWIFT-style HDF5 snapshots (DESIGN.md section 2), readable by yt,
// h5py and splash. Written under a temporary name and renamed, so a killed
// run never leaves a half-written file under the final name; by one process,
// or by all MPI ranks together into one file of the same layout.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/units.hpp"
#include "parallel/communicator.hpp"

namespace kilonova {

// A scheme's own /PartType0 dataset (N x columns), e.g. the relativistic
// scheme's ComputingFrameDensity.
struct SchemeField {
  std::string name, description;
  std::size_t columns = 1;
  std::array<float, 3> unit_exponents{};  // of mass, length, time
  std::vector<double> values;
};

struct SnapshotData {
  int dimension = 1;
  double time = 0.0;
  std::array<double, 3> box_lengths{1.0, 1.0, 1.0};
  std::array<bool, 3> periodic{false, false, false};
  std::string kernel_name;
  double kernel_support = 2.0;  // in units of h
  std::string scheme = "newtonian";
  Units units;                                  // code units -> cgs, written to /Units
  std::vector<double> coordinates, velocities;  // N x 3, unused dimensions zero
  std::vector<double> masses, density, internal_energy, pressure, smoothing_length, sound_speed;
  std::vector<std::uint64_t> ids;
  std::vector<std::uint8_t> frozen;
  std::vector<std::pair<std::string, std::string>> parameters;  // "Section:key" -> text
  std::vector<SchemeField> scheme_fields;

  std::size_t size() const { return masses.size(); }
};

// Throws std::logic_error, before anything is written, unless every array
// has one row per particle (masses.size()).
void write_snapshot(const std::string& path, const SnapshotData& data);

// The same file written by every rank of `comm` together (collective): each
// passes its own particles in `local`, rank r's following rank r - 1's in the
// file, and the same header, units, parameters and scheme field names. The
// file holds the same datasets and attributes as write_snapshot of all ranks'
// particles concatenated in rank order. If any rank fails, every rank throws
// and no file is left under `path`.
void write_snapshot(const std::string& path, const SnapshotData& local, const Communicator& comm);

// Writes `text` to `path` atomically (temporary file, then rename).
void write_text_file_atomically(const std::string& path, const std::string& text);

}  // namespace kilonova
