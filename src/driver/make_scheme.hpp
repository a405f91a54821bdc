#pragma once
// The scheme SPH:scheme names (core/fields.hpp lists the names), built for
// the run's dimension and kernel.
#include <memory>
#include <stdexcept>

#include "driver/scheme.hpp"
#include "hydro/newtonian_scheme.hpp"
#include "relativity/sr_scheme.hpp"

namespace kilonova {

template <int D, class Kernel>
std::unique_ptr<Scheme<D, Kernel>> make_scheme(SimulationState<D>& state) {
  const std::string& name = state.sph.scheme;
  if (name == "newtonian") return std::make_unique<NewtonianScheme<D, Kernel>>(state);
  if (name == "special_relativistic") return std::make_unique<RelativisticScheme<D, Kernel>>(state);
  throw std::logic_error("scheme without an implementation: " + name);
}

}  // namespace kilonova
