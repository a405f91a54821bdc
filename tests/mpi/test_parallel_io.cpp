// Snapshots and checkpoints written by K ranks together (parallel HDF5): the
// file holds the same datasets and attributes (values, types, shapes) as the
// serial write of all ranks' rows concatenated in rank order, for uneven
// splits with a rank that has no rows; read_checkpoint(path, comm) gives each
// rank its even share; no temporary file is left, and a failure on one rank
// fails every rank without a file under the final name.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/hdf5_file.hpp"
#include "io/snapshot.hpp"
#include "mpi_test_helpers.hpp"
#include "parallel/communicator.hpp"

#include "../unit/io/hdf5_dump.hpp"

namespace kilonova {
namespace {

namespace fs = std::filesystem;
using kilonova::testing::dump_hdf5;
using kilonova::testing::hdf5_differences;

// A directory every rank sees: rank 0 names and creates it, and removes it
// when all ranks are done.
class SharedTempDir {
 public:
  explicit SharedTempDir(const Communicator& comm) : comm_(comm) {
    static int counter = 0;
    std::string name;
    if (comm_.rank() == 0) {
      name = (fs::temp_directory_path() /
              ("kilonova_mpi_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter)))
                 .string();
      fs::remove_all(name);
      fs::create_directories(name);
    }
    ++counter;
    std::vector<char> text(name.begin(), name.end());
    comm_.broadcast(text);
    path_ = std::string(text.begin(), text.end());
  }
  ~SharedTempDir() {
    comm_.barrier();
    std::error_code ec;
    if (comm_.rank() == 0) fs::remove_all(path_, ec);
    comm_.barrier();
  }
  SharedTempDir(const SharedTempDir&) = delete;
  SharedTempDir& operator=(const SharedTempDir&) = delete;

  std::string path(const std::string& name) const { return (fs::path(path_) / name).string(); }
  // The directory's entries (for "nothing else was left there").
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.push_back(e.path().filename());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  Communicator comm_;
  std::string path_;
};

// Rank r's rows of n: uneven, rank K - 2 without any (K >= 2), the last rank the rest.
std::vector<std::size_t> uneven_counts(std::size_t n, int ranks) {
  std::vector<std::size_t> counts(static_cast<std::size_t>(ranks), 0);
  std::size_t used = 0;
  for (int r = 0; r + 1 < ranks; ++r) {
    counts[r] = r == ranks - 2 ? 0 : std::min<std::size_t>(2 * r + 3, n - used);
    used += counts[r];
  }
  counts.back() = n - used;
  return counts;
}

struct Slice {
  std::size_t begin, count;
};

Slice my_slice(std::size_t n, const Communicator& comm) {
  const std::vector<std::size_t> counts = uneven_counts(n, comm.size());
  std::size_t begin = 0;
  for (int r = 0; r < comm.rank(); ++r) begin += counts[r];
  return {begin, counts[comm.rank()]};
}

template <class T>
std::vector<T> rows_of(const std::vector<T>& all, Slice s, std::size_t columns) {
  return {all.begin() + s.begin * columns, all.begin() + (s.begin + s.count) * columns};
}

// Rows s of every column.
std::vector<FieldColumn> rows_of(const std::vector<FieldColumn>& all, Slice s) {
  std::vector<FieldColumn> local = all;
  for (FieldColumn& c : local)
    std::visit([&](auto& values) { values = rows_of(values, s, c.width); }, c.values);
  return local;
}

// The values of the column `name`.
template <class T>
const std::vector<T>& column_values(const std::vector<FieldColumn>& columns,
                                    const std::string& name) {
  const FieldColumn* c = find_column(columns, name);
  if (!c) throw std::logic_error("no column " + name);
  return c->as<T>();
}

// Values that differ in every row and field (a misplaced row shows).
double value(std::size_t row, int field) {
  return 0.001 * static_cast<double>(row) + field + 1.0 / (3.0 + field);
}

// n real particles (no ghost bookkeeping) of a D-dimensional store of
// `groups`, a different value in every field and row: doubles from value(),
// integers from the row and field, flags alternating.
template <int D>
Particles<D> filled_particles(std::size_t n, unsigned groups) {
  Particles<D> p;
  p.store_groups(groups);
  p.resize(n);
  int field = 0;
  p.for_each_field([&](auto& values, const FieldInfo& info) {
    using Value = std::decay_t<decltype(values[0])>;
    for (std::size_t i = 0; i < n; ++i) {
      if (info.in(field_group::rebuilt)) {
        values[i] = Value{};
      } else if constexpr (std::is_same_v<Value, Vec<D>>) {
        for (int k = 0; k < D; ++k) values[i][k] = value(i, field + k);
      } else if constexpr (std::is_floating_point_v<Value>) {
        values[i] = static_cast<Value>(value(i, field));
      } else if constexpr (sizeof(Value) == 1) {
        values[i] = static_cast<Value>((i + static_cast<std::size_t>(field)) % 3 == 0);
      } else {
        values[i] = static_cast<Value>((std::uint64_t{1} << 63) + 1000 * field + 7 * i);
      }
    }
    field += static_cast<int>(info.width(D));
  });
  return p;
}

SnapshotData full_snapshot(std::size_t n) {
  SnapshotData s;
  s.dimension = 3, s.time = 0.375, s.box_lengths = {1.0, 2.0, 0.5};
  s.periodic = {true, false, true};
  s.kernel_name = "wendland_c4", s.kernel_support = 2.0, s.scheme = "special_relativistic";
  s.units = Units::user(1e5, 2e33, 3.0);
  s.parameters = {{"Problem:type", "sedov"}, {"SPH:kernel", "wendland_c4"}};
  // The table's snapshot columns of a relativistic store (LorentzFactor,
  // CanonicalMomentum among them), and one made by hand.
  s.fields = field_columns(filled_particles<3>(n, field_group::relativistic),
                           field_group::snapshot, 3);
  FieldColumn momentum{"Momentum", "Momenta per unit mass", {0, 1, -1}, 3,
                       std::vector<double>{}};
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) momentum.as<double>().push_back(value(i, 100 + k));
  s.fields.push_back(momentum);
  return s;
}

SnapshotData local_snapshot(const SnapshotData& all, Slice s) {
  SnapshotData local = all;
  local.fields = rows_of(all.fields, s);
  return local;
}

Checkpoint full_checkpoint(std::size_t n, unsigned groups = field_group::newtonian) {
  Checkpoint c;
  c.code_version = "0.1.0", c.code_commit = "abc123";
  c.dimension = 2, c.kernel_name = "M4", c.time_steps = "block";
  c.scheme = (groups & field_group::relativistic) ? "special_relativistic" : "newtonian";
  c.field_groups = groups;
  c.parameters = {{"Output:times", "[0.05, 0.1]"}, {"Problem:type", "sod"}};  // in name order
  c.run.time = 0.125, c.run.step = 77, c.run.snapshot_count = 2, c.run.next_output = 1;
  c.run.initial_conserved = {1, 2, 3, 4, 5, 6, 7, 8};
  c.run.block_tick = (std::uint64_t{1} << 62) + 5;
  c.particles = checkpoint_particles(filled_particles<2>(n, groups));
  return c;
}

Checkpoint local_checkpoint(const Checkpoint& all, Slice s) {
  Checkpoint local = all;
  local.particles = rows_of(all.particles, s);
  return local;
}

// The same columns: names, widths, types and values.
bool same_particles(const std::vector<FieldColumn>& a, const std::vector<FieldColumn>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].name != b[k].name || a[k].width != b[k].width || a[k].values != b[k].values)
      return false;
  return true;
}

// Every rank compares the parallel file with the serial one (and none is empty).
void expect_same_file(const std::string& parallel, const std::string& serial) {
  const auto a = dump_hdf5(parallel), b = dump_hdf5(serial);
  ASSERT_FALSE(a.empty()) << parallel;
  ASSERT_FALSE(b.empty()) << serial;
  EXPECT_EQ(hdf5_differences(a, b), std::vector<std::string>{});
}

// Rank 0 writes the serial file while the others wait.
void on_rank_zero(const Communicator& comm, const std::function<void()>& f) {
  if (comm.rank() == 0) f();
  comm.barrier();
}

TEST(MpiParallelIo, SnapshotEqualsTheSerialWriteOfAllRows) {
  const Communicator comm;
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{23}, std::size_t{1001}}) {
    SCOPED_TRACE(n);
    const SharedTempDir dir(comm);
    const SnapshotData all = full_snapshot(n);
    on_rank_zero(comm, [&] { write_snapshot(dir.path("serial.hdf5"), all); });
    write_snapshot(dir.path("parallel.hdf5"), local_snapshot(all, my_slice(n, comm)), comm);
    comm.barrier();
    expect_same_file(dir.path("parallel.hdf5"), dir.path("serial.hdf5"));
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"parallel.hdf5", "serial.hdf5"}));
    const auto dump = dump_hdf5(dir.path("parallel.hdf5"));
    ASSERT_TRUE(dump.count("/PartType0/Momentum"));
    EXPECT_EQ(dump.at("/PartType0/Momentum").dims, (std::vector<hsize_t>{n, 3}));
  }
}

