# The paper's 2D resolution study (Figs. 7 and 8) at the sizes a workstation
# runs in about an hour: L/h = 32, 64, 128 (h/dr = 2), s_l = 10 u0.
#   python -m parsph study studies/rp2d_resolution.yaml
base: cases/rp2d_L64.yaml
vary: {key: resolution.L_over_h, values: [32, 64, 128]}
set: ["time.output_every=0.05", "checkpoint.every_minutes=10"]
ranks: 1
threads: 2
dir: runs/study_rp2d
reference: richardson
