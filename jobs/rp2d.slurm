#!/bin/bash
# Slurm template: the 2D Rayleigh-Plateau study case on several nodes.
# Submit with:  sbatch --export=CASE=cases/rp2d_L512.yaml jobs/rp2d.slurm
# One MPI rank per core (NUMBA_NUM_THREADS=1), or one rank per socket with
# threads (set --ntasks-per-node to the sockets and NUMBA_NUM_THREADS to the cores per socket).
#SBATCH --job-name=parsph-rp2d
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=32
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --output=%x-%j.out
# SIGTERM 2 min before the limit: the run stops within 10 steps with a checkpoint
# and summary.json; resubmit with PARSPH_ARGS="--restart latest" to continue
#SBATCH --signal=TERM@120
set -euo pipefail
CASE=${CASE:-cases/rp2d_L512.yaml}
# site modules providing MPI and parallel HDF5 (names vary by cluster):
# module load openmpi hdf5/parallel
source .venv/bin/activate
export NUMBA_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$PWD/.numba_cache}
srun python -m parsph "$CASE" ${PARSPH_ARGS:-}
