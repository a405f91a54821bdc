# Sod shock tube in 3D: the 1D states in a thin box periodic in y and z,
# frozen layers at the x ends, checked against the 1D exact solution.
#
# The rarefaction stretches the cubic lattice 2.3 times along x only. With
# eta = 1.2 (58 neighbours) the M4 kernel then spans little more than one
# stretched layer, and the summation density of the rarefied gas carries a
# lattice error that does not fall with resolution (L1(rho) = 0.030 at 50, 100
# and 160 particles per unit length). eta = 1.5 (113 neighbours) resolves it.
Problem:
  type: sod
  dimension: 3
  resolution: 100          # particles per unit length in the left state
  transverse_width: 0.14
SPH:
  kernel: M4
  eta: 1.5
EOS:
  gamma: 1.4
Boundary:
  x: frozen
  y: periodic
  z: periodic
TimeIntegration:
  end_time: 0.2
Output:
  directory: out/sod3d
  status_every: 50
