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
#include "io/field_columns.hpp"
#include "parallel/communicator.hpp"

namespace kilonova {

struct SnapshotData {
  int dimension = 1;
  double time = 0.0;
  std::array<double, 3> box_lengths{1.0, 1.0, 1.0};
  std::array<bool, 3> periodic{false, false, false};
  std::string kernel_name;
  double kernel_support = 2.0;  // in units of h
  std::string scheme = "newtonian";
  std::string run_identifier;  // of the run that wrote it
  Units units;  // code units -> cgs, written to /Units
  // The /PartType0 datasets: the fields of the table in the snapshot group
  // that the scheme stores (io/field_columns.hpp), vectors N x 3 with the
  // unused dimensions zero.
  std::vector<FieldColumn> fields;
  std::vector<std::pair<std::string, std::string>> parameters;  // "Section:key" -> text

  std::size_t size() const { return column_rows(fields); }
};

// Throws std::logic_error, before anything is written, unless every column
// has one row per particle (as many as the first).
void write_snapshot(const std::string& path, const SnapshotData& data);

// The same file written by every rank of `comm` together (collective): each
// passes its own particles in `local`, rank r's following rank r - 1's in the
// file, and the same header, units, parameters and column names. The
// file holds the same datasets and attributes as write_snapshot of all ranks'
// particles concatenated in rank order. If any rank fails, every rank throws
// and no file is left under `path`.
void write_snapshot(const std::string& path, const SnapshotData& local, const Communicator& comm);

// Writes `text` to `path` atomically (temporary file, then rename).
void write_text_file_atomically(const std::string& path, const std::string& text);

}  // namespace kilonova
