# The 3D Sedov-Taylor blast in one octant (the seed's set-up): the blast sits
# at the origin of the box 0 < x, y, z < 0.5 with reflecting faces, holding
# E/8 of a blast of E = 1. 32 particles per side: the spacing of 64^3 in the
# unit box, at an eighth of the cost. Exact shock radius at t = 0.1: 0.4585.
Problem:
  type: sedov
  dimension: 3
  particles_per_side: 32
  box_size: 0.5
  octant: true
  lattice: cubic
  energy: 1.0
  ambient_density: 1.0
  ambient_pressure: 1.0e-5
SPH:
  kernel: M4
  eta: 1.2
  grad_h: true           # grad-h terms (Price 2012): h varies by an order of
                         # magnitude across the blast
  conductivity: 1.0      # artificial conductivity (Price 2008): without it the
                         # unresolved blast core lags the shock (-4.9% at 32^3)
EOS:
  gamma: 1.6666666666666667
Boundary:
  x: reflecting
  y: reflecting
  z: reflecting
TimeIntegration:
  end_time: 0.1
Output:
  directory: out/sedov_octant
  times: [0.05]
  status_every: 50
