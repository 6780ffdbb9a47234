# Static drop: Laplace jump sigma/R across resolutions (density ratio 1000).
base: cases/drop2d.yaml
vary: {key: resolution.L_over_h, values: [16, 32, 64]}
threads: 2
dir: runs/study_drop2d
