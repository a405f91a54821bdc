#include "gravity/external_potential.hpp"

#include <fmt/format.h>

#include "core/params.hpp"

namespace kilonova {

void declare_external_potential_parameters(ParameterSchema& schema) {
  schema.add(string_param("ExternalPotential", "type", "none",
                          "external gravity: none, uniform (field g), point_mass (M at position, "
                          "Plummer-softened)",
                          {"none", "uniform", "point_mass"}));
  schema.add(real_list_param("ExternalPotential", "acceleration", "[0, 0, 0]",
                             "uniform: the field g (one value per dimension used)"));
  schema.add(greater_than(
      real_param("ExternalPotential", "G", 1.0, "point_mass: gravitational constant in code units"),
      0.0));
  schema.add(at_least(real_param("ExternalPotential", "mass", 0.0, "point_mass: mass M"), 0.0));
  schema.add(real_list_param("ExternalPotential", "position", "[0, 0, 0]",
                             "point_mass: position of the mass"));
  schema.add(at_least(
      real_param("ExternalPotential", "softening", 0.0, "point_mass: Plummer softening length eps"),
      0.0));
}

namespace {
std::array<double, 3> three_components(const Parameters& params, const char* key) {
  const std::vector<double> values = params.reals("ExternalPotential", key);
  if (values.size() > 3) params.fail("ExternalPotential", key, "must have at most 3 components");
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = values[i];
  return out;
}
}  // namespace

ExternalPotentialConfig read_external_potential_config(const Parameters& params) {
  ExternalPotentialConfig c;
  c.type = params.string("ExternalPotential", "type");
  c.acceleration = three_components(params, "acceleration");
  c.gravitational_constant = params.real("ExternalPotential", "G");
  c.mass = params.real("ExternalPotential", "mass");
  c.position = three_components(params, "position");
  c.softening = params.real("ExternalPotential", "softening");
  if (c.type == "none") return c;
  // The sources add to a and du/dt, the state of the Newtonian scheme.
  if (params.string("SPH", "scheme") != "newtonian")
    params.fail("ExternalPotential", "type",
                fmt::format("must be none with SPH:scheme = {} (external gravity acts on the "
                            "Newtonian scheme)",
                            params.string("SPH", "scheme")));
  if (c.type == "point_mass" && !(c.mass > 0.0))
    params.fail("ExternalPotential", "mass", "must be > 0 for type point_mass");
  return c;
}

}  // namespace kilonova
