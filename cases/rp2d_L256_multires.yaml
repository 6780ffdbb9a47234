# The paper's 2D slice of cases/rp2d_L256.yaml (section 3.2) with two particle
# sizes: the finest L/h 256 (h/dr 2) in the band |y - 1/2| <= 0.25 around the
# column (the large drop reaches 2.41 r0 = 0.241 from the axis), twice the
# spacing and h outside, as cases/rp2d_L64_multires.yaml, whose answer matches
# uniform L/h 64 (docs/validation.md, "Two sizes against one"). A static band
# gains no wall time in 2D: it holds half the box, the interface's particles are
# as many as with one size, and the time step is the finest h's everywhere
# (`python -m parsph plan cases/rp2d_L256_multires.yaml --ranks 2` against
# cases/rp2d_L256.yaml); it waits for refinement that follows the interface and
# per-level time steps. Not yet run to its answer.
scene: rayleigh_plateau
dim: 2
resolution: {L_over_h: 256, h_over_dr: 2.0, coarse_factor: 2, fine_zone: cylinder, fine_radius: 0.25}
flow: {We: 1.4, Re: 18, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.0}
time: {end: 2.0, output_every: 0.1, max_steps: null}
output: {dir: runs/rp2d_L256_multires}
checkpoint: {every_minutes: 10.0, keep: 2}
rayleigh_plateau: {r0: 0.1, u0: 1.0}
