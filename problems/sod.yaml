# Sod shock tube (seed eq. 13): gamma = 1.4, left (rho, v, P) = (1, 0, 1),
# right (0.125, 0, 0.1), interface at x = 0.5, t_end = 0.2, 800 particles per
# unit length in the left state, frozen layers at both ends.
Problem:
  type: sod
  dimension: 1
  left_density: 1.0
  left_velocity: 0.0
  left_pressure: 1.0
  right_density: 0.125
  right_velocity: 0.0
  right_pressure: 0.1
  interface: 0.5
  resolution: 800
SPH:
  kernel: M4
  eta: 1.2
  alpha: 1.0
  beta: 2.0
EOS:
  type: ideal_gas
  gamma: 1.4
Boundary:
  x: frozen
TimeIntegration:
  end_time: 0.2
  cfl: 0.3
Output:
  directory: out/sod
  times: [0.1]
  status_every: 100
