# Paper section 3.1 at a test-size resolution: the 3D Rayleigh-Plateau box at
# L/h = 32, h/dr = 1.5625 (125 000 particles, 4 000 liquid). The paper reports
# break-up near t+ = 5.5 at L/h = 64; DS2005 6.49 (ligament 0.05 r0).
# epsilon = 0.5 (eq. 2.20, one of the paper's Fig. 2 rows): with p_b in eq. 2.12
# (the tensile floor) the thread beaded without it at L/h <= 32 and gas entered
# it (1.98 at L/h 24, 3.37 at 32); with it 4.22 and 4.15, both phases within
# 1 %. At the transport-velocity defaults these 3D break-ups are not yet
# re-measured (docs/validation.md). --set flow.epsilon=0 for row 1.
scene: rayleigh_plateau
dim: 3
resolution: {L_over_h: 32, h_over_dr: 1.5625}
flow: {We: 1.4, Re: 18, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.5}
time: {end: 8.0, output_every: 0.2, max_steps: null}
output: {dir: runs/rp3d_L32}
checkpoint: {every_minutes: 10.0, keep: 2}
rayleigh_plateau: {r0: 0.1, u0: 1.0}
