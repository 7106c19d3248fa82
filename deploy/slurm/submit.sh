#!/bin/bash
# shellcheck disable=SC2015
# deploy/slurm/submit.sh CAMPAIGN N [OUT]
#
# Runs the campaign as a Slurm job array of N shards (deploy/slurm/sweep.sbatch; task K
# writes OUT/shard-K) and a merge job that writes the single-process result into OUT
# [default out/<campaign file stem>] once every task has succeeded. Prints both job ids.
# Run it from the directory the jobs should work in (they get the same working
# directory); it creates logs/ there for the job logs and for logs/asgism-JOBID.env,
# which deploy/slurm/rerun-shard.sh reads.
#
# Environment: ASGISM_CPUS_PER_TASK (CPUs and worker threads per task, default 1), and
# any of sbatch's own, e.g. SBATCH_PARTITION, SBATCH_TIMELIMIT, SBATCH_ACCOUNT.
# Bad input (no campaign file, N not ≥ 1, no Slurm on the PATH, ...): one line on
# stderr, exit status 2, nothing submitted.
set -euo pipefail
# shellcheck source=deploy/slurm/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

[ $# -ge 2 ] && [ $# -le 3 ] || die "usage: submit.sh CAMPAIGN N [OUT]"
CAMPAIGN=$1 SHARDS=$2
[ -f "$CAMPAIGN" ] && [ -r "$CAMPAIGN" ] || die "$CAMPAIGN: no such campaign file"
[[ $SHARDS =~ ^[0-9]+$ ]] && ((10#$SHARDS >= 1)) ||
    die "N = $SHARDS: expected the number of shards, a whole number ≥ 1"
SHARDS=$((10#$SHARDS))
stem=$(basename "$CAMPAIGN")
OUT=${3:-out/${stem%.toml}}
CPUS=${ASGISM_CPUS_PER_TASK:-1}
[[ $CPUS =~ ^[0-9]+$ ]] && ((10#$CPUS >= 1)) ||
    die "ASGISM_CPUS_PER_TASK = $CPUS: expected a whole number ≥ 1"
CPUS=$((10#$CPUS))
need_slurm
command -v asgism >/dev/null 2>&1 ||
    die "asgism is not on the PATH (the jobs run \`asgism\`): install it or add it to PATH"
# A task asking for more CPUs than any node has would pend forever (PartitionConfig).
maxcpus=$(sinfo -h ${SBATCH_PARTITION:+-p "$SBATCH_PARTITION"} -o '%c' 2>/dev/null |
    tr -dc '0-9\n' | sort -n | tail -n 1)
if [ -n "$maxcpus" ] && ((CPUS > maxcpus)); then
    die "ASGISM_CPUS_PER_TASK = $CPUS: no node of the partition has more than $maxcpus CPUs"
fi
# Absolute paths: the jobs do not depend on where they start.
CAMPAIGN=$(cd "$(dirname "$CAMPAIGN")" && pwd)/$stem
case $OUT in /*) ;; *) OUT=$PWD/$OUT ;; esac
[ ! -e "$OUT/samples.csv" ] ||
    die "$OUT: already holds a merged campaign (samples.csv); choose another OUT"
mkdir -p logs

MERGE=""
jid=$(submit_tasks "0-$((SHARDS - 1))")
deps=afterok
for ((k = 0; k < SHARDS; k++)); do deps+=":${jid}_$k"; done
if ! MERGE=$(submit_merge "$deps"); then
    scancel "$jid" || true
    echo "submit.sh: the merge job was refused, so sweep job $jid was cancelled" >&2
    exit 1
fi
write_record "$jid"
echo "sweep job $jid (tasks ${jid}_0..${jid}_$((SHARDS - 1)) -> $OUT/shard-K), merge job $MERGE -> $OUT"
echo "logs: logs/sweep-${jid}_K.out, logs/merge-$MERGE.out; rerun a failed task K: $(dirname "$0")/rerun-shard.sh $jid K"
