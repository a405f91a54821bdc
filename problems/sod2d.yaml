# Sod shock tube in 2D: the 1D states in a thin box periodic in y, frozen
# layers at the x ends, checked against the 1D exact solution.
Problem:
  type: sod
  dimension: 2
  resolution: 200          # particles per unit length in the left state
  transverse_width: 0.1
SPH:
  kernel: M4
  eta: 1.2
EOS:
  gamma: 1.4
Boundary:
  x: frozen
  y: periodic
TimeIntegration:
  end_time: 0.2
Output:
  directory: out/sod2d
  status_every: 100
