#pragma once
// Particle storage, structure of arrays: one array per field, indexed by the
// particle's current slot (slots are permuted to follow a space-filling curve).
#include <cstdint>
#include <vector>

#include "core/vec.hpp"

namespace kilonova {

template <int D>
struct Particles {
  std::vector<Vec<D>> x;      // position
  std::vector<Vec<D>> v;      // velocity
  std::vector<Vec<D>> a;      // acceleration (relativistic scheme: dS/dt)
  std::vector<double> m;      // mass
  std::vector<double> rho;    // density
  std::vector<double> u;      // specific internal energy
  std::vector<double> du;     // du/dt
  std::vector<double> P;      // pressure
  std::vector<double> cs;     // sound speed
  std::vector<double> h;      // smoothing length
  std::vector<double> omega;  // grad-h factor 1 + h/(D rho) drho/dh (1 for frozen particles)
  std::vector<double> vsig;   // maximum signal velocity over neighbours
  std::vector<double> divv;   // velocity divergence (SPH estimate), to drift rho and h
  // P/(Omega rho^2) of the last force evaluation (relativistic: P/(Omega N^2)).
  std::vector<double> pressure_term;
  std::vector<std::uint64_t> id;
  std::vector<std::uint8_t> frozen;  // 1: not evolved (frozen layer, or mirror ghost)
  // Mirror ghosts of reflecting walls: bit i of ghost_flip set = mirrored along
  // axis i (0 for a real particle); ghost_source = slot of the real particle.
  // A distributed run's halo copies (particles of other ranks) carry
  // halo_copy in ghost_flip and are their own source: like ghosts they are
  // neighbours only, and their frozen flag is that of the original.
  std::vector<std::uint8_t> ghost_flip;
  std::vector<std::uint32_t> ghost_source;
  // Block time steps: the particle's time bin (step = interval / 2^bin) and its
  // current step on the integer timeline, [step_begin, step_begin + step_length).
  std::vector<std::uint8_t> bin;
  std::vector<std::uint64_t> step_begin, step_length;
  // Work of the particle's last force evaluation (its neighbour count): the
  // weight a distributed run balances its ranks by.
  std::vector<float> cost;
  // Morton key of the last tree sort: slots stay in (sort_key, id) order
  // until the next sort, while the tree is refitted to moved particles.
  std::vector<std::uint64_t> sort_key;
  // Special-relativistic scheme only (empty in Newtonian runs, so they pay
  // nothing): computing-frame baryon density N (m is then the baryon number
  // nu and rho the rest-frame density n), canonical momentum S and energy
  // epsilon per baryon, the dissipative part of d(epsilon)/dt, the rate of
  // epsilon beyond v.dS/dt of the last kick, the Lorentz factor and the
  // enthalpy per baryon w = 1 + u + P/n.
  bool relativistic = false;
  std::vector<double> N;
  std::vector<Vec<D>> S;
  std::vector<double> epsilon, depsilon, thermal_rate, lorentz, enthalpy;

  std::size_t size() const { return x.size(); }

  void resize(std::size_t n) {
    for_each_field([n](auto& field) { field.resize(n); });
  }

  static constexpr std::uint8_t halo_copy = 0x80;

  bool is_ghost(std::size_t a) const { return ghost_flip[a] != 0; }
  bool is_halo_copy(std::size_t a) const { return (ghost_flip[a] & halo_copy) != 0; }
  bool is_mirror_ghost(std::size_t a) const { return (ghost_flip[a] & ~halo_copy) != 0; }
  // Integrated here: a particle of this rank (no ghost, no halo copy), not frozen.
  bool evolved(std::size_t a) const { return !frozen[a] && ghost_flip[a] == 0; }

  // The real particle a slot stands for: itself, or a ghost's source.
  std::uint32_t source_of(std::uint32_t a) const { return is_ghost(a) ? ghost_source[a] : a; }

  // Reorders every field so that new slot i holds old slot order[i]; ghost
  // sources follow their particles.
  void permute(const std::vector<std::uint32_t>& order) {
    for_each_field([&order](auto& field) {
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
    for_each_field([&kept](auto& field) {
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
  template <class F>
  void for_each_field(F&& f) {
    f(x), f(v), f(a), f(m), f(rho), f(u), f(du), f(P), f(cs), f(h), f(omega), f(vsig), f(divv),
        f(pressure_term), f(id), f(frozen), f(ghost_flip), f(ghost_source), f(bin), f(step_begin),
        f(step_length), f(cost), f(sort_key);
    if (relativistic) f(N), f(S), f(epsilon), f(depsilon), f(thermal_rate), f(lorentz), f(enthalpy);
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
