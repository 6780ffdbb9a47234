# Taylor-Green decay rate against exp(-4 nu k^2 t) across resolutions.
base: cases/taylor_green2d.yaml
vary: {key: resolution.L_over_h, values: [16, 32, 64]}
threads: 2
dir: runs/study_taylor_green
