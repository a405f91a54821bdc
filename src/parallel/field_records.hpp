#pragma once
// The records particles travel between ranks in, derived from the field
// table: the bytes of every field of a group, packed in table order. A
// migration record (a particle moving to its new owner, or to its row of a
// snapshot) carries every field that is not rebuilt; a halo record the group
// of the store's scheme (core/fields.hpp). A field the run's scheme does not
// store keeps its bytes zero.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/fields.hpp"
#include "core/particles.hpp"

namespace kilonova {

// The fields of `Group`, as bytes.
template <int D, unsigned Group>
struct FieldBytes {
  std::array<std::byte, record_bytes(D, Group)> bytes{};
};

// Particle a's fields of Group.
template <int D, unsigned Group>
FieldBytes<D, Group> pack_fields(const Particles<D>& p, std::size_t a) {
  FieldBytes<D, Group> r;
  std::size_t offset = 0;
  p.for_each_field([&](const auto& field, const FieldInfo& info) {
    if (!info.in(Group)) return;
    std::memcpy(r.bytes.data() + offset, &field[a], sizeof(field[a]));
    offset += sizeof(field[a]);
  });
  return r;
}

// Stores the record's fields in slot a; with `zero_others`, the stored
// fields the record lacks (ghost bookkeeping aside) become zero, as in a
// freshly sized slot.
template <int D, unsigned Group>
void unpack_fields(Particles<D>& p, std::size_t a, const FieldBytes<D, Group>& r,
                   bool zero_others) {
  std::size_t offset = 0;
  p.for_each_field([&](auto& field, const FieldInfo& info) {
    using Value = std::decay_t<decltype(field[a])>;
    if (!info.in(Group)) {
      if (zero_others && !info.in(field_group::rebuilt)) field[a] = Value{};
      return;
    }
    std::memcpy(&field[a], r.bytes.data() + offset, sizeof(Value));
    offset += sizeof(Value);
  });
}

// A particle on its way to another rank, with the key it is sorted or
// routed by (parallel/record.hpp's KeyedRecord).
template <int D>
struct ParticleRecord {
  std::uint64_t key = 0, id = 0;
  FieldBytes<D, field_group::migrate> fields;
};

template <int D>
ParticleRecord<D> pack_particle(const Particles<D>& p, std::size_t a, std::uint64_t key) {
  return {key, p.id[a], pack_fields<D, field_group::migrate>(p, a)};
}

// Stores r in slot a as a real particle of this rank.
template <int D>
void unpack_particle(Particles<D>& p, std::size_t a, const ParticleRecord<D>& r) {
  unpack_fields<D>(p, a, r.fields, false);
  p.ghost_flip[a] = 0, p.ghost_source[a] = 0;
}

}  // namespace kilonova
