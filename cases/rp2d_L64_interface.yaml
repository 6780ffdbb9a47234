# The 2D Rayleigh-Plateau slice of cases/rp2d_L64.yaml with the band of fine
# particles (the finest L/h 64) following the interface: within 0.1 of a
# particle that has the other phase within 2 h, twice the spacing and h
# further out; coarse particles split as the interface nears them and fine
# ones merge as it leaves (experimental; docs/method.md, "Refinement that
# follows the interface"). Against uniform L/h 64 and the static band of
# cases/rp2d_L64_multires.yaml: docs/validation.md, "Two sizes against one".
scene: rayleigh_plateau
dim: 2
resolution: {L_over_h: 64, h_over_dr: 2.0, coarse_factor: 2, fine_zone: interface, fine_radius: 0.1}
flow: {We: 1.4, Re: 18, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.0}
time: {end: 2.0, output_every: 0.1, max_steps: null}
output: {dir: runs/rp2d_L64_interface}
rayleigh_plateau: {r0: 0.1, u0: 1.0}
