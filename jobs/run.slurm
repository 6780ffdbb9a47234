#!/bin/bash
# Slurm template for any case: set the nodes, tasks and threads on the sbatch line.
# Submit:  sbatch -N 1 -n 16 -c 1 --export=ALL,CASE=cases/rp2d_L128.yaml jobs/run.slurm
#SBATCH --job-name=parsph
#SBATCH --nodes=1
#SBATCH --ntasks-per-node=16
#SBATCH --cpus-per-task=1
#SBATCH --time=12:00:00
#SBATCH --output=%x-%j.out
#SBATCH --signal=TERM@120
CASE=${CASE:-cases/rp2d_L128.yaml}
source jobs/parsph_run.sh
