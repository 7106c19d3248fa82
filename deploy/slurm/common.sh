# shellcheck shell=bash disable=SC2015
# Shared by submit.sh and rerun-shard.sh (sourced, not run).

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

# A one-line error, exit status 2 (bad input; nothing was submitted).
die() {
    echo "$(basename "$0"): $*" >&2
    exit 2
}

need_slurm() {
    local c
    for c in sbatch squeue scontrol; do
        command -v "$c" >/dev/null 2>&1 ||
            die "$c is not on the PATH: run this on a Slurm login node (or load its module)"
    done
}

# The record of a submission, written by submit.sh to logs/asgism-JOBID.env (shell
# variables CAMPAIGN SHARDS OUT CPUS MERGE), read by rerun-shard.sh.
record_file() { echo "logs/asgism-$1.env"; }

write_record() { # JOBID
    local f tmp
    f=$(record_file "$1")
    tmp="$f.tmp.$$"
    printf 'CAMPAIGN=%q\nSHARDS=%q\nOUT=%q\nCPUS=%q\nMERGE=%q\n' \
        "$CAMPAIGN" "$SHARDS" "$OUT" "$CPUS" "$MERGE" >"$tmp"
    mv -f "$tmp" "$f"
}

# Submits one or more tasks of the sweep array; prints the job id.
submit_tasks() { # ARRAY-SPEC
    local jid
    jid=$(sbatch --parsable --array="$1" --cpus-per-task="$CPUS" \
        "$here/sweep.sbatch" "$CAMPAIGN" "$SHARDS" "$OUT")
    echo "${jid%%;*}"
}

# Submits the merge of all shards, to start once every task in DEPS (afterok:A_0:B_3...)
# succeeded; prints the job id.
submit_merge() { # DEPS
    local dirs="" k jid
    for ((k = 0; k < SHARDS; k++)); do
        dirs+=" $(printf '%q' "$OUT/shard-$k")"
    done
    jid=$(sbatch --parsable --job-name=asgism-merge --dependency="$1" \
        --kill-on-invalid-dep=no --output=logs/merge-%j.out --cpus-per-task=1 \
        --wrap "exec asgism sweep merge$dirs --out $(printf '%q' "$OUT")")
    echo "${jid%%;*}"
}

# The state of a job or array task (e.g. COMPLETED, FAILED, PENDING), or nothing when
# slurmctld no longer knows it (it forgets a finished job after MinJobAge, 300 s by
# default).
job_state() { # JOBID[_K]
    { scontrol -o show job "$1" 2>/dev/null || true; } |
        grep -o 'JobState=[A-Z_]*' | head -n 1 | cut -d= -f2 || true
}
