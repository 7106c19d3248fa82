#!/bin/bash
# shellcheck disable=SC2015
# deploy/slurm/rerun-shard.sh JOBID K
#
# Reruns task K of the sweep job JOBID (submitted by deploy/slurm/submit.sh, from the
# same directory as this is run: it reads logs/asgism-JOBID.env) after it failed, was
# cancelled or timed out. The task runs `asgism sweep ... --shard K/N --resume` again
# into the same OUT/shard-K, so it keeps every sample the first attempt finished, and
# the merge job then starts once all shards have succeeded:
#
# * while slurmctld still knows the task (for MinJobAge, 300 s by default, after it
#   ended): `scontrol requeue JOBID_K`, then `scontrol update JobId=JOBID_K
#   StartTime=now` (a requeued job is otherwise held about 120 s);
# * once slurmctld has forgotten it: a new one-task array `--array=K` of the same job
#   script (the same shard K/N: the script passes it explicitly);
#
# then the merge job's dependency is rewritten to the rerun task and the tasks still
# running or pending (a failed dependency never recovers by itself, even after its
# task is requeued and succeeds), or a new merge job is submitted if it is gone.
#
# Bad input (unknown job, a task still running or already completed): one line on
# stderr, exit status 2, nothing changed.
set -euo pipefail
# shellcheck source=deploy/slurm/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

[ $# -eq 2 ] || die "usage: rerun-shard.sh JOBID K"
jid=$1 k=$2
[[ $jid =~ ^[0-9]+$ ]] || die "JOBID = $jid: expected the sweep's job id, printed by submit.sh"
need_slurm
rec=$(record_file "$jid")
[ -f "$rec" ] || die "$rec: not found: run this from the directory submit.sh ran in"
CAMPAIGN="" SHARDS="" OUT="" CPUS="" MERGE=""
# shellcheck disable=SC1090,SC2034
source "$rec"
[[ $k =~ ^[0-9]+$ ]] && ((10#$k < SHARDS)) || die "K = $k: expected a shard 0..$((SHARDS - 1))"
k=$((10#$k))

state=$(job_state "${jid}_$k")
case $state in
FAILED | CANCELLED | TIMEOUT | NODE_FAIL | PREEMPTED | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE)
    scontrol requeue "${jid}_$k"
    scontrol update JobId="${jid}_$k" StartTime=now
    task=${jid}_$k
    what="requeued task $task (it was $state)"
    ;;
"")
    # A shard's summary.json is written once its samples are all in.
    [ ! -e "$OUT/shard-$k/summary.json" ] ||
        die "$OUT/shard-$k: complete (summary.json): nothing to rerun"
    new=$(submit_tasks "$k")
    task=${new}_$k
    what="slurmctld no longer knows task ${jid}_$k: submitted $task (a later rerun: rerun-shard.sh $new $k)"
    ;;
COMPLETED)
    die "task ${jid}_$k has completed: nothing to rerun"
    ;;
*)
    die "task ${jid}_$k is $state: nothing to rerun (cancel it first: scancel ${jid}_$k)"
    ;;
esac

# The merge waits for the rerun task and for every other task still known to slurmctld
# and not completed. (A dependency once failed stays failed in Slurm 22.05, even after
# its task is requeued and succeeds, so it is rewritten rather than left.) A task
# slurmctld has forgotten ended long ago; if it failed, the merge names its shard.
deps="afterok:$task"
for ((j = 0; j < SHARDS; j++)); do
    s=$(job_state "${jid}_$j")
    [ "$j" -eq "$k" ] || [ -z "$s" ] || [ "$s" = COMPLETED ] || deps+=":${jid}_$j"
done
if [ "$(job_state "$MERGE")" = PENDING ]; then
    scontrol update JobId="$MERGE" Dependency="$deps"
else
    MERGE=$(submit_merge "$deps")
fi
write_record "$jid"
[ -z "${new:-}" ] || write_record "$new"
echo "$what: it resumes $OUT/shard-$k; merge job $MERGE waits for ${deps#afterok:}"
