#include "eos/tabulated.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace kilonova {

namespace {

constexpr double minus_infinity = -std::numeric_limits<double>::infinity();
constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

// log10 that sends non-positive and NaN arguments below every axis, so that
// they clamp to its lower end instead of propagating NaN.
double log10_or_floor(double x) {
  return x > 0.0 ? std::log10(x) : minus_infinity;
}

// Values within this distance of an axis end (in the axis' own variable, log10
// for rho and T) count as on the table: they are round-off, not clamps.
double edge_tolerance(double edge) {
  return 1e-12 * (1.0 + std::abs(edge));
}

// Closes an HDF5 object when it leaves scope.
class Hid {
 public:
  Hid(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Hid() {
    if (id_ >= 0) close_(id_);
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 prints its error stack on every failed call; the reader reports its own
// errors, so it silences the stack while it probes the file.
class SilenceHdf5Errors {
 public:
  SilenceHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~SilenceHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }
  SilenceHdf5Errors(const SilenceHdf5Errors&) = delete;
  SilenceHdf5Errors& operator=(const SilenceHdf5Errors&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

std::string shape_string(const std::vector<hsize_t>& dims) {
  std::string text = "(";
  for (std::size_t i = 0; i < dims.size(); ++i) text += (i ? ", " : "") + std::to_string(dims[i]);
  return text + (dims.size() == 1 ? ",)" : ")");
}

class TableReader {
  static hid_t open(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
      throw InputError(fmt::format("EOS table '{}': no such file", path));
#if H5_VERSION_GE(1, 12, 0)
    const htri_t is_hdf5 = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
    const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
#endif
    if (is_hdf5 <= 0) throw InputError(fmt::format("EOS table '{}': not an HDF5 file", path));
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) throw InputError(fmt::format("EOS table '{}': cannot open it", path));
    return file;
  }

 public:
  explicit TableReader(const std::string& path) : path_(path), file_(open(path), H5Fclose) {}

  // A numeric dataset of the given shape (an empty shape also accepts a
  // one-element 1-D dataset, as stellarcollapse files store their counts).
  std::vector<double> read(const std::string& name, const std::vector<hsize_t>& expected,
                           const char* layout) const {
    if (H5Lexists(file_.get(), name.c_str(), H5P_DEFAULT) <= 0)
      throw InputError(fmt::format("EOS table '{}': dataset '{}' is missing", path_, name));
    const Hid set(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.valid())
      throw InputError(fmt::format("EOS table '{}': '{}' is not a dataset", path_, name));
    const Hid type(H5Dget_type(set.get()), H5Tclose);
    const H5T_class_t type_class = H5Tget_class(type.get());
    if (type_class != H5T_INTEGER && type_class != H5T_FLOAT)
      throw InputError(fmt::format("EOS table '{}': dataset '{}' is not numeric", path_, name));
    const Hid space(H5Dget_space(set.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0)
      throw InputError(
          fmt::format("EOS table '{}': dataset '{}' has no simple shape", path_, name));
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    const bool scalar_ok = expected.empty() && (rank == 0 || (rank == 1 && dims[0] == 1));
    if (!scalar_ok && dims != expected)
      throw InputError(fmt::format("EOS table '{}': dataset '{}' has shape {}; expected {} {}",
                                   path_, name, shape_string(dims), layout,
                                   shape_string(expected)));
    hsize_t count = 1;
    for (hsize_t d : dims) count *= d;
    std::vector<double> values(count);
    if (count > 0 &&
        H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
      throw InputError(fmt::format("EOS table '{}': cannot read dataset '{}'", path_, name));
    return values;
  }

  std::size_t read_count(const std::string& name, std::size_t minimum) const {
    const double value = read(name, {}, "one value")[0];
    if (!(value >= static_cast<double>(minimum)) || value != std::floor(value) || value > 1e7)
      throw InputError(
          fmt::format("EOS table '{}': dataset '{}' is {}; expected a whole number >= {}", path_,
                      name, value, minimum));
    return static_cast<std::size_t>(value);
  }

  std::vector<double> read_axis(const std::string& name, std::size_t n) const {
    std::vector<double> axis = read(name, {n}, "the length of the count, ");
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(axis[i]))
        throw InputError(fmt::format("EOS table '{}': {}[{}] is not finite", path_, name, i));
      if (i > 0 && !(axis[i] > axis[i - 1]))
        throw InputError(fmt::format("EOS table '{}': {} is not strictly increasing at index {}",
                                     path_, name, i));
    }
    return axis;
  }

  std::vector<double> read_table(const std::string& name, std::size_t n_ye, std::size_t n_temp,
                                 std::size_t n_rho) const {
    std::vector<double> table = read(name, {n_ye, n_temp, n_rho}, "[ye][temp][rho] =");
    for (std::size_t i = 0; i < table.size(); ++i)
      if (!std::isfinite(table[i]))
        throw InputError(fmt::format("EOS table '{}': {}[{}][{}][{}] is not finite", path_, name,
                                     i / (n_rho * n_temp), (i / n_rho) % n_temp, i % n_rho));
    return table;
  }

 private:
  std::string path_;
  Hid file_;
};

}  // namespace

// ---------------------------------------------------------------- reader ---

TabulatedEos::TabulatedEos(const std::string& path, double ye) : path_(path), ye_(ye) {
  const SilenceHdf5Errors silence;
  const TableReader file(path);
  const std::size_t n_rho = file.read_count("pointsrho", 2);
  const std::size_t n_temp = file.read_count("pointstemp", 2);
  const std::size_t n_ye = file.read_count("pointsye", 1);
  logrho_ = file.read_axis("logrho", n_rho);
  logtemp_ = file.read_axis("logtemp", n_temp);
  ye_axis_ = file.read_axis("ye", n_ye);
  energy_shift_ = file.read("energy_shift", {}, "one value")[0];
  if (!std::isfinite(energy_shift_))
    throw InputError(fmt::format("EOS table '{}': energy_shift is not finite", path));
  logpress_ = file.read_table("logpress", n_ye, n_temp, n_rho);
  logenergy_ = file.read_table("logenergy", n_ye, n_temp, n_rho);
  cs2_ = file.read_table("cs2", n_ye, n_temp, n_rho);
  Position where;
  if (!std::isfinite(ye) || locate(ye_axis_, ye, where))
    throw InputError(fmt::format("EOS table '{}': Y_e = {} is outside the table's [{}, {}]", path,
                                 ye, ye_axis_.front(), ye_axis_.back()));
}

double TabulatedEos::rho_min() const {
  return std::pow(10.0, logrho_.front());
}
double TabulatedEos::rho_max() const {
  return std::pow(10.0, logrho_.back());
}
double TabulatedEos::temperature_min() const {
  return std::pow(10.0, logtemp_.front()) * constants::MeV_in_K;
}
double TabulatedEos::temperature_max() const {
  return std::pow(10.0, logtemp_.back()) * constants::MeV_in_K;
}

bool TabulatedEos::locate(const std::vector<double>& axis, double value, Position& where) {
  const std::size_t n = axis.size();
  if (n == 1) {
    where = {0, 0, 0.0};
    return !(std::abs(value - axis[0]) <= edge_tolerance(axis[0]));
  }
  if (!(value >= axis.front())) {  // also NaN
    where = {0, 1, 0.0};
    return !(value >= axis.front() - edge_tolerance(axis.front()));
  }
  if (value >= axis.back()) {
    where = {n - 2, n - 1, 1.0};
    return value > axis.back() + edge_tolerance(axis.back());
  }
  const auto above = std::upper_bound(axis.begin(), axis.end(), value);
  const std::size_t i = static_cast<std::size_t>(above - axis.begin()) - 1;
  where = {i, i + 1, (value - axis[i]) / (axis[i + 1] - axis[i])};
  return false;
}

bool TabulatedEos::locate_column(double rho, double ye, Column& c) const {
  const bool rho_clamped = locate(logrho_, log10_or_floor(rho), c.rho);
  const bool ye_clamped = locate(ye_axis_, ye, c.ye);
  return rho_clamped || ye_clamped;
}

// Bilinear in (log rho, Y_e) at one temperature node.
double TabulatedEos::node(const std::vector<double>& field, const Column& c, std::size_t temp_index,
                          double rho_t) const {
  const std::size_t n_rho = logrho_.size(), plane = n_rho * logtemp_.size();
  const std::size_t row = temp_index * n_rho;
  const double* lower = field.data() + c.ye.index * plane + row;
  const double a = (1.0 - rho_t) * lower[c.rho.index] + rho_t * lower[c.rho.next];
  if (c.ye.t == 0.0) return a;
  const double* upper = field.data() + c.ye.next * plane + row;
  const double b = (1.0 - rho_t) * upper[c.rho.index] + rho_t * upper[c.rho.next];
  return (1.0 - c.ye.t) * a + c.ye.t * b;
}

double TabulatedEos::at(const std::vector<double>& field, const Column& c, const Position& temp,
                        double rho_t) const {
  const double lower = node(field, c, temp.index, rho_t);
  if (temp.t == 0.0) return lower;
  return (1.0 - temp.t) * lower + temp.t * node(field, c, temp.next, rho_t);
}

// At fixed (log rho, Y_e) the trilinear interpolant is piecewise linear in
// log T, so: bisection over the temperature nodes keeps a bracket
// field(lo) <= target < field(hi) (it needs no monotonicity, only the sign
// change, so a table with a non-monotone column still gives a root), and the
// root inside the bracketing cell is that of a straight line.
bool TabulatedEos::solve_temperature(const std::vector<double>& field, const Column& c,
                                     double target, Position& temp) const {
  const std::size_t n = logtemp_.size();
  std::size_t lo = 0, hi = n - 1;
  double f_lo = node(field, c, lo), f_hi = node(field, c, hi);
  if (!(target >= f_lo)) {  // also NaN
    temp = {0, 1, 0.0};
    return !(target >= f_lo - edge_tolerance(f_lo));
  }
  if (target >= f_hi) {
    temp = {n - 2, n - 1, 1.0};
    return target > f_hi + edge_tolerance(f_hi);
  }
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    const double f_mid = node(field, c, mid);
    if (f_mid <= target)
      lo = mid, f_lo = f_mid;
    else
      hi = mid, f_hi = f_mid;
  }
  temp = {lo, hi, std::clamp((target - f_lo) / (f_hi - f_lo), 0.0, 1.0)};
  return false;
}

// Everything at a located point. The derivatives are those of the
// interpolant inside its cell:
//   dP/du|rho   = P dlp/dy / ((u + shift) dle/dy),
//   dP/drho|u   = (P / rho) (dlp/dx - dlp/dy dle/dx / dle/dy),
// with x = log10 rho, y = log10 T, lp = logpress, le = logenergy.
EosState TabulatedEos::state_at(const Column& c, const Position& temp, bool& clamped) const {
  const double x = logrho_[c.rho.index] + c.rho.t * (logrho_[c.rho.next] - logrho_[c.rho.index]);
  const double y = logtemp_[temp.index] + temp.t * (logtemp_[temp.next] - logtemp_[temp.index]);
  const double lp = at(logpress_, c, temp), le = at(logenergy_, c, temp);
  double cs2 = at(cs2_, c, temp);
  if (!(cs2 >= 0.0)) cs2 = 0.0, clamped = true;

  EosState s;
  s.density = std::pow(10.0, x);
  s.pressure = std::pow(10.0, lp);
  s.internal_energy = std::pow(10.0, le) - energy_shift_;
  s.temperature = std::pow(10.0, y) * constants::MeV_in_K;
  s.sound_speed = std::sqrt(cs2);

  const double dy = logtemp_[temp.next] - logtemp_[temp.index];
  const double dlp_dy = (node(logpress_, c, temp.next) - node(logpress_, c, temp.index)) / dy;
  const double dle_dy = (node(logenergy_, c, temp.next) - node(logenergy_, c, temp.index)) / dy;
  const double dx = logrho_[c.rho.next] - logrho_[c.rho.index];
  const double dlp_dx = (at(logpress_, c, temp, 1.0) - at(logpress_, c, temp, 0.0)) / dx;
  const double dle_dx = (at(logenergy_, c, temp, 1.0) - at(logenergy_, c, temp, 0.0)) / dx;
  if (dle_dy > 0.0) {  // else the interpolant does not define T(u) here: leave NaN
    s.dP_du_at_rho = s.pressure * dlp_dy / ((s.internal_energy + energy_shift_) * dle_dy);
    s.dP_drho_at_u = s.pressure / s.density * (dlp_dx - dlp_dy * dle_dx / dle_dy);
  }
  return s;
}

EosState TabulatedEos::state_at_inputs(const Column& c, const Position& temp, bool clamped,
                                       double rho, double EosState::*input, double value) const {
  EosState s = state_at(c, temp, clamped);
  if (clamped) {
    count_clamp();
  } else {  // the inputs themselves, not their round trip through log10
    s.density = rho;
    s.*input = value;
  }
  return s;
}

EosState TabulatedEos::evaluate(double rho, double u, double ye) const {
  Column c;
  bool clamped = locate_column(rho, ye, c);
  Position temp;
  clamped |= solve_temperature(logenergy_, c, log10_or_floor(u + energy_shift_), temp);
  return state_at_inputs(c, temp, clamped, rho, &EosState::internal_energy, u);
}

EosState TabulatedEos::evaluate_at_temperature(double rho, double temperature, double ye) const {
  Column c;
  bool clamped = locate_column(rho, ye, c);
  Position temp;
  clamped |= locate(logtemp_, log10_or_floor(temperature / constants::MeV_in_K), temp);
  return state_at_inputs(c, temp, clamped, rho, &EosState::temperature, temperature);
}

double TabulatedEos::internal_energy(double rho, double pressure, double ye) const {
  Column c;
  bool clamped = locate_column(rho, ye, c);
  Position temp;
  clamped |= solve_temperature(logpress_, c, log10_or_floor(pressure), temp);
  if (clamped) count_clamp();
  return std::pow(10.0, at(logenergy_, c, temp)) - energy_shift_;
}

// ---------------------------------------------------------------- writer ---

namespace {

void check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5 error while writing " + what);
}

void write_array(hid_t file, const std::string& name, hid_t type, const void* data,
                 const std::vector<hsize_t>& dims) {
  const Hid space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  const Hid set(
      H5Dcreate2(file, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!set.valid()) throw std::runtime_error("HDF5 error while creating " + name);
  check(H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
}

void write_string_attribute(hid_t object, const char* name, const std::string& value) {
  const Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1));
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  const Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  const Hid attr(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                 H5Aclose);
  if (!attr.valid()) throw std::runtime_error(std::string("HDF5 error while creating ") + name);
  check(H5Awrite(attr.get(), type.get(), value.empty() ? " " : value.c_str()), name);
}

std::vector<double> log_axis(double lo, double hi, std::size_t n) {
  std::vector<double> axis(n);
  for (std::size_t i = 0; i < n; ++i)
    axis[i] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
  axis.back() = hi;
  return axis;
}

void check_grid(const EquationOfState& eos, const TableGrid& g) {
  if (!eos.has_temperature())
    throw InputError(
        fmt::format("eos-table: equation of state '{}' defines no temperature; cannot tabulate it",
                    eos.name()));
  auto positive_range = [](double lo, double hi, const char* what) {
    if (!(lo > 0.0) || !(hi > lo) || !std::isfinite(hi))
      throw InputError(
          fmt::format("eos-table: {} range [{}, {}] must satisfy 0 < min < max", what, lo, hi));
  };
  positive_range(g.rho_min, g.rho_max, "density");
  positive_range(g.temperature_min, g.temperature_max, "temperature");
  if (g.n_rho < 2 || g.n_temperature < 2)
    throw InputError("eos-table: the density and temperature axes need at least 2 points each");
  if (g.ye.empty()) throw InputError("eos-table: the Y_e axis needs at least one value");
  for (std::size_t i = 0; i < g.ye.size(); ++i) {
    if (!(g.ye[i] >= 0.0 && g.ye[i] <= 1.0))
      throw InputError(fmt::format("eos-table: Y_e = {} is outside [0, 1]", g.ye[i]));
    if (i > 0 && !(g.ye[i] > g.ye[i - 1]))
      throw InputError("eos-table: the Y_e values must be strictly increasing");
  }
  const double points = static_cast<double>(g.n_rho) * static_cast<double>(g.n_temperature) *
                        static_cast<double>(g.ye.size());
  if (points > 2e7)
    throw InputError(fmt::format("eos-table: {} grid points is too many (at most 2e7)", points));
}

}  // namespace

void write_stellarcollapse_table(const EquationOfState& eos, const TableGrid& grid,
                                 const std::string& path) {
  check_grid(eos, grid);
  const std::size_t n_rho = grid.n_rho, n_temp = grid.n_temperature, n_ye = grid.ye.size();
  const std::size_t plane = n_rho * n_temp, total = plane * n_ye;
  const std::vector<double> logrho =
      log_axis(std::log10(grid.rho_min), std::log10(grid.rho_max), n_rho);
  const std::vector<double> logtemp =
      log_axis(std::log10(grid.temperature_min / constants::MeV_in_K),
               std::log10(grid.temperature_max / constants::MeV_in_K), n_temp);

  // One Y_e plane: the EOS has no composition.
  std::vector<double> pressure(plane), energy(plane), cs2(plane), dedt(plane), dpdrhoe(plane),
      dpderho(plane), gamma(plane);
  // The edge nodes at the grid's bounds as given, not their round trip through
  // log10, so that a grid on an EOS's domain edge stays inside it.
  const auto axis_value = [](const std::vector<double>& axis, std::size_t k, double lo, double hi,
                             double scale) {
    return k == 0 ? lo : k + 1 == axis.size() ? hi : std::pow(10.0, axis[k]) * scale;
  };
  for (std::size_t j = 0; j < n_temp; ++j) {
    const double T =
        axis_value(logtemp, j, grid.temperature_min, grid.temperature_max, constants::MeV_in_K);
    for (std::size_t i = 0; i < n_rho; ++i) {
      const double rho = axis_value(logrho, i, grid.rho_min, grid.rho_max, 1.0);
      const std::size_t k = i + n_rho * j;
      const EosState s = eos.evaluate_at_temperature(rho, T);
      const double c2 = s.sound_speed * s.sound_speed;
      if (!(s.pressure > 0.0) || !std::isfinite(s.pressure) || !std::isfinite(s.internal_energy) ||
          !std::isfinite(c2))
        throw InputError(fmt::format(
            "eos-table: '{}' at rho = {:g} g/cm^3, T = {:g} K gives P = {:g}, u = {:g}, "
            "c_s = {:g}; the table needs P > 0 and finite u and c_s",
            eos.name(), rho, T, s.pressure, s.internal_energy, s.sound_speed));
      pressure[k] = s.pressure;
      energy[k] = s.internal_energy;
      cs2[k] = c2;
      gamma[k] = rho * c2 / s.pressure;
      // de/dT|rho in erg/g/MeV (stellarcollapse's unit), by central differences,
      // one-sided (second order) on the first and last rows: the probes stay
      // on the grid's T range, which may end on the EOS's domain edge.
      constexpr double step = 1e-4;
      const auto u_at = [&](double offset) {
        return eos.evaluate_at_temperature(rho, T * (1 + offset * step)).internal_energy;
      };
      const double du_dT = j == 0            ? (-3 * s.internal_energy + 4 * u_at(1) - u_at(2)) / 2
                           : j + 1 == n_temp ? (3 * s.internal_energy - 4 * u_at(-1) + u_at(-2)) / 2
                                             : (u_at(1) - u_at(-1)) / 2;
      dedt[k] = du_dT / (step * T) * constants::MeV_in_K;
      dpdrhoe[k] = s.dP_drho_at_u;
      dpderho[k] = s.dP_du_at_rho;
      if (!std::isfinite(dpdrhoe[k]))
        dpdrhoe[k] = (eos.evaluate(rho * (1 + step), s.internal_energy).pressure -
                      eos.evaluate(rho * (1 - step), s.internal_energy).pressure) /
                     (2 * step * rho);
      if (!std::isfinite(dpderho[k])) {
        const double du = step * std::max(std::abs(s.internal_energy), 1e-300);
        dpderho[k] = (eos.evaluate(rho, s.internal_energy + du).pressure -
                      eos.evaluate(rho, s.internal_energy - du).pressure) /
                     (2 * du);
      }
    }
  }

  // energy_shift: 0 if every u > 0 (the log then holds u itself); if some
  // u < 0, 2 |min u|, so that min u + shift = |min u|; if min u = 0, the
  // smallest positive u (1 erg/g if there is none).
  double shift = 0.0;
  const double u_min = *std::min_element(energy.begin(), energy.end());
  if (u_min < 0.0) {
    shift = -2.0 * u_min;
  } else if (u_min == 0.0) {
    shift = 1.0;
    double smallest = std::numeric_limits<double>::infinity();
    for (double u : energy)
      if (u > 0.0) smallest = std::min(smallest, u);
    if (std::isfinite(smallest)) shift = smallest;
  }

  auto repeat = [&](const std::vector<double>& one_plane, auto transform) {
    std::vector<double> all(total);
    for (std::size_t n = 0; n < n_ye; ++n)
      for (std::size_t k = 0; k < plane; ++k) all[n * plane + k] = transform(one_plane[k]);
    return all;
  };
  const auto identity = [](double v) { return v; };
  const std::vector<double> zeros(total, 0.0);

  const std::string temporary = path + ".tmp";
  const SilenceHdf5Errors silence;
  hid_t file = H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw InputError(fmt::format("eos-table: cannot create '{}'", temporary));
  try {
    const std::vector<hsize_t> one{1}, dims3{n_ye, n_temp, n_rho};
    const int counts[3] = {static_cast<int>(n_rho), static_cast<int>(n_temp),
                           static_cast<int>(n_ye)};
    const int have_rel_cs2 = 0;  // cs2 is the Newtonian dP/drho|s
    write_array(file, "pointsrho", H5T_NATIVE_INT, &counts[0], one);
    write_array(file, "pointstemp", H5T_NATIVE_INT, &counts[1], one);
    write_array(file, "pointsye", H5T_NATIVE_INT, &counts[2], one);
    write_array(file, "have_rel_cs2", H5T_NATIVE_INT, &have_rel_cs2, one);
    write_array(file, "energy_shift", H5T_NATIVE_DOUBLE, &shift, one);
    write_array(file, "logrho", H5T_NATIVE_DOUBLE, logrho.data(), {n_rho});
    write_array(file, "logtemp", H5T_NATIVE_DOUBLE, logtemp.data(), {n_temp});
    write_array(file, "ye", H5T_NATIVE_DOUBLE, grid.ye.data(), {n_ye});
    auto write3 = [&](const char* name, const std::vector<double>& values) {
      write_array(file, name, H5T_NATIVE_DOUBLE, values.data(), dims3);
    };
    write3("logpress", repeat(pressure, [](double p) { return std::log10(p); }));
    write3("logenergy", repeat(energy, [&](double u) { return std::log10(u + shift); }));
    write3("cs2", repeat(cs2, identity));
    write3("gamma", repeat(gamma, identity));
    write3("dedt", repeat(dedt, identity));
    write3("dpdrhoe", repeat(dpdrhoe, identity));
    write3("dpderho", repeat(dpderho, identity));
    for (const char* name : {"entropy", "munu", "muhat", "mu_e", "mu_p", "mu_n", "Xa", "Xh", "Xn",
                             "Xp", "Abar", "Zbar"})
      write3(name, zeros);
    write_string_attribute(file, "kilonova_source_eos", eos.name());
    write_string_attribute(
        file, "kilonova_note",
        "Tabulated by kilonova from an EOS without composition: every Y_e plane is the same. "
        "entropy, munu, muhat, mu_e, mu_p, mu_n, Xa, Xh, Xn, Xp, Abar and Zbar are not defined "
        "by the source EOS and are written as zeros. Units: logrho log10 g/cm^3, logtemp log10 "
        "MeV, logpress log10 dyn/cm^2, logenergy log10(eps + energy_shift) with eps in erg/g, "
        "cs2 cm^2/s^2 (Newtonian), dedt erg/g/MeV, dpdrhoe dyn cm/g, dpderho g/cm^3.");
  } catch (...) {
    H5Fclose(file);
    std::remove(temporary.c_str());
    throw;
  }
  if (H5Fclose(file) < 0) {
    std::remove(temporary.c_str());
    throw std::runtime_error("eos-table: cannot close " + temporary);
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace kilonova
