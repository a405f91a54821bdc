#pragma once
// An SPH scheme as the driver sees it: its fields, its prediction, its
// evaluation (density and h through the pipeline, then its primitive/EOS
// step and its pair forces), its kick and its totals. Chosen at run time by
// SPH:scheme (driver/make_scheme.hpp); the Newtonian scheme is in
// hydro/newtonian_scheme.hpp, the special-relativistic one in
// relativity/sr_scheme.hpp. Calls are per step, never per particle.
#include <cstdint>
#include <string_view>
#include <vector>

#include "core/vec.hpp"
#include "driver/simulation_state.hpp"
#include "io/snapshot.hpp"

namespace kilonova {

// How a force evaluation ended: done, or to be redone with wider mirror
// ghosts or a wider halo (a smoothing length outgrew them).
enum class Evaluation { done, ghosts_outgrown, halo_outgrown };

template <int D, class Kernel>
class ForcePipeline;

template <int D, class Kernel>
class Scheme {
 public:
  virtual ~Scheme() = default;

  // Its name in SPH:scheme and in the snapshots' Scheme attribute.
  virtual std::string_view name() const = 0;
  // The field group its particles store (field_group::newtonian, ...).
  virtual unsigned field_group() const = 0;
  // Whether the block stepper (driver/block_stepper.hpp) may integrate it:
  // that stepper kicks v and u by a and du/dt.
  virtual bool supports_block_steps() const = 0;

  // Refuses parameters the scheme cannot run with (InputError naming the key).
  virtual void check_parameters(const SimulationState<D>&) const {}
  // Once, after the initial conditions are placed (the scheme's own state).
  virtual void start(ForcePipeline<D, Kernel>&) {}
  // After a restart has replaced the particles: what the next step reads of
  // the last evaluation besides the particle fields.
  virtual void restarted(ForcePipeline<D, Kernel>&) {}

  // The velocities and energies the forces are evaluated with, half_dt ahead
  // of the particles' state (frozen particles as they are).
  virtual void predict(double half_dt, std::vector<Vec<D>>& v, std::vector<double>& u) = 0;
  // Density, primitive variables and forces of `active` for the given
  // velocities and energies (ghost entries refreshed).
  virtual Evaluation evaluate(ForcePipeline<D, Kernel>& pipeline, std::vector<Vec<D>>& v,
                              std::vector<double>& u, const std::vector<std::uint32_t>& active) = 0;
  // A global step's half kick of the listed particles; `time` is the time
  // the kicked state belongs to.
  virtual void kick(const std::vector<std::uint32_t>& list, double half_dt, double time) = 0;
  // After a global step's closing kick: fails if a particle's state is unphysical.
  virtual void check_state(const std::vector<std::uint32_t>&) const {}

  // What particle a carries, with velocity v and energy u (its own, or those
  // predicted to the moment it is counted): mass, momentum, kinetic plus
  // internal energy (open faces count what leaves).
  struct Content {
    double mass;
    Vec<D> momentum;
    double energy;
  };
  virtual Content content(std::size_t a, const Vec<D>& v, double u) const = 0;

  // Mass, momentum, kinetic and internal energy of the real particles, summed
  // exactly over all ranks (collective).
  virtual ConservedQuantities totals() const = 0;
  // The snapshot datasets evaluated for output (the table's columns are
  // filled from the particles already), e.g. P and c_s of the synchronised state.
  virtual void complete_snapshot(SnapshotData&) const {}
};

}  // namespace kilonova
