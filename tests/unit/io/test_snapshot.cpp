// Snapshots written by one process: the header counts every particle, each
// /PartType0 dataset (the field table's snapshot columns of the store) has one
// row per particle, arrays of the wrong length are refused before a file is
// created, and the one-rank collective write is the serial one. Row blocks:
// even shares cover every row once, in order.
#include "io/snapshot.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "io/hdf5_file.hpp"

#include "../temp_dir.hpp"
#include "hdf5_dump.hpp"

namespace kilonova {
namespace {

namespace fs = std::filesystem;
using kilonova::testing::dump_hdf5;
using kilonova::testing::TempDir;

// n particles of a special-relativistic 2D store: the table's snapshot
// columns, LorentzFactor among them.
SnapshotData small_snapshot(std::size_t n) {
  Particles<2> p;
  p.store_groups(field_group::relativistic);
  p.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] = Vec<2>{{0.1 * i, 0.1 * i + 1}}, p.v[i] = Vec<2>{{-0.2 * i, -0.2 * i}};
    p.m[i] = 1.0 + i, p.rho[i] = 2.0 + i, p.u[i] = 3.0;
    p.P[i] = 4.0, p.h[i] = 0.05, p.cs[i] = 1.5;
    p.id[i] = 100 + i, p.frozen[i] = i == 0;
    p.lorentz[i] = 1.25;
  }
  SnapshotData s;
  s.dimension = 2, s.time = 0.5, s.kernel_name = "M4", s.scheme = "special_relativistic";
  s.parameters = {{"Problem:type", "sod"}};
  s.fields = field_columns(p, field_group::snapshot, 3);
  return s;
}

FieldColumn& column(SnapshotData& s, const std::string& name) {
  FieldColumn* c = find_column(s.fields, name);
  if (!c) throw std::logic_error("no column " + name);
  return *c;
}

template <class T>
std::vector<T> values_of(const kilonova::testing::Hdf5Entry& entry) {
  std::vector<T> out(entry.bytes.size() / sizeof(T));
  std::memcpy(out.data(), entry.bytes.data(), entry.bytes.size());
  return out;
}

TEST(Snapshot, HeaderCountsAndDatasetsHaveOneRowPerParticle) {
  TempDir dir;
  const std::string path = dir.path("snapshot.hdf5");
  write_snapshot(path, small_snapshot(5));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const auto dump = dump_hdf5(path);
  ASSERT_FALSE(dump.empty());
  EXPECT_EQ(values_of<int>(dump.at("/Header@NumPart_ThisFile")),
            (std::vector<int>{5, 0, 0, 0, 0, 0}));
  EXPECT_EQ(values_of<unsigned>(dump.at("/Header@NumPart_Total")),
            (std::vector<unsigned>{5, 0, 0, 0, 0, 0}));
  EXPECT_EQ(dump.at("/PartType0/Coordinates").dims, (std::vector<hsize_t>{5, 3}));
  std::vector<double> coordinates;  // 2D positions, the third column zero
  for (std::size_t i = 0; i < 5; ++i)
    coordinates.insert(coordinates.end(), {0.1 * i, 0.1 * i + 1, 0.0});
  EXPECT_EQ(values_of<double>(dump.at("/PartType0/Coordinates")), coordinates);
  EXPECT_EQ(values_of<double>(dump.at("/PartType0/Masses")), (std::vector<double>{1, 2, 3, 4, 5}));
  EXPECT_EQ(values_of<std::uint64_t>(dump.at("/PartType0/ParticleIDs")),
            (std::vector<std::uint64_t>{100, 101, 102, 103, 104}));
  EXPECT_EQ(dump.at("/PartType0/LorentzFactor").dims, (std::vector<hsize_t>{5}));
  EXPECT_EQ(values_of<double>(dump.at("/PartType0/LorentzFactor")),
            (std::vector<double>(5, 1.25)));
  EXPECT_EQ(values_of<std::uint8_t>(dump.at("/PartType0/Frozen")),
            (std::vector<std::uint8_t>{1, 0, 0, 0, 0}));
  EXPECT_TRUE(dump.count("/PartType0/Frozen@Description"));
  EXPECT_EQ(values_of<float>(dump.at("/PartType0/Velocities@U_t exponent")),
            std::vector<float>{-1.0f});
  // Fields outside the snapshot group (accelerations, the tree keys) are not written.
  EXPECT_FALSE(dump.count("/PartType0/Accelerations"));
  EXPECT_FALSE(dump.count("/PartType0/TreeKey"));
}

TEST(Snapshot, NoParticlesGiveEmptyDatasets) {
  TempDir dir;
  write_snapshot(dir.path("empty.hdf5"), small_snapshot(0));
  const auto dump = dump_hdf5(dir.path("empty.hdf5"));
  EXPECT_EQ(dump.at("/PartType0/Velocities").dims, (std::vector<hsize_t>{0, 3}));
  EXPECT_EQ(dump.at("/PartType0/Density").dims, (std::vector<hsize_t>{0}));
}

TEST(Snapshot, ArraysOfTheWrongLengthAreRefusedBeforeAFileIsCreated) {
  TempDir dir;
  const std::string path = dir.path("snapshot.hdf5");
  SnapshotData short_field = small_snapshot(4);
  column(short_field, "LorentzFactor").as<double>().pop_back();
  EXPECT_THROW(write_snapshot(path, short_field), std::logic_error);
  SnapshotData long_positions = small_snapshot(4);
  column(long_positions, "Coordinates").as<double>().push_back(0.0);
  EXPECT_THROW(write_snapshot(path, long_positions), std::logic_error);
  EXPECT_TRUE(fs::is_empty(fs::path(path).parent_path()));
}

TEST(Snapshot, OneRankCollectiveWriteIsTheSerialWrite) {
  TempDir dir;
  const SnapshotData s = small_snapshot(7);
  write_snapshot(dir.path("serial.hdf5"), s);
  write_snapshot(dir.path("single.hdf5"), s, Communicator::single());
  const auto a = dump_hdf5(dir.path("serial.hdf5")), b = dump_hdf5(dir.path("single.hdf5"));
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(kilonova::testing::hdf5_differences(a, b), std::vector<std::string>{});
}

TEST(SnapshotRowBlock, EvenSharesCoverEveryRowOnceInOrder) {
  for (const std::uint64_t total : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{7},
                                    std::uint64_t{1000}, (std::uint64_t{1} << 63) + 5}) {
    for (int parts = 1; parts <= 5; ++parts) {
      SCOPED_TRACE(::testing::Message() << total << " rows in " << parts);
      std::uint64_t next = 0;
      for (int part = 0; part < parts; ++part) {
        const hdf5::RowBlock rows = hdf5::even_share(total, part, parts);
        __extension__ using Wide = unsigned __int128;
        EXPECT_EQ(rows.offset, static_cast<std::uint64_t>(Wide(part) * total / parts));
        EXPECT_EQ(rows.offset, next);
        EXPECT_EQ(rows.total, total);
        next += rows.count;
      }
      EXPECT_EQ(next, total);
    }
  }
  const hdf5::RowBlock single = hdf5::row_block(6, Communicator::single());
  EXPECT_EQ(single.offset, 0u);
  EXPECT_EQ(single.count, 6u);
  EXPECT_EQ(single.total, 6u);
  EXPECT_THROW(hdf5::even_share(5, 2, 2), std::invalid_argument);
}

}  // namespace
}  // namespace kilonova
