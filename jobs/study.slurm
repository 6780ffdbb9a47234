#!/bin/bash
# Slurm template: a resolution study, each case launched with srun on the job's nodes.
# Submit with:  sbatch --export=STUDY=studies/rp2d_resolution.yaml jobs/study.slurm
# In the study file set `ranks:` to the MPI ranks per case and
# `launcher: "srun --kill-on-bad-exit=1 -n {ranks}"`; a resubmitted job continues where
# the last one stopped (completed cases are kept, interrupted ones restart from their
# checkpoints). Two minutes before the time limit Slurm sends SIGTERM to the running
# case's ranks (--signal; job steps, not this shell): parsph writes a checkpoint and
# stops, so the next job loses nothing.
#SBATCH --job-name=parsph-study
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=32
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --output=%x-%j.out
#SBATCH --signal=TERM@120
set -euo pipefail
STUDY=${STUDY:-studies/rp2d_resolution.yaml}
# module load openmpi hdf5/parallel
source .venv/bin/activate
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$PWD/.numba_cache}
export HDF5_USE_FILE_LOCKING=FALSE
export SRUN_CPUS_PER_TASK=${SLURM_CPUS_PER_TASK:-1}
# every srun of the study (its launcher) ends the whole step when one rank fails,
# even where the study file's launcher omits --kill-on-bad-exit
export SLURM_KILL_BAD_EXIT=1
python -m parsph study "$STUDY"
