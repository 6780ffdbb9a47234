# The stability map around the paper's 2D case (We 1.4, Re 18, density ratio
# 1000, viscosity ratio 100, epsilon 0, derived sound speed), each axis varied
# alone, short runs to t+ = 1 (through the first pinch-off) at L/h = 32.
#   python -m parsph stability stability/paper_neighbourhood.yaml           # 25 cases; L/h = 128 alone takes hours
#   python -m parsph stability stability/paper_neighbourhood.yaml --quick   # 8 cases, a few minutes
# (the resolution axis on 2 ranks: stability/paper_resolution.yaml)
base: cases/rp2d_L64.yaml
set: ["resolution.L_over_h=32", "time.end=1.0", "time.output_every=0.5", "checkpoint.at_end=false"]
dir: runs/stability_paper
axes:
  flow.density_ratio: [1, 10, 1000, 10000]
  flow.viscosity_ratio: [1, 100]
  flow.Re: [1, 18, 100, 1000]
  flow.We: [0.1, 1.4, 10, 100]
  flow.epsilon: [0, 0.5, 0.75, 1.2]
  resolution.L_over_h: [32, 64, 128]
  sound_speed_fraction: [1.0, 0.5]
  flow.surface_tension_form: [paper, density_weighted]
quick:
  set: ["resolution.L_over_h=24", "time.end=0.5"]
  axes:
    flow.density_ratio: [10, 10000]
    flow.We: [0.1]
    flow.epsilon: [1.2]
    sound_speed_fraction: [0.5]
    time.cfl: [0.5]
    flow.surface_tension_form: [density_weighted]
