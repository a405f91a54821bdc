// The field table (core/fields.hpp) and everything derived from it: for each
// kind of store (Newtonian, special-relativistic, Newtonian with a potential)
// and dimension, every field the store holds, filled with random bits,
// comes back bit for bit from a checkpoint and from a migration record
// unless it is rebuilt; the scheme's halo record carries exactly the fields
// of its group and zeroes the others; a snapshot's columns are exactly the
// table's snapshot fields of the store, in table order, vectors 3 wide. The
// fields are iterated with for_each_field, so a field added to the table is
// covered without a change here (issue 14, item 1). And the table itself:
// unique names, every field either rebuilt or restart state that migrates,
// the relativistic halo record complete, record sizes those of the members.
#include "core/fields.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstring>
#include <set>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/particles.hpp"
#include "io/checkpoint.hpp"
#include "io/field_columns.hpp"
#include "parallel/field_records.hpp"

#include "../field_bits.hpp"
#include "../temp_dir.hpp"

namespace kilonova {
namespace {

using kilonova::testing::fill_random_bits;
using kilonova::testing::slot_fields;
using kilonova::testing::SlotField;
using kilonova::testing::TempDir;

constexpr unsigned newtonian_store = field_group::newtonian;
constexpr unsigned relativistic_store = field_group::relativistic;
constexpr unsigned potential_store = field_group::newtonian | field_group::potential;

constexpr std::size_t particles = 11;

std::string store_name(unsigned stored) {
  std::string name = (stored & field_group::relativistic) ? "relativistic" : "newtonian";
  if (stored & field_group::potential) name += " + potential";
  return name;
}

// A store of the groups `stored` with random bits in every field and slot; slots
// 3, 7, ... are mirror ghosts (snapshots and checkpoints leave them out), the
// others real particles (ghost_flip 0).
template <int D>
Particles<D> random_store(unsigned stored, std::uint64_t seed) {
  Particles<D> p;
  p.store_groups(stored);
  p.resize(particles);
  fill_random_bits(p, seed);
  for (std::size_t a = 0; a < particles; ++a) {
    p.ghost_flip[a] = a % 4 == 3 ? 1 : 0;
    if (!p.ghost_flip[a]) p.ghost_source[a] = 0;
  }
  return p;
}

// The real slots of p, in order.
template <int D>
std::vector<std::size_t> real_slots(const Particles<D>& p) {
  std::vector<std::size_t> slots;
  for (std::size_t a = 0; a < p.size(); ++a)
    if (!p.is_ghost(a)) slots.push_back(a);
  return slots;
}

// The table's fields that a store of `stored` holds and that are in `group`, in table order.
std::vector<const FieldInfo*> table_fields(unsigned stored, unsigned group) {
  std::vector<const FieldInfo*> fields;
  for (std::size_t k = 0; k < particle_field_count; ++k)
    if ((particle_field(k).groups & stored) && particle_field(k).in(group))
      fields.push_back(&particle_field(k));
  return fields;
}

// Every field the store holds is visited, once, in table order.
template <int D>
void expect_store_visits_its_fields(const Particles<D>& p) {
  std::vector<const FieldInfo*> visited;
  p.for_each_field([&](const auto& field, const FieldInfo& info) {
    visited.push_back(&info);
    EXPECT_EQ(field.size(), p.size()) << info.name;
  });
  std::vector<const FieldInfo*> expected;
  for (std::size_t k = 0; k < particle_field_count; ++k)
    if (particle_field(k).groups & p.stored) expected.push_back(&particle_field(k));
  EXPECT_EQ(visited, expected);
  EXPECT_FALSE(visited.empty());
}

// (a) write_checkpoint, read_checkpoint and restored_particles give back
// every stored field that is not rebuilt, of every real particle.
template <int D>
void expect_checkpoint_round_trip(const Particles<D>& p) {
  TempDir dir;
  Checkpoint c;
  c.code_version = "test", c.code_commit = "test";
  c.dimension = D, c.kernel_name = "M4";
  c.scheme = (p.stored & field_group::relativistic) ? "special_relativistic" : "newtonian";
  c.field_groups = p.stored;
  c.parameters = {{"Problem:type", "test"}};
  c.particles = checkpoint_particles(p);
  const std::string path = dir.path("checkpoint.hdf5");
  write_checkpoint(path, c);
  const Checkpoint read = read_checkpoint(path);
  EXPECT_EQ(read.field_groups, p.stored);
  EXPECT_EQ(read.scheme, c.scheme);
  const Particles<D> q = restored_particles<D>(read);
  EXPECT_EQ(q.stored, p.stored);
  const std::vector<std::size_t> real = real_slots(p);
  ASSERT_EQ(q.size(), real.size());
  std::size_t compared = 0;
  for (std::size_t k = 0; k < real.size(); ++k) {
    const std::vector<SlotField> want = slot_fields(p, real[k]), have = slot_fields(q, k);
    ASSERT_EQ(have.size(), want.size());
    for (std::size_t f = 0; f < want.size(); ++f) {
      ASSERT_EQ(have[f].info, want[f].info);
      if (want[f].info->in(field_group::rebuilt)) {
        EXPECT_TRUE(have[f].zero()) << want[f].name();  // a restored particle is real
        continue;
      }
      EXPECT_EQ(have[f].bytes, want[f].bytes) << want[f].name() << " of particle " << k;
      ++compared;
    }
  }
  std::size_t kept = 0;  // the store's fields that are not rebuilt
  for (std::size_t k = 0; k < particle_field_count; ++k)
    kept += p.stores(particle_field(k)) && !particle_field(k).in(field_group::rebuilt);
  EXPECT_EQ(compared, real.size() * kept);
}

// (b) pack_particle / unpack_particle give back every stored field that is
// not rebuilt; the slot it lands in is a real particle.
template <int D>
void expect_migration_round_trip(const Particles<D>& p) {
  Particles<D> q = random_store<D>(p.stored, 99);
  for (std::size_t a = 0; a < p.size(); ++a) {
    const std::size_t b = p.size() - 1 - a;
    const std::uint64_t key = 0x9e3779b97f4a7c15ull * (a + 1);
    const ParticleRecord<D> record = pack_particle(p, a, key);
    EXPECT_EQ(record.key, key);
    EXPECT_EQ(record.id, p.id[a]);
    unpack_particle(q, b, record);
    const std::vector<SlotField> want = slot_fields(p, a), have = slot_fields(q, b);
    ASSERT_EQ(have.size(), want.size());
    for (std::size_t f = 0; f < want.size(); ++f) {
      if (want[f].info->in(field_group::rebuilt))
        EXPECT_TRUE(have[f].zero()) << want[f].name();
      else
        EXPECT_EQ(have[f].bytes, want[f].bytes) << want[f].name() << " of particle " << a;
    }
  }
  // The record holds every migrating field of the table; those the store does
  // not hold keep their bytes zero.
  static_assert(sizeof(FieldBytes<D, field_group::migrate>) ==
                record_bytes(D, field_group::migrate));
  std::size_t stored_bytes = 0;
  for (const SlotField& f : slot_fields(p, 0))
    if (f.info->in(field_group::migrate)) stored_bytes += f.bytes.size();
  const auto record = pack_particle(p, 0, 0);
  for (std::size_t i = stored_bytes; i < record.fields.bytes.size(); ++i)
    EXPECT_EQ(record.fields.bytes[i], std::byte{0}) << "byte " << i;
}

// (c) The scheme's halo record gives back exactly the fields of its group and
// leaves the others zero (zero_others), the ghost bookkeeping aside.
template <int D, unsigned Stored>
void expect_halo_round_trip(const Particles<D>& p) {
  constexpr unsigned group = halo_group_of(Stored);
  static_assert(sizeof(FieldBytes<D, group>) == record_bytes(D, group));
  Particles<D> q = random_store<D>(p.stored, 1234);
  std::size_t in_group = 0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    const std::size_t b = (a + 5) % p.size();
    unpack_fields<D>(q, b, pack_fields<D, group>(p, a), true);
    const std::vector<SlotField> want = slot_fields(p, a), have = slot_fields(q, b);
    ASSERT_EQ(have.size(), want.size());
    in_group = 0;
    for (std::size_t f = 0; f < want.size(); ++f) {
      const FieldInfo& info = *want[f].info;
      if (info.in(field_group::rebuilt)) continue;
      if (info.in(group)) {
        EXPECT_EQ(have[f].bytes, want[f].bytes) << info.name << " of particle " << a;
        ++in_group;
      } else {
        EXPECT_TRUE(have[f].zero()) << info.name << " of particle " << a;
      }
    }
  }
  EXPECT_EQ(in_group, table_fields(Stored, group).size());
  EXPECT_GT(in_group, 0u);
}

// (d) field_columns(p, snapshot, 3): the table's snapshot fields that the
// store holds, in table order, one row per real particle, vectors padded to 3
// with zeros.
template <int D>
void expect_snapshot_columns(const Particles<D>& p) {
  const std::vector<FieldColumn> columns = field_columns(p, field_group::snapshot, 3);
  const std::vector<const FieldInfo*> expected = table_fields(p.stored, field_group::snapshot);
  ASSERT_EQ(columns.size(), expected.size());
  const std::vector<std::size_t> real = real_slots(p);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const FieldInfo& info = *expected[c];
    const FieldColumn& column = columns[c];
    SCOPED_TRACE(std::string(info.name));
    EXPECT_EQ(column.name, info.name);
    EXPECT_EQ(column.description, info.description);
    EXPECT_EQ(column.unit_exponents, info.unit_exponents);
    EXPECT_EQ(column.width, info.shape == FieldShape::vector ? 3u : 1u);
    EXPECT_EQ(column.values.index(), empty_values(info.type).index());
    ASSERT_EQ(column.value_count(), real.size() * column.width);
    // The bytes of the column's rows: the field's values, then zeros.
    const std::size_t value_size = field_type_size(info.type);
    const auto* bytes = static_cast<const unsigned char*>(
        std::visit([](const auto& v) { return static_cast<const void*>(v.data()); },
                   column.values));
    std::size_t field_index = 0;
    const std::vector<SlotField> first = slot_fields(p, 0);
    while (field_index < first.size() && first[field_index].info != &info) ++field_index;
    ASSERT_LT(field_index, first.size());
    for (std::size_t k = 0; k < real.size(); ++k) {
      const std::vector<unsigned char> value = slot_fields(p, real[k])[field_index].bytes;
      const std::size_t row = k * column.width * value_size;
      ASSERT_EQ(value.size(), info.width(D) * value_size);
      EXPECT_EQ(std::memcmp(bytes + row, value.data(), value.size()), 0) << "row " << k;
      for (std::size_t i = value.size(); i < column.width * value_size; ++i)
        EXPECT_EQ(bytes[row + i], 0) << "row " << k << " byte " << i;
    }
  }
}

