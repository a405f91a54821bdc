#include "app/lattice_report.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "core/error.hpp"
#include "hydro/density.hpp"
#include "kernels/kernels.hpp"
#include "problems/glass.hpp"
#include "problems/lattice.hpp"
#include "problems/problem.hpp"

namespace kilonova {

namespace {

struct LatticeOptions {
  int dimension = 3;
  long per_side = 32;
  std::string kernel = "M4";
  double eta = 0.0;  // 0: the kernel's default
  int glass_steps = 100;
  std::vector<std::string> lattices;
};

template <class T>
T parse_number(const std::string& option, const std::string& text) {
  T value{};
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size())
    throw InputError(fmt::format("lattice {}: expected a number, got '{}'", option, text));
  return value;
}

LatticeOptions parse_options(const std::vector<std::string>& args) {
  LatticeOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (i + 1 >= args.size()) throw InputError(fmt::format("lattice {}: expects a value", arg));
    const std::string& value = args[++i];
    if (arg == "--dimension") {
      o.dimension = parse_number<int>(arg, value);
      if (o.dimension < 1 || o.dimension > 3)
        throw InputError("lattice --dimension: must be 1, 2 or 3");
    } else if (arg == "--n") {
      o.per_side = parse_number<long>(arg, value);
      if (o.per_side < 4 || o.per_side > 200) throw InputError("lattice --n: must be in [4, 200]");
    } else if (arg == "--kernel") {
      const auto& names = kernel_names();
      if (std::find(names.begin(), names.end(), value) == names.end())
        throw InputError(fmt::format("lattice --kernel: unknown kernel '{}'; allowed: {}", value,
                                     fmt::join(names, ", ")));
      o.kernel = value;
    } else if (arg == "--eta") {
      o.eta = parse_number<double>(arg, value);
      if (o.eta != 0.0 && (o.eta < 0.5 || o.eta > 3.0))
        throw InputError("lattice --eta: must be 0 (kernel default) or between 0.5 and 3");
    } else if (arg == "--glass-steps") {
      o.glass_steps = parse_number<int>(arg, value);
      if (o.glass_steps < 0 || o.glass_steps > 10000)
        throw InputError("lattice --glass-steps: must be in [0, 10000]");
    } else if (arg == "--type") {
      const auto& names = lattice_names();
      if (std::find(names.begin(), names.end(), value) == names.end())
        throw InputError(fmt::format("lattice --type: unknown lattice '{}'; allowed: {}", value,
                                     fmt::join(names, ", ")));
      o.lattices.push_back(value);
    } else {
      throw InputError(fmt::format(
          "lattice: unknown option '{}'; allowed: --dimension, --n, --type, --kernel, --eta, "
          "--glass-steps",
          arg));
    }
  }
  return o;
}

// Summation density of a lattice filling the periodic unit box with unit
// density, against the lattice's own number density.
template <class Kernel, int D>
DensityError lattice_density_error(LatticeKind kind, long per_side, double eta, int glass_steps) {
  Vec<D> box;
  for (int i = 0; i < D; ++i) box[i] = 1.0;
  const auto points = arrange_particles<D>(kind, box, std::pow(static_cast<double>(per_side), D),
                                           std::string(Kernel::name), eta, glass_steps);
  PeriodicGas<D> gas(points, box, eta, SphConfig{}.h_tolerance);
  gas.template solve_density<Kernel>();
  return density_error(gas.p.rho, 1.0);
}

template <int D>
DensityError density_error_in(const std::string& kernel, LatticeKind kind, long per_side,
                              double& eta, int glass_steps) {
  return with_kernel(kernel, [&](auto k) {
    if (eta == 0.0) eta = k.default_eta;
    return lattice_density_error<decltype(k), D>(kind, per_side, eta, glass_steps);
  });
}

}  // namespace

int run_lattice_report(const std::vector<std::string>& args) {
  LatticeOptions o = parse_options(args);
  if (o.lattices.empty()) o.lattices = lattice_names();
  fmt::print("{:<13} {:>2} {:>8} {:<11} {:>5} {:>12} {:>10} {:>10}\n", "lattice", "D", "N",
             "kernel", "eta", "mean error", "rms", "max |err|");
  for (const auto& name : o.lattices) {
    const LatticeKind kind = lattice_kind(name);
    if (!lattice_exists_in(kind, o.dimension)) {
      if (args.empty() || std::find(args.begin(), args.end(), name) == args.end()) continue;
      throw InputError(
          fmt::format("lattice --type: '{}' does not exist in {}D", name, o.dimension));
    }
    double eta = o.eta;
    const DensityError e =
        o.dimension == 1   ? density_error_in<1>(o.kernel, kind, o.per_side, eta, o.glass_steps)
        : o.dimension == 2 ? density_error_in<2>(o.kernel, kind, o.per_side, eta, o.glass_steps)
                           : density_error_in<3>(o.kernel, kind, o.per_side, eta, o.glass_steps);
    fmt::print("{:<13} {:>2} {:>8} {:<11} {:>5.2f} {:>+12.3e} {:>10.3e} {:>10.3e}\n", name,
               o.dimension, e.count, o.kernel, eta, e.mean, e.rms, e.max_abs);
  }
  return 0;
}

}  // namespace kilonova
