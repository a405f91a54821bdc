#pragma once
// Particle storage, structure of arrays: one array per field, indexed by the
// particle's current slot (slots are permuted to follow a space-filling curve).
#include <cstdint>
#include <numeric>
#include <vector>

#include "core/vec.hpp"

namespace kilonova {

template <int D>
struct Particles {
  std::vector<Vec<D>> x;     // position
  std::vector<Vec<D>> v;     // velocity
  std::vector<Vec<D>> a;     // acceleration
  std::vector<double> m;     // mass
  std::vector<double> rho;   // density
  std::vector<double> u;     // specific internal energy
  std::vector<double> du;    // du/dt
  std::vector<double> P;     // pressure
  std::vector<double> cs;    // sound speed
  std::vector<double> h;     // smoothing length
  std::vector<double> vsig;  // maximum signal velocity over neighbours
  std::vector<std::uint64_t> id;
  std::vector<std::uint8_t> frozen;  // 1: boundary particle that keeps its state

  std::size_t size() const { return x.size(); }

  void resize(std::size_t n) {
    for_each_field([n](auto& field) { field.resize(n); });
  }

  // Reorders every field so that new slot i holds old slot order[i].
  void permute(const std::vector<std::uint32_t>& order) {
    for_each_field([&order](auto& field) {
      auto copy = field;
      for (std::size_t i = 0; i < order.size(); ++i) field[i] = copy[order[i]];
    });
  }

  std::size_t count_active() const {
    return size() - std::accumulate(frozen.begin(), frozen.end(), std::size_t{0});
  }

 private:
  template <class F>
  void for_each_field(F&& f) {
    f(x), f(v), f(a), f(m), f(rho), f(u), f(du), f(P), f(cs), f(h), f(vsig), f(id), f(frozen);
  }
};

}  // namespace kilonova
