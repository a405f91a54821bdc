#pragma once
// Open faces at run time (boundary/outflow.hpp): removes the particles that
// have crossed one, adds what they carried to the face's totals (exact sums
// over ranks, so the totals do not depend on the split), and keeps the
// particle counts the steppers rely on. Nothing happens without open faces.
#include <array>
#include <cstdint>
#include <vector>

#include "boundary/outflow.hpp"
#include "core/exact_sum.hpp"
#include "driver/acceleration_sources.hpp"
#include "driver/scheme.hpp"
#include "driver/simulation_state.hpp"
#include "parallel/exact_reduction.hpp"

namespace kilonova {

template <int D, class Kernel>
class Outflow {
 public:
  Outflow(SimulationState<D>& state, const Scheme<D, Kernel>& scheme,
          const AccelerationSources<D>& sources)
      : s_(state), scheme_(scheme), sources_(sources), faces_(open_faces<D>(state.boundary)) {}

  const std::vector<int>& faces() const { return faces_; }

  // Removes the evolved particles that are out through an open face, each
  // counted with the velocity and energy state(a) gives (std::pair); their
  // number on all ranks (collective where there are open faces). The slots
  // of the others keep their order; ghosts and the tree are stale until the
  // next rebuild.
  template <class State>
  std::size_t remove_leaving(State&& state) {
    if (faces_.empty()) return 0;
    Particles<D>& p = s_.p;
    std::vector<int> face(p.size(), -1);
    std::array<std::array<ExactSum, FaceOutflow::values>, 6> sums;
    std::uint64_t removed = 0, removed_evolved = 0;
    for (std::size_t a = 0; a < p.size(); ++a) {
      if (!p.evolved(a)) continue;
      face[a] = crossed_open_face(p.x[a], s_.box, s_.boundary);
      if (face[a] < 0) continue;
      const auto [v, u] = state(a);
      const auto c = scheme_.content(a, v, u);
      auto& f = sums[static_cast<std::size_t>(face[a])];
      f[0].add(c.mass);
      for (int i = 0; i < D; ++i) f[1 + i].add(c.momentum[i]);
      f[4].add(c.energy);
      f[4].add(c.mass * sources_.potential(p.x[a]));
      ++removed, ++removed_evolved;
    }
    const std::uint64_t everywhere = s_.comm().allreduce_sum(removed);
    if (everywhere == 0) return 0;
    for (const int k : faces_) {
      FaceOutflow& total = s_.outflow[static_cast<std::size_t>(k)];
      const auto& f = sums[static_cast<std::size_t>(k)];
      total.mass += allreduce_exact(f[0], s_.comm()).value();
      for (int i = 0; i < 3; ++i) total.momentum[i] += allreduce_exact(f[1 + i], s_.comm()).value();
      total.energy += allreduce_exact(f[4], s_.comm()).value();
    }
    p.compact([&](std::size_t a) { return face[a] < 0; });
    const std::uint64_t evolved_gone = s_.comm().allreduce_sum(removed_evolved);
    s_.evolved_count -= evolved_gone;
    s_.real_total -= evolved_gone;
    s_.last_force_count -= std::min<std::uint64_t>(s_.last_force_count, evolved_gone);
    return everywhere;
  }

 private:
  SimulationState<D>& s_;
  const Scheme<D, Kernel>& scheme_;
  const AccelerationSources<D>& sources_;
  std::vector<int> faces_;
};

}  // namespace kilonova
