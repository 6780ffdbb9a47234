# The liquid sound speed's effect on the 2D break-up at L/h = 64 with the
# paper start (rayleigh_plateau.initial_velocity: paper) at the shipped
# defaults otherwise (cfl 1, capillary number 0.5), with the tensile floor
# held at its default for the projected start at this resolution, p_b =
# 11.09 (a given s_l below the rule's, or the literal start's own rule, would
# change it with s_l); the s_l -> infinity limit is the fit
# t_b = t_inf + a / s_l. The same sweep at p_b = 0:
# studies/rp2d_L64_paper_sound_speed.yaml. About 16 min on 2 ranks.
#   python -m parsph study studies/rp2d_L64_paper_sound_speed_floor.yaml
base: cases/rp2d_L64.yaml
vary: {key: flow.sound_speed_l, values: [20, 40, 60]}
set: ["flow.background_pressure_acts=momentum", "flow.background_pressure=11.091371770287362", "rayleigh_plateau.initial_velocity=paper", "time.end=1.3", "time.output_every=0.05",
      "checkpoint.every_minutes=10"]
ranks: 2
threads: 1
dir: runs/study_rp2d_L64_paper_sl_floor
reference: infinite_sound_speed
