# Paper section 3.1 at a test-size resolution: the 3D Rayleigh-Plateau box at
# L/h = 32, h/dr = 1.5625 (125 000 particles, 4 000 liquid). The paper reports
# break-up near t+ = 5.5 at L/h = 64; DS2005 6.49 (ligament 0.05 r0).
# epsilon = 0.5 (eq. 2.20, one of the paper's Fig. 2 rows): without it the thread
# beads at the kernel scale at L/h <= 32, its pinch is not resolved and the liquid
# leaves the 1 % target (1.98 at L/h 24, 3.37 at 32, with the tensile floor); with
# it 4.22 and 4.15 (4.06-4.22 at L/h 32 over starts, post grids and 1.5x s_l),
# resolved, both phases within 1 % over the whole run (docs/validation.md). --set flow.epsilon=0 for row 1.
scene: rayleigh_plateau
dim: 3
resolution: {L_over_h: 32, h_over_dr: 1.5625}
flow: {We: 1.4, Re: 18, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.5}
time: {end: 8.0, output_every: 0.2, max_steps: null}
output: {dir: runs/rp3d_L32}
checkpoint: {every_minutes: 10.0, keep: 2}
rayleigh_plateau: {r0: 0.1, u0: 1.0}
