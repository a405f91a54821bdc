#include "problems/atmosphere.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/params.hpp"
#include "eos/eos.hpp"
#include "gravity/external_potential.hpp"
#include "problems/lattice.hpp"

namespace kilonova {

void declare_atmosphere_parameters(ParameterSchema& schema) {
  schema.add(greater_than(real_param("Problem", "base_density", 1.0, "rho0 at z = 0"), 0.0));
  schema.add(greater_than(
      real_param("Problem", "sound_speed", 1.0, "isothermal sound speed c (P = c^2 rho)"), 0.0));
  schema.add(
      greater_than(real_param("Problem", "height", 1.0, "height of the box (last axis)"), 0.0));
  schema.add(greater_than(
      real_param("Problem", "width", 0.25, "width of the box across the field (2D/3D)"), 0.0));
  schema.add(at_least(integer_param("Problem", "resolution", 64,
                                    "particles along the height (lattice spacing height / n)"),
                      8));
  schema.add(at_least(real_param("Problem", "blob_density_contrast", 1.0,
                                 "density of the blob over the atmosphere's at its height "
                                 "(1: no blob)"),
                      1.0));
  schema.add(greater_than(real_param("Problem", "blob_radius", 0.1, "radius of the blob"), 0.0));
  schema.add(
      greater_than(real_param("Problem", "blob_height", 0.6, "height of the blob's centre"), 0.0));
}

namespace {

// A cubic lattice of `resolution` layers up the height and spacings as near
// to height / resolution as divide the width.
template <int D>
struct AtmosphereLattice {
  Vec<D> box, step;
  std::array<double, D> count;  // whole numbers (no overflow before run.cpp refuses a count)

  double points() const {
    double n = 1.0;
    for (double c : count) n *= c;
    return n;
  }
};

template <int D>
AtmosphereLattice<D> atmosphere_lattice(const Parameters& params) {
  const double height = params.real("Problem", "height");
  const double width = params.real("Problem", "width");
  const long n = params.integer("Problem", "resolution");
  const double spacing = height / static_cast<double>(n);
  AtmosphereLattice<D> l;
  for (int i = 0; i < D; ++i) {
    const bool vertical = i == D - 1;
    l.box[i] = vertical ? height : width;
    l.count[i] = vertical ? static_cast<double>(n) : std::max(1.0, std::round(width / spacing));
    l.step[i] = l.box[i] / l.count[i];
  }
  return l;
}

}  // namespace

template <int D>
double atmosphere_particle_count(const Parameters& params) {
  return atmosphere_lattice<D>(params).points();
}

template <int D>
InitialConditions<D> make_atmosphere(const Parameters& params, const EquationOfState& eos,
                                     double eta) {
  const ExternalPotentialConfig field = read_external_potential_config(params);
  const double g = -field.acceleration[D - 1];
  bool along_last_axis = field.type == "uniform" && g > 0.0;
  for (int i = 0; i < D - 1; ++i) along_last_axis &= field.acceleration[i] == 0.0;
  if (!along_last_axis)
    params.fail("ExternalPotential", "acceleration",
                fmt::format("Problem:type atmosphere needs ExternalPotential:type uniform with "
                            "g along the last axis, pointing down (component {} < 0, others 0)",
                            D));
  const double rho0 = params.real("Problem", "base_density");
  const double c = params.real("Problem", "sound_speed");
  const double width = params.real("Problem", "width");
  const double scale_height = c * c / g;
  const AtmosphereLattice<D> l = atmosphere_lattice<D>(params);

  InitialConditions<D> ic;
  ic.box_length = l.box;
  const Vec<D>& step = l.step;
  std::array<long, D> count;
  for (int i = 0; i < D; ++i) count[i] = static_cast<long>(l.count[i]);
  double cell = 1.0;
  for (int i = 0; i < D; ++i) cell *= step[i];
  const std::vector<Vec<D>> points = cubic_lattice<D>(Vec<D>{}, step, count);

  const double contrast = params.real("Problem", "blob_density_contrast");
  const double blob_radius = params.real("Problem", "blob_radius");
  Vec<D> blob_centre;
  for (int i = 0; i < D - 1; ++i) blob_centre[i] = 0.5 * width;
  blob_centre[D - 1] = params.real("Problem", "blob_height");

  Particles<D>& p = ic.particles;
  append_uniform_state<D>(p, points, 1.0, 1.0, Vec<D>{}, 0.0, eta);
  const double h = eta * std::pow(cell, 1.0 / D);  // m / rho = cell everywhere
  for (std::size_t a = 0; a < p.size(); ++a) {
    double rho = rho0 * isothermal_profile(p.x[a][D - 1], scale_height);
    const double pressure = c * c * rho;
    if (contrast > 1.0 && norm(p.x[a] - blob_centre) < blob_radius) rho *= contrast;
    p.m[a] = rho * cell;
    p.rho[a] = rho;
    p.u[a] = eos.internal_energy(rho, pressure);
    p.h[a] = h;
  }
  return ic;
}

template double atmosphere_particle_count<1>(const Parameters&);
template double atmosphere_particle_count<2>(const Parameters&);
template double atmosphere_particle_count<3>(const Parameters&);

template InitialConditions<1> make_atmosphere<1>(const Parameters&, const EquationOfState&, double);
template InitialConditions<2> make_atmosphere<2>(const Parameters&, const EquationOfState&, double);
template InitialConditions<3> make_atmosphere<3>(const Parameters&, const EquationOfState&, double);

}  // namespace kilonova
