# An isothermal atmosphere at rest in a uniform field g = -1 along y, between
# reflecting walls at y = 0 and y = 1, periodic in x: rho = exp(-y/H),
# P = c^2 rho with c = 1, H = c^2/g = 1. Hydrostatic equilibrium: the gas
# stays at rest and keeps its profile (tests/validation/test_external_potential.py).
Problem:
  type: atmosphere
  dimension: 2
  base_density: 1.0
  sound_speed: 1.0
  height: 1.0
  width: 0.25
  resolution: 64
SPH:
  kernel: M4
  grad_h: true
EOS:
  type: ideal_gas
  gamma: 1.6666666666666667
ExternalPotential:
  type: uniform
  acceleration: [0.0, -1.0]
Boundary:
  x: periodic
  y: reflecting
TimeIntegration:
  end_time: 10.0           # 10 sound-crossing times of the box
Output:
  directory: out/atmosphere
  times: [1.0, 2.0, 5.0]
  status_every: 200
