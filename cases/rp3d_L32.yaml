# Paper section 3.1 at a test-size resolution: the 3D Rayleigh-Plateau box at
# L/h = 32, h/dr = 1.5625 (125 000 particles, 3 950 liquid). The paper reports
# break-up near t+ = 5.5 at L/h = 64; DS2005 6.49 (ligament 0.05 r0).
scene: rayleigh_plateau
dim: 3
resolution: {L_over_h: 32, h_over_dr: 1.5625}
flow: {We: 1.4, Re: 18, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.0}
time: {end: 8.0, output_every: 0.2, max_steps: null}
output: {dir: runs/rp3d_L32}
checkpoint: {every_minutes: 10.0, keep: 2}
rayleigh_plateau: {r0: 0.1, u0: 1.0}
