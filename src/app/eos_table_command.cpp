#include "app/eos_table_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "app/eos_command.hpp"
#include "core/error.hpp"
#include "core/params.hpp"
#include "eos/helmholtz.hpp"
#include "eos/tabulated.hpp"

namespace kilonova {

const char* const eos_table_usage =
    R"(usage: kilonova eos-table --output FILE.h5 [-P EOS:key=value ...] [options]
  Tabulates an equation of state with a temperature in the stellarcollapse.org
  HDF5 format (log-spaced rho and T, one or more Y_e planes). Units: cgs, T in K.
  -P EOS:key=value              the EOS, as in a parameter file (default
                                EOS:type=maxwell_boltzmann; also helmholtz,
                                tabulated); see `kilonova eos` and docs/eos.md
  --rho-min RHO --rho-max RHO   density range [g/cm^3]      (default 1e-12 .. 1e3)
  --n-rho N                     density points              (default 61)
  --T-min T --T-max T           temperature range [K]       (default 1e2 .. 1e9)
  --n-T N                       temperature points          (default 71)
  --ye Y[,Y...]                 electron fractions          (default 0.5)
  The ranges must lie inside the EOS's domain (helmholtz: 1e-12 <= rho Y_e <=
  1e15 g/cm^3, 1e3 <= T <= 1e13 K; tabulated: its table's extent); the
  default ones are cut to it.
)";

namespace {

double parse_real(const std::string& option, const std::string& text) {
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(value))
    throw InputError(fmt::format("eos-table {}: expected a number, got '{}'", option, text));
  return value;
}

std::size_t parse_count(const std::string& option, const std::string& text) {
  long value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size())
    throw InputError(fmt::format("eos-table {}: expected a whole number, got '{}'", option, text));
  if (value < 2 || value > 100000)
    throw InputError(fmt::format("eos-table {}: must be in [2, 100000], got {}", option, value));
  return static_cast<std::size_t>(value);
}

std::vector<double> parse_list(const std::string& option, const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    values.push_back(parse_real(option, text.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return values;
}

}  // namespace

EosTableOptions parse_eos_table_options(const std::vector<std::string>& args) {
  EosTableOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.rfind("-P", 0) == 0 && arg.size() > 2 && arg != "--param") {
      o.overrides.push_back(arg.substr(2));
      continue;
    }
    if (i + 1 >= args.size() || args[i + 1].empty())
      throw InputError(fmt::format("eos-table {}: expects a value", arg));
    const std::string& value = args[++i];
    o.given.insert(arg);
    if (arg == "--output" || arg == "-o")
      o.output = value;
    else if (arg == "--rho-min")
      o.grid.rho_min = parse_real(arg, value);
    else if (arg == "--rho-max")
      o.grid.rho_max = parse_real(arg, value);
    else if (arg == "--n-rho")
      o.grid.n_rho = parse_count(arg, value);
    else if (arg == "--T-min")
      o.grid.temperature_min = parse_real(arg, value);
    else if (arg == "--T-max")
      o.grid.temperature_max = parse_real(arg, value);
    else if (arg == "--n-T")
      o.grid.n_temperature = parse_count(arg, value);
    else if (arg == "--ye")
      o.grid.ye = parse_list(arg, value);
    else if (arg == "-P" || arg == "--param")
      o.overrides.push_back(value);
    else
      throw InputError(fmt::format(
          "eos-table: unknown option '{}'; allowed: --output, -P, --rho-min, --rho-max, "
          "--n-rho, --T-min, --T-max, --n-T, --ye",
          arg));
  }
  if (o.output.empty()) throw InputError("eos-table: --output FILE.h5 is required");
  for (const auto& item : o.overrides)
    if (item.rfind("EOS:", 0) != 0)
      throw InputError(
          fmt::format("eos-table -P {}: only EOS: keys apply (the table is in cgs)", item));
  return o;
}