template <int D, unsigned Stored>
void check_store() {
  SCOPED_TRACE(::testing::Message() << D << "D, " << store_name(Stored) << " store");
  const Particles<D> p = random_store<D>(Stored, 17 * D + Stored);
  expect_store_visits_its_fields(p);
  {
    SCOPED_TRACE("checkpoint");
    expect_checkpoint_round_trip(p);
  }
  {
    SCOPED_TRACE("migration record");
    expect_migration_round_trip(p);
  }
  {
    SCOPED_TRACE("halo record");
    expect_halo_round_trip<D, Stored>(p);
  }
  {
    SCOPED_TRACE("snapshot columns");
    expect_snapshot_columns(p);
  }
}

TEST(FieldTable, NewtonianStoreReachesCheckpointRecordsAndSnapshots) {
  check_store<1, newtonian_store>();
  check_store<2, newtonian_store>();
  check_store<3, newtonian_store>();
}

TEST(FieldTable, RelativisticStoreReachesCheckpointRecordsAndSnapshots) {
  check_store<1, relativistic_store>();
  check_store<2, relativistic_store>();
  check_store<3, relativistic_store>();
}

TEST(FieldTable, PotentialStoreReachesCheckpointRecordsAndSnapshots) {
  check_store<1, potential_store>();
  check_store<2, potential_store>();
  check_store<3, potential_store>();
}

