#pragma once
// `kilonova eos-table`: tabulates an equation of state with a temperature in
// the stellarcollapse.org HDF5 format (see docs/eos.md ("Tabulated")).
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "eos/eos.hpp"
#include "eos/tabulated.hpp"

namespace kilonova {

struct EosTableOptions {
  std::string output;                  // --output FILE.h5 (required)
  TableGrid grid;                      // --rho-min/--rho-max/--n-rho, --T-min/--T-max/--n-T, --ye
  std::vector<std::string> overrides;  // -P EOS:key=value
  std::set<std::string> given;         // the grid options given; the others are defaults
};

// Fits the grid's bounds to the (rho, T) domain of `eos` (helmholtz: its
// table's, tabulated: its file's; the others have no edge): a bound not given
// is cut to the domain (on an axis outside it, the domain's edges are taken),
// and a given one outside it is an InputError naming the option and the range.
void fit_grid_to_domain(EosTableOptions& options, const EquationOfState& eos);

// Builds the EOS to tabulate from the parsed options.
using EosTableFactory = std::function<std::unique_ptr<EquationOfState>(const EosTableOptions&)>;

// The default factory: make_eos from the -P EOS:... overrides in cgs
// (EOS:type defaults to maxwell_boltzmann); an EOS without temperature is an
// InputError.
std::unique_ptr<EquationOfState> make_eos_for_table(const EosTableOptions& options);

// Parses the options after the word "eos-table"; bad ones throw InputError.
EosTableOptions parse_eos_table_options(const std::vector<std::string>& args);

// Parses `args`, builds the EOS with `factory`, fits the grid to it, writes
// the table and prints a one-line summary; returns the exit code (0; --help
// prints the usage).
int run_eos_table_command(const std::vector<std::string>& args,
                          const EosTableFactory& factory = make_eos_for_table);

extern const char* const eos_table_usage;

}  // namespace kilonova
