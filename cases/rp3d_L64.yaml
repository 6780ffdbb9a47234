# Paper section 3.1: the 3D Rayleigh-Plateau box at L/h = 64, h/dr = 1.5625
# (1e6 particles, 31 600 liquid). Break-up near t+ = 5.5 (paper), 6.49 (DS2005).
# epsilon = 0.1 (eq. 2.20): of 0, 0.1, 0.25 and 0.5 at L/h 32 the smallest that
# keeps the gas out of the liquid (epsilon 0: 3.1 % of the liquid particles by
# t+ 2.2), and with it the small-amplitude column grows at the linear rate
# (cases/rp3d_linear.yaml: -0.8 %; epsilon 0.5: +20 %): docs/validation.md,
# "The interface term in 3D". --set flow.epsilon=0 for the paper's row 1.
scene: rayleigh_plateau
dim: 3
resolution: {L_over_h: 64, h_over_dr: 1.5625}
flow: {We: 1.4, Re: 18, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.1}
time: {end: 8.0, output_every: 0.25, max_steps: null}
output: {dir: runs/rp3d_L64}
rayleigh_plateau: {r0: 0.1, u0: 1.0}
