#pragma once
// Particle storage, structure of arrays: one array per field, indexed by the
// particle's current slot (slots are permuted to follow a space-filling curve).
#include <cstdint>
#include <vector>

#include "core/fields.hpp"
#include "core/vec.hpp"

namespace kilonova {

// The C++ type holding one field of every particle.
template <int D, FieldType type, FieldShape shape>
struct FieldStorage;
template <int D>
struct FieldStorage<D, FieldType::f64, FieldShape::vector> {
  using type = std::vector<Vec<D>>;
};
template <int D>
struct FieldStorage<D, FieldType::f64, FieldShape::scalar> {
  using type = std::vector<double>;
};
template <int D>
struct FieldStorage<D, FieldType::f32, FieldShape::scalar> {
  using type = std::vector<float>;
};
template <int D>
struct FieldStorage<D, FieldType::u64, FieldShape::scalar> {
  using type = std::vector<std::uint64_t>;
};
template <int D>
struct FieldStorage<D, FieldType::u32, FieldShape::scalar> {
  using type = std::vector<std::uint32_t>;
};
template <int D>
struct FieldStorage<D, FieldType::u8, FieldShape::scalar> {
  using type = std::vector<std::uint8_t>;
};

// One member per field of the table (core/fields.hpp), named as there: x, v,
// a, m, rho, u, du, P, cs, h, omega, vsig, divv, pressure_term, id, frozen,
// the block-step bins, the ghost bookkeeping, and the special-relativistic
// N, S, epsilon, depsilon, thermal_rate, lorentz, enthalpy (m is then the
// baryon number nu and rho the rest-frame density n).
// Mirror ghosts of reflecting walls: bit i of ghost_flip set = mirrored along
// axis i (0 for a real particle); ghost_source = slot of the real particle.
// A distributed run's halo copies (particles of other ranks) carry
// halo_copy in ghost_flip and are their own source: like ghosts they are
// neighbours only, and their frozen flag is that of the original.
template <int D>
struct Particles {
#define KILONOVA_FIELD_MEMBER(member, element, shape, ...) \
  typename FieldStorage<D, FieldType::element, FieldShape::shape>::type member;
  KILONOVA_PARTICLE_FIELDS(KILONOVA_FIELD_MEMBER)
#undef KILONOVA_FIELD_MEMBER

  // The field groups this store holds: its scheme's (field_group::newtonian
  // or relativistic), and field_group::potential where the run has one; the
  // other fields stay empty, so a run pays only for its own.
  unsigned stored = field_group::newtonian;

  bool stores(const FieldInfo& field) const {
    return (field.groups & stored) != 0;
  }

  // Holds the fields of `groups` from now on (sized like the others).
  void store_groups(unsigned groups) {
    stored = groups;
    resize(size());
  }

  // f(field array, FieldInfo) for every field of the table this store holds.
  template <class F>
  void for_each_field(F&& f) {
    visit_fields(*this, f);
  }
  template <class F>
  void for_each_field(F&& f) const {
    visit_fields(*this, f);
  }

  std::size_t size() const {
    return x.size();
  }

  void resize(std::size_t n) {
    for_each_field([n](auto& field, const FieldInfo&) { field.resize(n); });
  }

  static constexpr std::uint8_t halo_copy = 0x80;

  bool is_ghost(std::size_t a) const {
    return ghost_flip[a] != 0;
  }
  bool is_halo_copy(std::size_t a) const {
    return (ghost_flip[a] & halo_copy) != 0;
  }
  bool is_mirror_ghost(std::size_t a) const {
    return (ghost_flip[a] & ~halo_copy) != 0;
  }
  // Integrated here: a particle of this rank (no ghost, no halo copy), not frozen.
  bool evolved(std::size_t a) const {
    return !frozen[a] && ghost_flip[a] == 0;
  }

  // The real particle a slot stands for: itself, or a ghost's source.
  std::uint32_t source_of(std::uint32_t a) const {
    return is_ghost(a) ? ghost_source[a] : a;
  }

  // Reorders every field so that new slot i holds old slot order[i]; ghost
  // sources follow their particles.
  void permute(const std::vector<std::uint32_t>& order) {
    for_each_field([&order](auto& field, const FieldInfo&) {
      auto copy = field;
      for (std::size_t i = 0; i < order.size(); ++i) field[i] = copy[order[i]];
    });
    std::vector<std::uint32_t> new_slot(order.size());
    for (std::size_t i = 0; i < order.size(); ++i)
      new_slot[order[i]] = static_cast<std::uint32_t>(i);
    for (std::size_t i = 0; i < order.size(); ++i)
      if (ghost_flip[i]) ghost_source[i] = new_slot[ghost_source[i]];  // real ones: unused
  }

  // Keeps the slots for which keep(slot) is true, in order.
  template <class Keep>
  void compact(Keep&& keep) {
    std::vector<std::uint32_t> kept;
    for (std::size_t i = 0; i < size(); ++i)
      if (keep(i)) kept.push_back(static_cast<std::uint32_t>(i));
    if (kept.size() == size()) return;
    for_each_field([&kept](auto& field, const FieldInfo&) {
      for (std::size_t i = 0; i < kept.size(); ++i) field[i] = field[kept[i]];
      field.resize(kept.size());
    });
  }

  // Particles evolved by the integrator (neither frozen nor ghosts).
  std::size_t count_active() const {
    std::size_t n = 0;
    for (std::size_t a = 0; a < size(); ++a) n += evolved(a);
    return n;
  }

 private:
  template <class Self, class F>
  static void visit_fields(Self& self, F& f) {
    std::size_t k = 0;
#define KILONOVA_VISIT_FIELD(member, ...) \
  if (const FieldInfo& info = particle_field(k++); self.stores(info)) f(self.member, info);
    KILONOVA_PARTICLE_FIELDS(KILONOVA_VISIT_FIELD)
#undef KILONOVA_VISIT_FIELD
  }
};

// Every particle that is evolved (not frozen, not a ghost), in slot order.
template <int D>
std::vector<std::uint32_t> evolved_particles(const Particles<D>& p) {
  std::vector<std::uint32_t> list;
  list.reserve(p.size());
  for (std::size_t a = 0; a < p.size(); ++a)
    if (p.evolved(a)) list.push_back(static_cast<std::uint32_t>(a));
  return list;
}

}  // namespace kilonova