TEST(FieldTable, StoresHoldTheirSchemesFieldsOnly) {
  for (const unsigned stored : {newtonian_store, relativistic_store, potential_store}) {
    SCOPED_TRACE(store_name(stored));
    Particles<2> p;
    p.store_groups(stored);
    p.resize(4);
    // Looked at as a store of every group, the fields of other groups are empty.
    p.stored = field_group::every_scheme | field_group::potential;
    p.for_each_field([&](const auto& field, const FieldInfo& info) {
      EXPECT_EQ(field.size(), (info.groups & stored) ? 4u : 0u) << info.name;
    });
  }
  EXPECT_EQ(scheme_group("newtonian"), field_group::newtonian);
  EXPECT_EQ(scheme_group("special_relativistic"), field_group::relativistic);
  EXPECT_EQ(scheme_group("none"), 0u);
  EXPECT_EQ(halo_group_of(newtonian_store), field_group::halo_newtonian);
  EXPECT_EQ(halo_group_of(potential_store), field_group::halo_newtonian);
  EXPECT_EQ(halo_group_of(relativistic_store), field_group::halo_relativistic);
}

TEST(FieldTable, NamesAreUniqueAndEveryFieldIsRebuiltOrRestartStateThatMigrates) {
  std::set<std::string> names;
  for (std::size_t k = 0; k < particle_field_count; ++k) {
    const FieldInfo& field = particle_field(k);
    SCOPED_TRACE(std::string(field.name));
    EXPECT_FALSE(field.name.empty());
    EXPECT_FALSE(field.description.empty());
    EXPECT_TRUE(names.insert(std::string(field.name)).second) << "dataset name used twice";
    // Some store holds it.
    EXPECT_TRUE(field.in(field_group::every_scheme | field_group::potential));
    if (field.in(field_group::rebuilt)) {
      // Never written and never sent.
      EXPECT_FALSE(field.in(field_group::snapshot | field_group::checkpoint |
                            field_group::migrate | field_group::halo_newtonian |
                            field_group::halo_relativistic));
    } else {
      EXPECT_TRUE(field.in(field_group::checkpoint)) << "not in the checkpoint";
      EXPECT_TRUE(field.in(field_group::migrate)) << "does not migrate";
    }
    // The relativistic halo copies carry their whole state.
    const bool relativistic_state =
        field.in(field_group::relativistic) && !field.in(field_group::rebuilt);
    EXPECT_TRUE(!relativistic_state || field.in(field_group::halo_relativistic))
        << "not in the relativistic halo";
    // A halo record travels between ranks of its scheme, and its fields migrate.
    EXPECT_TRUE(!field.in(field_group::halo_newtonian) || field.in(field_group::newtonian));
    EXPECT_TRUE(!field.in(field_group::halo_relativistic) || field.in(field_group::relativistic));
    EXPECT_TRUE(!field.in(field_group::halo_newtonian | field_group::halo_relativistic) ||
                field.in(field_group::migrate));
    // Only f64 fields are vectors (Vec<D>).
    EXPECT_TRUE(field.shape == FieldShape::scalar || field.type == FieldType::f64);
  }
  for (const char* name : {"Coordinates", "Velocities", "Accelerations", "Masses", "Density",
                           "InternalEnergy", "SmoothingLength", "ParticleIDs", "TreeKey"})
    EXPECT_TRUE(names.count(name)) << name;
}

