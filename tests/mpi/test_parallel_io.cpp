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
#include <string>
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

// Values that differ in every row and field (a misplaced row shows).
double value(std::size_t row, int field) {
  return 0.001 * static_cast<double>(row) + field + 1.0 / (3.0 + field);
}

SnapshotData full_snapshot(std::size_t n) {
  SnapshotData s;
  s.dimension = 3, s.time = 0.375, s.box_lengths = {1.0, 2.0, 0.5};
  s.periodic = {true, false, true};
  s.kernel_name = "wendland_c4", s.kernel_support = 2.0, s.scheme = "relativistic";
  s.units = Units::user(1e5, 2e33, 3.0);
  s.parameters = {{"Problem:type", "sedov"}, {"SPH:kernel", "wendland_c4"}};
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      s.coordinates.push_back(value(i, k));
      s.velocities.push_back(-value(i, 3 + k));
    }
    s.masses.push_back(value(i, 6)), s.density.push_back(value(i, 7));
    s.internal_energy.push_back(value(i, 8)), s.pressure.push_back(value(i, 9));
    s.smoothing_length.push_back(value(i, 10)), s.sound_speed.push_back(value(i, 11));
    s.ids.push_back(1000 + 7 * i), s.frozen.push_back(i % 4 == 1);
  }
  SchemeField lorentz{"LorentzFactor", "Lorentz factors", 1, {0, 0, 0}, {}};
  SchemeField momentum{"Momentum", "Momenta per unit mass", 3, {0, 1, -1}, {}};
  for (std::size_t i = 0; i < n; ++i) {
    lorentz.values.push_back(1.0 + value(i, 12));
    for (int k = 0; k < 3; ++k) momentum.values.push_back(value(i, 13 + k));
  }
  s.scheme_fields = {lorentz, momentum};
  return s;
}

SnapshotData local_snapshot(const SnapshotData& all, Slice s) {
  SnapshotData local = all;
  local.coordinates = rows_of(all.coordinates, s, 3),
  local.velocities = rows_of(all.velocities, s, 3);
  local.masses = rows_of(all.masses, s, 1), local.density = rows_of(all.density, s, 1);
  local.internal_energy = rows_of(all.internal_energy, s, 1);
  local.pressure = rows_of(all.pressure, s, 1);
  local.smoothing_length = rows_of(all.smoothing_length, s, 1);
  local.sound_speed = rows_of(all.sound_speed, s, 1);
  local.ids = rows_of(all.ids, s, 1), local.frozen = rows_of(all.frozen, s, 1);
  for (SchemeField& f : local.scheme_fields) f.values = rows_of(f.values, s, f.columns);
  return local;
}

Checkpoint full_checkpoint(std::size_t n) {
  Checkpoint c;
  c.code_version = "0.1.0", c.code_commit = "abc123";
  c.dimension = 2, c.kernel_name = "M4", c.time_steps = "block";
  c.parameters = {{"Output:times", "[0.05, 0.1]"}, {"Problem:type", "sod"}};  // in name order
  c.run.time = 0.125, c.run.step = 77, c.run.snapshot_count = 2, c.run.next_output = 1;
  c.run.initial_conserved = {1, 2, 3, 4, 5, 6, 7};
  c.run.block_tick = (std::uint64_t{1} << 62) + 5;
  CheckpointParticles& p = c.particles;
  p.dimension = 2;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 2; ++k) {
      p.x.push_back(value(i, k)), p.v.push_back(value(i, 2 + k)), p.a.push_back(value(i, 4 + k));
    }
    int field = 6;
    for (auto* f : {&p.m, &p.rho, &p.u, &p.du, &p.P, &p.cs, &p.h, &p.omega, &p.vsig, &p.divv})
      f->push_back(value(i, field++));
    p.id.push_back(5 * i + 1), p.step_begin.push_back(3 * i), p.step_length.push_back(i + 9);
    p.frozen.push_back(i % 3 == 0), p.bin.push_back(static_cast<std::uint8_t>(i % 17));
    c.tree_keys.push_back((std::uint64_t{1} << 63) + 11 * i);
  }
  return c;
}

