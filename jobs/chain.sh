#!/bin/bash
# Submit a chain of N identical jobs, each starting when the one before has ended
# (afterany: also after a time-limit stop, which leaves a checkpoint); each job
# continues from the latest checkpoint (--restart auto) and does nothing once the
# run has completed.
#   bash jobs/chain.sh 4 jobs/rp3d.slurm --export=ALL,CASE=cases/rp3d_L128.yaml
set -euo pipefail
N=${1:?number of jobs}; TEMPLATE=${2:?Slurm template}; shift 2
prev=$(sbatch --parsable "$@" "$TEMPLATE")
echo "submitted $prev"
for _ in $(seq 2 "$N"); do
  prev=$(sbatch --parsable --dependency=afterany:"$prev" "$@" "$TEMPLATE")
  echo "submitted $prev (after the one before)"
done
