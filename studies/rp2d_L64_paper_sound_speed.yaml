# At p_b = 0 (the runs documented before the tensile floor; the floor:
# studies/rp2d_L64_paper_sound_speed_floor.yaml).
# The liquid sound speed's effect on the 2D break-up at L/h = 64 with the
# paper start (rayleigh_plateau.initial_velocity: paper), at
# cfl 0.5 and capillary number 0.25 (the defaults when they ran); compare with
# studies/rp2d_L64_projected_sound_speed.yaml and with the
# derived 33.8 u0 of studies/rp2d_resolution_defaults.yaml. About 20 min on
# 2 ranks.
#   python -m parsph study studies/rp2d_L64_paper_sound_speed.yaml
base: cases/rp2d_L64.yaml
vary: {key: flow.sound_speed_l, values: [10, 20, 40, 60]}
set: ["flow.background_pressure=0", "rayleigh_plateau.initial_velocity=paper", "time.cfl=0.5", "time.capillary_number=0.25", "time.end=1.3",
      "time.output_every=0.05", "checkpoint.every_minutes=10"]
ranks: 2
threads: 1
dir: runs/study_rp2d_L64_paper_sl
reference: infinite_sound_speed
