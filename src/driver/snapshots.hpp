#pragma once
// Snapshots: the table's snapshot fields of the real particles, completed by
// the scheme (values of the synchronised state), written as one file by all
// ranks together, rows in the order of one process's slots.
#include <fmt/format.h>

#include <chrono>
#include <string>

#include "core/units.hpp"
#include "driver/scheme.hpp"
#include "driver/simulation_state.hpp"
#include "io/snapshot.hpp"

namespace kilonova {

// What this rank writes of a snapshot or checkpoint (collective): s.p (its
// ghosts left out), or a distributed run's rows in the order of one
// process's slots, this rank's block of them stored in `gathered`.
template <int D>
const Particles<D>& output_rows(const SimulationState<D>& s, Particles<D>& gathered) {
  if (!s.distributed()) return s.p;
  gathered = rows_in_serial_order(s.p, s.comm());
  return gathered;
}

template <int D, class Kernel>
void write_snapshot(SimulationState<D>& s, const Scheme<D, Kernel>& scheme) {
  const auto start = std::chrono::steady_clock::now();
  SnapshotData data;
  data.dimension = D;
  data.time = s.t;
  for (int i = 0; i < D; ++i)
    data.box_lengths[i] = s.box.length[i], data.periodic[i] = s.box.periodic[i];
  data.kernel_name = std::string(Kernel::name);
  data.kernel_support = Kernel::support;
  data.scheme = std::string(scheme.name());
  data.run_identifier = s.run_identifier;
  data.parameters = s.params.flattened();
  data.units = read_units(s.params);
  Particles<D> gathered;
  // Real particles only: ghosts are rebuilt from them.
  data.fields = field_columns(output_rows(s, gathered), field_group::snapshot, 3);
  scheme.complete_snapshot(data);
  const std::string path =
      fmt::format("{}/snapshot_{:04d}.hdf5", s.output.directory, s.snapshot_count++);
  kilonova::write_snapshot(path, data, s.comm());  // collective: one file, rows in rank order
  s.timers.io += seconds_since(start);
}

}  // namespace kilonova
