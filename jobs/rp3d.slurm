#!/bin/bash
# Slurm template: the 3D Rayleigh-Plateau box (L/h = 128: 8e6 particles).
# Submit with:  sbatch --export=CASE=cases/rp3d_L128.yaml jobs/rp3d.slurm
# Slabs are along x: at most floor(L / (2.3 h)) ranks, i.e. 55 at L/h = 128 and 27 at
# L/h = 64; use threads inside each rank (hybrid) to use more cores.
#SBATCH --job-name=parsph-rp3d
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=8
#SBATCH --cpus-per-task=8
#SBATCH --time=48:00:00
#SBATCH --output=%x-%j.out
# SIGTERM 2 min before the limit: the run stops within 10 steps with a checkpoint
# and summary.json; resubmit with PARSPH_ARGS="--restart latest" to continue
#SBATCH --signal=TERM@120
set -euo pipefail
CASE=${CASE:-cases/rp3d_L128.yaml}
# module load openmpi hdf5/parallel
source .venv/bin/activate
export NUMBA_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$PWD/.numba_cache}
srun python -m parsph "$CASE" ${PARSPH_ARGS:-}
