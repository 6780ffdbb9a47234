# The resolution axis of the stability map around the paper's 2D case, on 2
# ranks (the paper_neighbourhood map's other axes at L/h = 32 are in
# paper_neighbourhood.yaml). To t+ = 1, through the first pinch-off.
#   python -m parsph stability stability/paper_resolution.yaml
# L/h = 64 takes about 8 minutes here, L/h = 128 about 2.5 hours; a cell that is
# stopped continues from its checkpoint (every 10 minutes) at the next call.
base: cases/rp2d_L64.yaml
set: ["resolution.L_over_h=32", "time.end=1.0", "time.output_every=0.5", "checkpoint.at_end=false",
      "checkpoint.every_minutes=10"]
dir: runs/stability_resolution
ranks: 2
axes:
  resolution.L_over_h: [32, 64, 128]
quick:
  axes:
    resolution.L_over_h: [32, 64]