TEST(MpiParallelIo, CheckpointEqualsTheSerialWriteAndReadsBackInEvenShares) {
  const Communicator comm;
  for (const std::size_t n : {std::size_t{0}, std::size_t{2}, std::size_t{23}, std::size_t{1001}}) {
    SCOPED_TRACE(n);
    const SharedTempDir dir(comm);
    const Checkpoint all = full_checkpoint(n);
    const std::string path = dir.path("parallel.hdf5");
    on_rank_zero(comm, [&] { write_checkpoint(dir.path("serial.hdf5"), all); });
    write_checkpoint(path, local_checkpoint(all, my_slice(n, comm)), comm);
    comm.barrier();
    expect_same_file(path, dir.path("serial.hdf5"));
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"parallel.hdf5", "serial.hdf5"}));

    // Rank r gets rows [r n / K, (r + 1) n / K), everything else whole.
    const Checkpoint mine = read_checkpoint(path, comm);
    const std::size_t k = comm.size(), r = comm.rank();
    const Slice share{r * n / k, (r + 1) * n / k - r * n / k};
    EXPECT_TRUE(same_particles(mine.particles, rows_of(all.particles, share)));
    EXPECT_EQ(column_values<std::uint64_t>(mine.particles, "TreeKey"),
              rows_of(column_values<std::uint64_t>(all.particles, "TreeKey"), share, 1));
    EXPECT_EQ(mine.parameters, all.parameters);
    EXPECT_EQ(mine.run.step, all.run.step);
    EXPECT_EQ(mine.run.block_tick, all.run.block_tick);
    EXPECT_EQ(mine.time_steps, "block");
    // The shares, concatenated in rank order, are the whole file.
    for (const char* name : {"ParticleIDs", "TreeKey"})
      EXPECT_EQ(kilonova::testing::allgather_records(
                    column_values<std::uint64_t>(mine.particles, name), comm),
                column_values<std::uint64_t>(all.particles, name))
          << name;
    EXPECT_EQ(kilonova::testing::allgather_records(
                  column_values<double>(mine.particles, "Coordinates"), comm),
              column_values<double>(all.particles, "Coordinates"));
    EXPECT_TRUE(same_particles(read_checkpoint(path).particles, all.particles));
  }
}

