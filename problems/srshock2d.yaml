# Special-relativistic shock tube in 2D (Rosswog 2010): the 1D states in a
# thin strip periodic in y, frozen layers at the x ends, checked against the
# 1D exact solution (Marti & Mueller).
Problem:
  type: srshock
  dimension: 2
  resolution: 400          # particles per unit length in the left state
  transverse_width: 0.05
SPH:
  scheme: special_relativistic
  kernel: M4
  eta: 1.2
  grad_h: true
EOS:
  type: ideal_gas
  gamma: 1.6666666666666667
Boundary:
  x: frozen
  y: periodic
TimeIntegration:
  end_time: 0.4
Output:
  directory: out/srshock2d
  status_every: 100
