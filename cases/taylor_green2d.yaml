# Taylor-Green vortices (validation, single phase): kinetic energy ~ exp(-4 nu k^2 t).
# Re = 20: at Re = 50 the decay is right early (-2 % to t = 0.1) but particle
# disorder adds dissipation later (+24 % over t = 0.3; no transport-velocity correction).
scene: taylor_green
dim: 2
resolution: {L_over_h: 32, h_over_dr: 2.0}
flow: {Re: 20}
time: {end: 0.3, output_every: 0.1}
output: {dir: runs/taylor_green2d}
taylor_green: {U: 1.0, wavenumber: 1}
