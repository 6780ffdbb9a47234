# The liquid sound speed's effect on the 2D break-up at L/h = 64 with the
# projected start (the default), beside the derived 33.8 u0 of
# studies/rp2d_resolution_defaults.yaml. About 1.3 h on 1 core.
#   python -m parsph study studies/rp2d_L64_sound_speed.yaml
base: cases/rp2d_L64.yaml
vary: {key: flow.sound_speed_l, values: [20, 60]}
set: ["time.end=1.3", "time.output_every=0.05", "checkpoint.every_minutes=10"]
ranks: 1
threads: 1
dir: runs/study_rp2d_L64_projected_sl
reference: finest
