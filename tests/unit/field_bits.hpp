#pragma once
// Helpers for tests of the field table's consumers (checkpoints, snapshots,
// MPI records): random bit patterns in every field a store holds, and the raw
// bytes of a slot's fields, so that a test iterating them covers every field
// of core/fields.hpp, also those added to the table later.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <string_view>
#include <vector>

#include "core/fields.hpp"
#include "core/particles.hpp"

namespace kilonova::testing {

// Every value of every field `p` stores gets random bytes, never all zero (so
// that a value left at zero, or taken from another field, shows).
template <int D>
void fill_random_bits(Particles<D>& p, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  p.for_each_field([&](auto& field, const FieldInfo&) {
    for (auto& value : field) {
      unsigned char bytes[sizeof value];
      bool zero = true;
      for (unsigned char& b : bytes) zero &= (b = static_cast<unsigned char>(random())) == 0;
      if (zero) bytes[0] = 1;
      std::memcpy(&value, bytes, sizeof value);
    }
  });
}

// One field's value in one slot, as bytes.
struct SlotField {
  const FieldInfo* info;
  std::vector<unsigned char> bytes;

  std::string_view name() const { return info->name; }
  bool zero() const {
    for (unsigned char b : bytes)
      if (b) return false;
    return true;
  }
};

// The bytes of slot a of every field `p` stores, in table order.
template <int D>
std::vector<SlotField> slot_fields(const Particles<D>& p, std::size_t a) {
  std::vector<SlotField> out;
  p.for_each_field([&](const auto& field, const FieldInfo& info) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(&field[a]);
    out.push_back({&info, std::vector<unsigned char>(bytes, bytes + sizeof(field[a]))});
  });
  return out;
}

}  // namespace kilonova::testing
