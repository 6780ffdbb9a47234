# Static drop in 3D (validation): a sphere of radius R = 0.2 L; p_in - p_out = 2 sigma / R.
scene: drop
dim: 3
resolution: {L_over_h: 16, h_over_dr: 2.0}
flow: {sigma: 1.0, mu_l: 0.2, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.0}
time: {end: 3.0, output_every: 0.5}
output: {dir: runs/drop3d}
drop: {radius: 0.2, mode: 0, amplitude: 0.0}
