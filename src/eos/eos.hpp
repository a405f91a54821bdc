#pragma once
// The equation-of-state interface the hydro calls: batched over particles so
// the virtual call is paid once per array, not once per particle.
#include <memory>
#include <span>
#include <string>

namespace kilonova {

class ParameterSchema;
class Parameters;

class EquationOfState {
 public:
  virtual ~EquationOfState() = default;
  virtual std::string name() const = 0;
  // Pressure and sound speed from density and specific internal energy.
  virtual void pressure_and_sound_speed(std::span<const double> rho, std::span<const double> u,
                                        std::span<double> pressure,
                                        std::span<double> sound_speed) const = 0;
  // Specific internal energy of a state given by (rho, P): for initial conditions.
  virtual double internal_energy(double rho, double pressure) const = 0;
};

void declare_eos_parameters(ParameterSchema& schema);
std::unique_ptr<EquationOfState> make_eos(const Parameters& params);

}  // namespace kilonova
