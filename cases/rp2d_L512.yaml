# Paper section 3.2: the 2D Rayleigh-Plateau slice at L/h = 512, h/dr = 2.
scene: rayleigh_plateau
dim: 2
resolution: {L_over_h: 512, h_over_dr: 2.0}
flow: {We: 1.4, Re: 18, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.0}
time: {end: 2.0, output_every: 0.1, max_steps: null}
output: {dir: runs/rp2d_L512}
rayleigh_plateau: {r0: 0.1, u0: 1.0}
