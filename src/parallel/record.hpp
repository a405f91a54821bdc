#pragma once
// What the decomposition and the halo exchange move between ranks: any
// trivially copyable record with a space-filling-curve key and a particle id.
#include <algorithm>
#include <concepts>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace kilonova {

template <class R>
concept KeyedRecord = std::is_trivially_copyable_v<R> && requires(const R& r) {
  { r.key } -> std::convertible_to<std::uint64_t>;
  { r.id } -> std::convertible_to<std::uint64_t>;
};

// The order a serial run holds particles in: by key, ties by id (ids are
// unique, so the order is total and independent of arrival order).
template <KeyedRecord R>
bool key_id_less(const R& a, const R& b) {
  return a.key != b.key ? a.key < b.key : a.id < b.id;
}

template <KeyedRecord R>
void sort_by_key_id(std::vector<R>& records) {
  std::sort(records.begin(), records.end(), key_id_less<R>);
}

}  // namespace kilonova
