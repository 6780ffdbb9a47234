"""Run-directory output: HDF5 snapshots, stats.csv, summary.json (and MPI here)."""