// A relativistic store's checkpoint: its relativistic columns and the tree
// keys are in the file (no /TreeKeys dataset of their own), the same as the
// serial write, and come back in even shares.
TEST(MpiParallelIo, RelativisticCheckpointHasItsColumnsAndTheTreeKeys) {
  const Communicator comm;
  const SharedTempDir dir(comm);
  const std::size_t n = 9;
  const Checkpoint all = full_checkpoint(n, field_group::relativistic);
  const Checkpoint local = local_checkpoint(all, my_slice(n, comm));
  on_rank_zero(comm, [&] { write_checkpoint(dir.path("serial.hdf5"), all); });
  write_checkpoint(dir.path("parallel.hdf5"), local, comm);
  comm.barrier();
  expect_same_file(dir.path("parallel.hdf5"), dir.path("serial.hdf5"));
  const auto dump = dump_hdf5(dir.path("parallel.hdf5"));
  EXPECT_FALSE(dump.count("/TreeKeys"));
  for (const char* name : {"TreeKey", "ComputingFrameDensity", "LorentzFactor",
                           "CanonicalMomentum", "CanonicalEnergy", "CanonicalEnergyDissipation",
                           "CanonicalEnergyThermalRate", "Enthalpy"})
    EXPECT_TRUE(dump.count(std::string("/Particles/") + name)) << name;
  EXPECT_EQ(dump.at("/Particles/CanonicalMomentum").dims, (std::vector<hsize_t>{n, 2}));
  const Checkpoint mine = read_checkpoint(dir.path("parallel.hdf5"), comm);
  EXPECT_EQ(mine.scheme, "special_relativistic");
  EXPECT_EQ(mine.field_groups, field_group::relativistic);
  const std::size_t k = comm.size(), r = comm.rank();
  EXPECT_TRUE(same_particles(mine.particles,
                             rows_of(all.particles, Slice{r * n / k, (r + 1) * n / k - r * n / k})));
  EXPECT_TRUE(same_particles(read_checkpoint(dir.path("parallel.hdf5")).particles, all.particles));
}