// The bytes of the members of the fields of `group`, as the store holds them.
template <int D>
std::size_t member_bytes(unsigned group) {
  Particles<D> p;
  p.store_groups(field_group::every_scheme | field_group::potential);
  p.resize(1);
  std::size_t bytes = 0;
  p.for_each_field([&](const auto& field, const FieldInfo& info) {
    EXPECT_EQ(sizeof(field[0]), field_type_size(info.type) * info.width(D)) << info.name;
    if (info.in(group)) bytes += sizeof(field[0]);
  });
  return bytes;
}

template <int D>
void expect_record_sizes() {
  SCOPED_TRACE(D);
  for (const unsigned group : {field_group::migrate, field_group::halo_newtonian,
                               field_group::halo_relativistic, field_group::checkpoint,
                               field_group::snapshot}) {
    SCOPED_TRACE(group);
    std::size_t sum = 0;
    for (std::size_t k = 0; k < particle_field_count; ++k)
      if (particle_field(k).in(group))
        sum += field_type_size(particle_field(k).type) * particle_field(k).width(D);
    EXPECT_EQ(record_bytes(D, group), sum);
    EXPECT_EQ(record_bytes(D, group), member_bytes<D>(group));
  }
  EXPECT_EQ(sizeof(FieldBytes<D, field_group::migrate>), record_bytes(D, field_group::migrate));
  EXPECT_EQ(sizeof(FieldBytes<D, field_group::halo_newtonian>),
            record_bytes(D, field_group::halo_newtonian));
  EXPECT_EQ(sizeof(FieldBytes<D, field_group::halo_relativistic>),
            record_bytes(D, field_group::halo_relativistic));
  EXPECT_LT(record_bytes(D, field_group::halo_newtonian),
            record_bytes(D, field_group::halo_relativistic));
}

TEST(FieldTable, RecordBytesAreTheSumOfTheFieldSizes) {
  expect_record_sizes<1>();
  expect_record_sizes<2>();
  expect_record_sizes<3>();
}

}  // namespace
}  // namespace kilonova
