# Static drop (validation): a 2D circle of radius R = 0.2 L in gas, density
# ratio 1000. Laplace: p_in - p_out = sigma / R. Times in t_c = sqrt(rho_l R^2 / sigma).
scene: drop
dim: 2
resolution: {L_over_h: 32, h_over_dr: 2.0}
flow: {sigma: 1.0, mu_l: 0.2, density_ratio: 1000, viscosity_ratio: 100, epsilon: 0.0}
time: {end: 3.0, output_every: 0.5}
output: {dir: runs/drop2d}
drop: {radius: 0.2, mode: 0, amplitude: 0.0}
