#!/bin/bash
# Slurm template: the 3D Rayleigh-Plateau box at L/h = 128 (8e6 particles).
# Submit:       sbatch --export=ALL,CASE=cases/rp3d_L128.yaml jobs/rp3d.slurm
# A chain:      bash jobs/chain.sh 6 jobs/rp3d.slurm --export=ALL,CASE=cases/rp3d_L128.yaml
# Size it first: python -m parsph plan cases/rp3d_L128.yaml
# Slabs along x allow at most floor(L / (2.3 h)) ranks (55 at L/h = 128), so the
# rest of each node's cores are Numba threads inside the ranks (hybrid).
#SBATCH --job-name=parsph-rp3d
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=8
#SBATCH --cpus-per-task=8
#SBATCH --time=24:00:00
#SBATCH --output=%x-%j.out
# SIGTERM 2 min before the limit: the run stops within 10 steps with a checkpoint
#SBATCH --signal=TERM@120
CASE=${CASE:-cases/rp3d_L128.yaml}
source jobs/parsph_run.sh
