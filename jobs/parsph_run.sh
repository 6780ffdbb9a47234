#!/bin/bash
# The body every parsph Slurm template shares (sourced by jobs/*.slurm).
# In: CASE (case file), optional PARSPH_ARGS (extra arguments, e.g. --set ...).
# One command line serves a fresh run and every restart (--restart auto), so the
# jobs of a chain (jobs/chain.sh) are identical; a run already at its end does nothing.
set -euo pipefail
# site modules providing Open MPI and parallel HDF5 (names vary by cluster):
# module load openmpi hdf5/parallel
source .venv/bin/activate
# srun does not inherit --cpus-per-task since Slurm 22.05: pass it on explicitly
export SRUN_CPUS_PER_TASK=${SLURM_CPUS_PER_TASK:-1}
export NUMBA_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export OMP_NUM_THREADS=1
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$PWD/.numba_cache}
# parallel file systems (Lustre, GPFS) and HDF5's file locking do not mix
export HDF5_USE_FILE_LOCKING=FALSE
RUN_DIR=$(python -m parsph plan "$CASE" ${PARSPH_ARGS:-} | python -c 'import sys, yaml; print(yaml.safe_load(sys.stdin)["output"]["dir"])')
if [ -f "$RUN_DIR/summary.json" ] && python -c 'import json, sys; sys.exit(0 if json.load(open(sys.argv[1]))["status"] == "completed" else 1)' "$RUN_DIR/summary.json"; then
  echo "parsph: $RUN_DIR has completed; nothing to do"
  exit 0
fi
# compile the kernels once into the shared cache before the ranks start
python -m parsph compile "$CASE" ${PARSPH_ARGS:-}
# a failing rank ends the whole step; parsph checks SLURM_NTASKS against its communicator
srun --kill-on-bad-exit=1 -c "$SRUN_CPUS_PER_TASK" python -m parsph "$CASE" --restart auto ${PARSPH_ARGS:-}
