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
  double frozen_width = 0.0;  // 0: twice the kernel reach of the widest initial particle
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

// Width of the frozen layers: the configured one, or by default twice the
// kernel reach of the particle with the largest initial smoothing length.
template <int D>
double frozen_layer_width(const Particles<D>& p, const BoundaryConfig& config,
                          double kernel_support) {
  if (config.frozen_width > 0.0) return config.frozen_width;
  const double h_max = p.size() ? *std::max_element(p.h.begin(), p.h.end()) : 0.0;
  return 2.0 * kernel_support * h_max;
}

// Marks the particles within `width` of a frozen face as frozen.
template <int D>
void mark_frozen_layers(Particles<D>& p, const Box<D>& box, const BoundaryConfig& config,
                        double width) {
  for (std::size_t a = 0; a < p.size(); ++a)
    for (int i = 0; i < D; ++i)
      if (config.axis[i] == BoundaryKind::Frozen &&
          (p.x[a][i] < width || p.x[a][i] > box.length[i] - width))
        p.frozen[a] = 1;
}

}  // namespace kilonova
