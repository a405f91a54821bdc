#pragma once
// `kilonova lattice`: the summation-density error of each initial lattice.
#include <string>
#include <vector>

namespace kilonova {

// Parses the command's options (after the word "lattice") and prints the
// table; returns the exit code. Bad options throw InputError.
int run_lattice_report(const std::vector<std::string>& args);

}  // namespace kilonova
