# The paper's 2D resolution study (Figs. 7 and 8) at the shipped defaults: the
# projected start, the sound speed derived from the 1 % density-error target
# (23.9, 29.3, 33.8, 41.4, 47.8 u0 at L/h = 32, 48, 64, 96, 128), the tensile
# floor p_b = B [1 - 0.99^7] (physics/eos.py), cfl 1 and capillary number 0.5,
# epsilon = 0, snapshots every 0.05 t+, to t+ = 1.5. About 13 min on 2 ranks to
# L/h = 64, 20 min more for 96 and 36 min for 128; a finished case is kept on a
# second call, a stopped one continues from its checkpoint (every 10 minutes).
# The same study before the floor: studies/rp2d_resolution_p_b0.yaml.
#   python -m parsph study studies/rp2d_resolution_defaults.yaml
base: cases/rp2d_L64.yaml
vary: {key: resolution.L_over_h, values: [32, 48, 64, 96, 128]}
set: ["time.end=1.5", "time.output_every=0.05", "checkpoint.every_minutes=10"]
ranks: 2
threads: 1
dir: runs/study_rp2d_tensile_floor
reference: richardson
