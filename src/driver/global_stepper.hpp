#pragma once
// The global time step: kick-drift-kick leapfrog (seed eqs. 25-29) with one
// adaptive step for every particle, the Courant and force criteria, landing
// exactly on output times.
#include <fmt/format.h>

#include <chrono>
#include <stdexcept>
#include <vector>

#include "driver/force_pipeline.hpp"
#include "driver/moving_layers.hpp"
#include "driver/outflow.hpp"
#include "driver/scheme.hpp"
#include "driver/simulation_state.hpp"
#include "hydro/forces.hpp"

namespace kilonova {

template <int D, class Kernel>
class GlobalStepper {
 public:
  GlobalStepper(SimulationState<D>& state, Scheme<D, Kernel>& scheme,
                ForcePipeline<D, Kernel>& pipeline, Outflow<D, Kernel>& outflow,
                MovingLayers<D, Kernel>& layers)
      : s_(state), scheme_(scheme), pipeline_(pipeline), outflow_(outflow), layers_(layers) {}

  struct Step {
    double dt;
    bool lands;  // on `target`
  };

  // One step toward `target` (an output time): t, step and the update count
  // advance.
  Step advance(double target) {
    const double remaining = target - s_.t;
    double dt = s_.comm().allreduce_min(global_time_step(s_.p, s_.time.cfl, s_.time.force_factor));
    bool lands = false;
    if (dt >= remaining) {
      dt = remaining, lands = true;
    } else if (dt > 0.5 * remaining) {
      dt = 0.5 * remaining;  // two equal steps rather than one long and one tiny
    }
    // A collapsing step means particles have interpenetrated or the setup is
    // under-resolved; stop with a message rather than creep on for ever.
    const double dt_floor = 1e-10 * (s_.time.end_time - s_.time.start_time);
    if (!(dt > dt_floor) && !lands)
      throw std::runtime_error(fmt::format(
          "time step collapsed to {:.3e} at t = {} (step {}); the run is under-resolved or "
          "particles interpenetrate",
          dt, s_.t, s_.step));
    kick_drift_kick(dt);
    s_.t = lands ? target : s_.t + dt;
    ++s_.step;
    s_.updates += static_cast<double>(s_.evolved_count);
    return {dt, lands};
  }

 private:
  void kick_drift_kick(double dt) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::uint32_t> evolved = evolved_particles(s_.p);
    scheme_.kick(evolved, 0.5 * dt, s_.t);
#pragma omp parallel for
    for (std::size_t k = 0; k < evolved.size(); ++k) s_.drift_particle(evolved[k], dt);
    if (layers_.any()) {
#pragma omp parallel for
      for (std::size_t a = 0; a < s_.p.size(); ++a)
        if (s_.p.frozen[a] && layers_.drifts(a)) s_.drift_particle(a, dt);
      layers_.update(s_.t, s_.t + dt);
    }
    // Particles out through an open face leave before the forces are
    // evaluated: every force the others feel afterwards has its reaction.
    outflow_.remove_leaving([&](std::size_t a) { return std::pair{s_.p.v[a], s_.p.u[a]}; });
    s_.timers.integrate += seconds_since(start);
    pipeline_.update_forces(0.5 * dt);
    s_.template check_periodic_reach<Kernel>(false);
    const auto kick = std::chrono::steady_clock::now();
    evolved = evolved_particles(s_.p);  // the tree build reorders the slots
    scheme_.kick(evolved, 0.5 * dt, s_.t + dt);
    scheme_.check_state(evolved);
    s_.timers.integrate += seconds_since(kick);
  }

  SimulationState<D>& s_;
  Scheme<D, Kernel>& scheme_;
  ForcePipeline<D, Kernel>& pipeline_;
  Outflow<D, Kernel>& outflow_;
  MovingLayers<D, Kernel>& layers_;
};

}  // namespace kilonova
