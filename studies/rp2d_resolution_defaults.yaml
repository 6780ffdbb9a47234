# The paper's 2D resolution study (Figs. 7 and 8) at the shipped defaults: the
# projected start and the sound speed derived from the 1 % density-error target
# (23.9, 29.3, 33.8 u0 at L/h = 32, 48, 64), epsilon = 0, snapshots every 0.05 t+.
# About 1 h on 1 core; add 96 and 128 for the finer points (~1 h and ~3 h more).
#   python -m parsph study studies/rp2d_resolution_defaults.yaml
base: cases/rp2d_L64.yaml
vary: {key: resolution.L_over_h, values: [32, 48, 64]}
set: ["time.end=1.3", "time.output_every=0.05", "checkpoint.every_minutes=10"]
ranks: 1
threads: 1
dir: runs/study_rp2d_defaults
reference: richardson
