#!/bin/bash
# Slurm template: the 2D Rayleigh-Plateau case at L/h = 512 (1.05e6 particles).
# Submit:       sbatch --export=ALL,CASE=cases/rp2d_L512.yaml jobs/rp2d.slurm
# A chain:      bash jobs/chain.sh 4 jobs/rp2d.slurm --export=ALL,CASE=cases/rp2d_L512.yaml
# Size it first: python -m parsph plan cases/rp2d_L512.yaml
# Slabs along x allow at most floor(L / (2.3 h)) ranks (222 at L/h = 512).
#SBATCH --job-name=parsph-rp2d
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=32
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --output=%x-%j.out
# SIGTERM 2 min before the limit: the run stops within 10 steps with a checkpoint
#SBATCH --signal=TERM@120
CASE=${CASE:-cases/rp2d_L512.yaml}
source jobs/parsph_run.sh
