# Paper section 3.1: the 3D Rayleigh-Plateau box at L/h = 128, h/dr = 1.5625
# (8e6 particles, 252 800 liquid). Break-up near t+ = 5.5 (paper), 6.49 (DS2005).
# epsilon = 0.5 (eq. 2.20, one of the paper's Fig. 2 rows): with p_b in eq. 2.12
# (the tensile floor) the thread beaded without it at L/h <= 32 and gas entered
# it (1.98 at L/h 24, 3.37 at 32); with it 4.22 and 4.15, both phases within
# 1 %. At the transport-velocity defaults these 3D break-ups are not yet
# re-measured (docs/validation.md). --set flow.epsilon=0 for row 1.
scene: rayleigh_plateau
dim: 3
resolution: {L_over_h: 128, h_over_dr: 1.5625}
flow: {We: 1.4, Re: 18, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.5}
time: {end: 8.0, output_every: 0.25, max_steps: null}
output: {dir: runs/rp3d_L128}
rayleigh_plateau: {r0: 0.1, u0: 1.0}