CheckpointParticles particle_rows(const CheckpointParticles& all, Slice s) {
  CheckpointParticles p = all;
  const std::size_t d = static_cast<std::size_t>(all.dimension);
  p.x = rows_of(all.x, s, d), p.v = rows_of(all.v, s, d), p.a = rows_of(all.a, s, d);
  for (auto field : {&CheckpointParticles::m, &CheckpointParticles::rho, &CheckpointParticles::u,
                     &CheckpointParticles::du, &CheckpointParticles::P, &CheckpointParticles::cs,
                     &CheckpointParticles::h, &CheckpointParticles::omega,
                     &CheckpointParticles::vsig, &CheckpointParticles::divv})
    p.*field = rows_of(all.*field, s, 1);
  for (auto field : {&CheckpointParticles::id, &CheckpointParticles::step_begin,
                     &CheckpointParticles::step_length})
    p.*field = rows_of(all.*field, s, 1);
  p.frozen = rows_of(all.frozen, s, 1), p.bin = rows_of(all.bin, s, 1);
  return p;
}

Checkpoint local_checkpoint(const Checkpoint& all, Slice s) {
  Checkpoint local = all;
  local.particles = particle_rows(all.particles, s);
  if (!all.tree_keys.empty()) local.tree_keys = rows_of(all.tree_keys, s, 1);
  return local;
}

bool same_particles(const CheckpointParticles& a, const CheckpointParticles& b) {
  return a.dimension == b.dimension && a.x == b.x && a.v == b.v && a.a == b.a && a.m == b.m &&
         a.rho == b.rho && a.u == b.u && a.du == b.du && a.P == b.P && a.cs == b.cs && a.h == b.h &&
         a.omega == b.omega && a.vsig == b.vsig && a.divv == b.divv && a.id == b.id &&
         a.step_begin == b.step_begin && a.step_length == b.step_length && a.frozen == b.frozen &&
         a.bin == b.bin;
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
    EXPECT_TRUE(same_particles(mine.particles, particle_rows(all.particles, share)));
    EXPECT_EQ(mine.tree_keys, rows_of(all.tree_keys, share, 1));
    EXPECT_EQ(mine.parameters, all.parameters);
    EXPECT_EQ(mine.run.step, all.run.step);
    EXPECT_EQ(mine.run.block_tick, all.run.block_tick);
    EXPECT_EQ(mine.time_steps, "block");
    // The shares, concatenated in rank order, are the whole file.
    EXPECT_EQ(kilonova::testing::allgather_records(mine.particles.id, comm), all.particles.id);
    EXPECT_EQ(kilonova::testing::allgather_records(mine.particles.x, comm), all.particles.x);
    EXPECT_EQ(kilonova::testing::allgather_records(mine.tree_keys, comm), all.tree_keys);
    EXPECT_TRUE(same_particles(read_checkpoint(path).particles, all.particles));
  }
}

TEST(MpiParallelIo, CheckpointWithoutTreeKeysHasNone) {
  const Communicator comm;
  const SharedTempDir dir(comm);
  Checkpoint all = full_checkpoint(9);
  all.tree_keys.clear();
  Checkpoint local = local_checkpoint(all, my_slice(9, comm));
  on_rank_zero(comm, [&] { write_checkpoint(dir.path("serial.hdf5"), all); });
  write_checkpoint(dir.path("parallel.hdf5"), local, comm);
  comm.barrier();
  expect_same_file(dir.path("parallel.hdf5"), dir.path("serial.hdf5"));
  EXPECT_FALSE(dump_hdf5(dir.path("parallel.hdf5")).count("/TreeKeys"));
  EXPECT_TRUE(read_checkpoint(dir.path("parallel.hdf5"), comm).tree_keys.empty());
}

TEST(MpiParallelIo, BadRowsOnOneRankFailEveryRankAndLeaveNoFile) {
  const Communicator comm;
  const SharedTempDir dir(comm);
  const std::size_t n = 23;
  SnapshotData local = local_snapshot(full_snapshot(n), my_slice(n, comm));
  if (comm.rank() == comm.size() - 1) local.scheme_fields[1].values.push_back(1.0);
  EXPECT_THROW(write_snapshot(dir.path("snapshot.hdf5"), local, comm), std::exception);

  // A checkpoint that is there stays as it was.
  const std::string path = dir.path("checkpoint.hdf5");
  const Checkpoint all = full_checkpoint(n);
  write_checkpoint(path, local_checkpoint(all, my_slice(n, comm)), comm);
  Checkpoint bad = local_checkpoint(full_checkpoint(n + 4), my_slice(n + 4, comm));
  if (comm.rank() == comm.size() - 1) bad.tree_keys.pop_back();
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