TEST(MpiParallelIo, BadRowsOnOneRankFailEveryRankAndLeaveNoFile) {
  const Communicator comm;
  const SharedTempDir dir(comm);
  const std::size_t n = 23;
  SnapshotData local = local_snapshot(full_snapshot(n), my_slice(n, comm));
  if (comm.rank() == comm.size() - 1)
    find_column(local.fields, "Momentum")->as<double>().push_back(1.0);
  EXPECT_THROW(write_snapshot(dir.path("snapshot.hdf5"), local, comm), std::exception);

  // A checkpoint that is there stays as it was.
  const std::string path = dir.path("checkpoint.hdf5");
  const Checkpoint all = full_checkpoint(n);
  write_checkpoint(path, local_checkpoint(all, my_slice(n, comm)), comm);
  Checkpoint bad = local_checkpoint(full_checkpoint(n + 4), my_slice(n + 4, comm));
  if (comm.rank() == comm.size() - 1)
    find_column(bad.particles, "TreeKey")->as<std::uint64_t>().pop_back();
  EXPECT_THROW(write_checkpoint(path, bad, comm), std::exception);
  comm.barrier();
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"checkpoint.hdf5"});
  EXPECT_TRUE(same_particles(read_checkpoint(path).particles, all.particles));
}

TEST(MpiParallelIo, FailedCollectiveWriteKeepsThePreviousCheckpoint) {
  const Communicator comm;
  const SharedTempDir dir(comm);
  const std::string path = dir.path("checkpoint.hdf5");
  const Checkpoint all = full_checkpoint(11);
  write_checkpoint(path, local_checkpoint(all, my_slice(11, comm)), comm);
  // A parameter name clash: every rank's HDF5 call fails half-way through.
  Checkpoint bad = local_checkpoint(full_checkpoint(30), my_slice(30, comm));
  bad.parameters.push_back(bad.parameters.front());
  {
    const hdf5::QuietErrors quiet;
    EXPECT_THROW(write_checkpoint(path, bad, comm), std::runtime_error);
  }
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"checkpoint.hdf5"});
  EXPECT_TRUE(same_particles(read_checkpoint(path).particles, all.particles));
}

TEST(MpiParallelIo, AnUnreadableCheckpointIsTheSameInputErrorOnEveryRank) {
  const Communicator comm;
  const SharedTempDir dir(comm);
  const std::string good = dir.path("good.hdf5");
  write_checkpoint(good, local_checkpoint(full_checkpoint(8), my_slice(8, comm)), comm);
  on_rank_zero(comm, [&] { std::ofstream(dir.path("text.hdf5")) << "not an HDF5 file\n"; });
  // Only the last rank is given a missing file; a text file for all.
  const std::string last_missing = comm.rank() == comm.size() - 1 ? dir.path("none.hdf5") : good;
  for (const std::string& path : {last_missing, dir.path("text.hdf5")}) {
    std::string message;
    try {
      read_checkpoint(path, comm);
    } catch (const InputError& e) {
      message = e.what();
    }
    ASSERT_FALSE(message.empty());
    const std::vector<std::uint64_t> hashes =
        comm.allgather<std::uint64_t>(std::hash<std::string>{}(message));
    EXPECT_EQ(std::count(hashes.begin(), hashes.end(), hashes[0]), comm.size()) << message;
  }
  std::string message;
  try {
    read_checkpoint(last_missing, comm);
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("none.hdf5: checkpoint file not found"), std::string::npos) << message;
}

TEST(MpiParallelIo, RowBlocksFollowEachOtherInRankOrder) {
  const Communicator comm;
  const std::uint64_t mine = 3 * comm.rank() + 1;
  const hdf5::RowBlock rows = hdf5::row_block(mine, comm);
  const std::uint64_t k = comm.size(), r = comm.rank();
  EXPECT_EQ(rows.count, mine);
  EXPECT_EQ(rows.offset, 3 * r * (r - 1) / 2 + r);
  EXPECT_EQ(rows.total, 3 * k * (k - 1) / 2 + k);
}

}  // namespace
}  // namespace kilonova
