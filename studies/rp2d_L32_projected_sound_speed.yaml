# At p_b = 0 (the runs documented before the tensile floor).
# The liquid sound speed's effect on the 2D break-up at L/h = 32 with the
# projected start (rayleigh_plateau.initial_velocity: projected); compare with
# studies/rp2d_L32_paper_sound_speed.yaml. About 10 min on 1 core.
#   python -m parsph study studies/rp2d_L32_projected_sound_speed.yaml
base: cases/rp2d_L64.yaml
vary: {key: flow.sound_speed_l, values: [10, 20, 40, 60]}
set: ["flow.background_pressure=0", "resolution.L_over_h=32", "rayleigh_plateau.initial_velocity=projected", "time.end=1.3",
      "time.output_every=0.05"]
ranks: 1
threads: 1
dir: runs/study_rp2d_L32_projected_sl
reference: infinite_sound_speed
