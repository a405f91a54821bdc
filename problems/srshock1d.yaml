# Special-relativistic shock tube (Marti & Mueller problem 1; Rosswog 2010),
# c = 1, Gamma = 5/3: [P, v_x, N] = [40/3, 0, 10] left, [1e-6, 0, 1] right,
# interface at x = 0.5, t_end = 0.4, 1600 particles per unit length in the
# left state, frozen layers at both ends (docs/relativity.md).
Problem:
  type: srshock
  dimension: 1
  left_density: 10.0       # computing-frame baryon density N
  left_velocity: 0.0
  left_pressure: 13.333333333333334
  right_density: 1.0
  right_velocity: 0.0
  right_pressure: 1.0e-6
  interface: 0.5
  resolution: 1600
SPH:
  scheme: special_relativistic
  kernel: M4
  eta: 1.2
  grad_h: true             # Rosswog (2010) grad-h terms (docs/relativity.md: without them L1 is ~2x larger)
  sr_dissipation: 0.5
EOS:
  type: ideal_gas
  gamma: 1.6666666666666667
Boundary:
  x: frozen
TimeIntegration:
  end_time: 0.4
  cfl: 0.3
Output:
  directory: out/srshock1d
  status_every: 500
