#include "app/run.hpp"

#include "kernels/kernels.hpp"

namespace kilonova {

namespace {
template <int D>
void run_in_dimension(const Parameters& params, const RunOptions& options) {
  with_kernel(params.string("SPH", "kernel"), [&](auto kernel) {
    Simulation<D, decltype(kernel)> simulation(params, options);
    simulation.run();
  });
}
}  // namespace

void run_simulation(const Parameters& params, const RunOptions& options) {
  switch (params.integer("Problem", "dimension")) {
    case 1:
      return run_in_dimension<1>(params, options);
    case 2:
      return run_in_dimension<2>(params, options);
    case 3:
      return run_in_dimension<3>(params, options);
  }
}

}  // namespace kilonova
