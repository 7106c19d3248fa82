#!/bin/bash
# One shard of an asgism campaign per task of a Slurm job array. Submitted by
#   deploy/slurm/submit.sh CAMPAIGN N [OUT]
# as `sbatch --array=0-<N-1> --cpus-per-task=C deploy/slurm/sweep.sbatch CAMPAIGN N OUT`:
# task K runs shard K of N (the samples i with i mod N = K) into OUT/shard-K, and
# continues it (--resume) when it ran before: a requeue, or deploy/slurm/rerun-shard.sh.
#SBATCH --job-name=asgism-sweep
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=logs/sweep-%A_%a.out
set -euo pipefail
campaign=$1 shards=$2 out=$3
exec asgism sweep "$campaign" --shard "$SLURM_ARRAY_TASK_ID/$shards" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --no-figures --out "$out/shard-$SLURM_ARRAY_TASK_ID"