std::unique_ptr<EquationOfState> make_eos_for_table(const EosTableOptions& options) {
  std::vector<std::string> overrides{"EOS:type=maxwell_boltzmann"};
  overrides.insert(overrides.end(), options.overrides.begin(), options.overrides.end());
  auto eos = make_eos(eos_parameters_from_overrides("eos-table", overrides));
  if (!eos->has_temperature())
    throw InputError(
        fmt::format("eos-table -P EOS:type={}: defines no temperature; tabulate maxwell_boltzmann, "
                    "helmholtz or tabulated",
                    eos->name()));
  return eos;
}

namespace {

// The (rho, T) rectangle an EOS holds without clamping, in g/cm^3 and K.
struct Domain {
  double rho_min = 0.0, rho_max = std::numeric_limits<double>::infinity();
  double temperature_min = 0.0, temperature_max = std::numeric_limits<double>::infinity();
};

Domain domain_of(const EquationOfState& eos) {
  if (const auto* h = dynamic_cast<const HelmholtzEos*>(&eos))
    return {h->rho_min(), h->rho_max(), h->t_min(), h->t_max()};
  if (const auto* t = dynamic_cast<const TabulatedEos*>(&eos))
    return {t->rho_min(), t->rho_max(), t->temperature_min(), t->temperature_max()};
  return {};
}

// One axis [lo, hi] of the grid against the domain's [low, high].
void fit_axis(const EosTableOptions& o, const std::string& eos, double& lo, double& hi, double low,
              double high, const char* lo_option, const char* hi_option, const char* quantity,
              const char* unit) {
  // Within rounding of an edge is on it (a bound copied from a printout).
  constexpr double tolerance = 1e-12;
  auto fit = [&](double& bound, const char* option) {
    if (!(bound > 0.0)) return;  // check_grid's error
    const bool inside = bound >= low * (1 - tolerance) && bound <= high * (1 + tolerance);
    if (!inside && o.given.count(option))
      throw InputError(
          fmt::format("eos-table {}: {:g} {} lies outside the domain of {}, {} in [{:g}, {:g}] {}",
                      option, bound, unit, eos, quantity, low, high, unit));
    bound = std::clamp(bound, low, high);  // onto the edge, or a default cut to the domain
  };
  fit(lo, lo_option);
  fit(hi, hi_option);
  // Defaults that missed the domain altogether: its whole extent instead.
  if (!(lo < hi) && std::isfinite(high)) {
    if (!o.given.count(lo_option)) lo = low;
    if (!o.given.count(hi_option)) hi = high;
  }
}

}  // namespace

void fit_grid_to_domain(EosTableOptions& options, const EquationOfState& eos) {
  const Domain d = domain_of(eos);
  TableGrid& g = options.grid;
  fit_axis(options, eos.name(), g.rho_min, g.rho_max, d.rho_min, d.rho_max, "--rho-min",
           "--rho-max", "rho", "g/cm^3");
  fit_axis(options, eos.name(), g.temperature_min, g.temperature_max, d.temperature_min,
           d.temperature_max, "--T-min", "--T-max", "T", "K");
}

int run_eos_table_command(const std::vector<std::string>& args, const EosTableFactory& factory) {
  for (const std::string& arg : args)
    if (arg == "--help" || arg == "-h") {
      std::fputs(eos_table_usage, stdout);
      return 0;
    }
  EosTableOptions options = parse_eos_table_options(args);
  const std::unique_ptr<EquationOfState> eos = factory(options);
  fit_grid_to_domain(options, *eos);
  write_stellarcollapse_table(*eos, options.grid, options.output);
  const TableGrid& g = options.grid;
  fmt::print(
      "eos-table: wrote {} ({} x {} x {} points of '{}', [ye][temp][rho]; rho {:g} .. {:g} "
      "g/cm^3, T {:g} .. {:g} K)\n",
      options.output, g.ye.size(), g.n_temperature, g.n_rho, eos->name(), g.rho_min, g.rho_max,
      g.temperature_min, g.temperature_max);
  // An EOS whose domain domain_of does not know may still have clamped.
  if (eos->clamped_evaluations() > 0)
    fmt::print(stderr,
               "eos-table: warning: {} evaluations lay outside the domain of '{}' and were "
               "clamped to its edge\n",
               eos->clamped_evaluations(), eos->name());
  return 0;
}

}  // namespace kilonova
