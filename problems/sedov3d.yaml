# Sedov-Taylor blast wave in 3D (seed section 4): E = 1 released in a balloon
# of radius 2h at the centre of the periodic unit box, rho0 = 1, P0 = 1e-5,
# gamma = 5/3. Exact shock radius at t = 0.1: 0.4585.
Problem:
  type: sedov
  dimension: 3
  particles_per_side: 64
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
  x: periodic
  y: periodic
  z: periodic
TimeIntegration:
  end_time: 0.1
Output:
  directory: out/sedov3d
  times: [0.05]
  status_every: 50
