# Paper section 3.1: the 3D Rayleigh-Plateau box at L/h = 64, h/dr = 1.5625
# (1e6 particles, 31 600 liquid). Break-up near t+ = 5.5 (paper), 6.49 (DS2005).
scene: rayleigh_plateau
dim: 3
resolution: {L_over_h: 64, h_over_dr: 1.5625}
flow: {We: 1.4, Re: 18, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.0}
time: {end: 8.0, output_every: 0.25, max_steps: null}
output: {dir: runs/rp3d_L64}
rayleigh_plateau: {r0: 0.1, u0: 1.0}
