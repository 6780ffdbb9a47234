# The paper's 2D resolution study (Figs. 7 and 8) with a stiff liquid, s_l = 60 u0
# (density error below 1 %; at s_l = 10 u0 the weak compressibility hides the
# resolution trend, see the README). L/h = 32 and 64 were run case by case here
# (0.80 and 1.04); the whole study, with L/h = 128 (~330 000 steps of 65 536
# particles), takes about 4 h on 2 cores:
#   python -m parsph study studies/rp2d_s60.yaml
base: cases/rp2d_L64.yaml
vary: {key: resolution.L_over_h, values: [32, 64, 128]}
set: ["flow.sound_speed_l=60", "time.end=1.6", "time.output_every=0.05",
      "checkpoint.every_minutes=10"]
ranks: 2
threads: 1
dir: runs/study_rp2d_s60
reference: richardson
