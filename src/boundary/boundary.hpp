#pragma once
// Boundary conditions per axis: periodic (minimum image in the tree walk),
// frozen layers (particles near the face keep their initial state and act as
// neighbours), or open (nothing beyond the face).
#include <algorithm>
#include <array>
#include <string>

#include "core/box.hpp"
#include "core/particles.hpp"

namespace kilonova {

class ParameterSchema;
class Parameters;

enum class BoundaryKind { Periodic, Frozen, Open };

struct BoundaryConfig {
  std::array<BoundaryKind, 3> axis{BoundaryKind::Periodic, BoundaryKind::Periodic,
                                   BoundaryKind::Periodic};
  double frozen_width = 0.0;  // 0: per particle, 1.1 times its initial kernel reach
};

void declare_boundary_parameters(ParameterSchema& schema);
BoundaryConfig read_boundary_config(const Parameters& params);

template <int D>
Box<D> make_box(const Vec<D>& length, const BoundaryConfig& config) {
  Box<D> box;
  box.length = length;
  for (int i = 0; i < D; ++i) box.periodic[i] = config.axis[i] == BoundaryKind::Periodic;
  return box;
}

// Marks the particles near a frozen face as frozen: those within the
// configured width, or by default those whose own kernel (1.1 times its reach
// at the initial h) crosses the face, so every active particle starts with
// its whole kernel inside the gas.
template <int D>
void mark_frozen_layers(Particles<D>& p, const Box<D>& box, const BoundaryConfig& config,
                        double kernel_support) {
  for (std::size_t a = 0; a < p.size(); ++a) {
    const double width =
        config.frozen_width > 0.0 ? config.frozen_width : 1.1 * kernel_support * p.h[a];
    for (int i = 0; i < D; ++i)
      if (config.axis[i] == BoundaryKind::Frozen &&
          (p.x[a][i] < width || p.x[a][i] > box.length[i] - width))
        p.frozen[a] = 1;
  }
}

}  // namespace kilonova
