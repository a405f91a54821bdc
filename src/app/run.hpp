#pragma once
#include "core/params.hpp"
#include "driver/simulation.hpp"

namespace kilonova {

// Runs the problem of `params` in the dimension and with the kernel it names.
void run_simulation(const Parameters& params, const RunOptions& options);

}  // namespace kilonova
