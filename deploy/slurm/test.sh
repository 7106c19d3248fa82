#!/bin/bash
# shellcheck disable=SC2015
# deploy/slurm/test.sh [--full]: the Slurm recipe of the user guide ("On a cluster"), end
# to end, on a private single-node Slurm 22.05 cluster that this script sets up on
# this machine and tears down again. Run by .ci/run; needs root (or sudo) and Debian's
# apt; takes about a minute (plus about 20 s to install the packages).
#
# 1. Installs slurmctld slurmd slurm-client munge if missing (services not started);
#    checks that the user guide (docs/guide/cluster.md) includes deploy/slurm/sweep.sbatch.
# 2. Writes a munge key and a slurm.conf for this machine (its CPUs and memory, no
#    accounting, proctrack/linuxproc, task/none, NodeName=localhost) into a temporary
#    directory, starts munged, slurmctld and `slurmd -N localhost` there (no systemd,
#    own ports and socket: a Slurm or munge already on the machine is not touched),
#    and waits for the node to be idle.
# 3. Checks submit.sh's bad input: one line, exit 2, nothing submitted.
# 4. (a) Runs a 24-sample, 10 s campaign (campaigns/paper-robustness.toml with
#    samples = 24 and simulation.duration = 10) through submit.sh with 4 shards and
#    checks the merged samples.csv and summary.json are byte-identical to a
#    single-process `asgism sweep`.
#    (b) Submits it again, cancels task 1 while it runs (its process is frozen once
#    its first sample is written, so that the cancel lands mid-shard), checks the merge
#    is stuck (DependencyNeverSatisfied), reruns the task with
#    `deploy/slurm/rerun-shard.sh JOBID 1`, and checks that the task resumed its
#    shard and the merge gives the same bytes.
#    With --full instead: the 1,000-sample campaigns/paper-robustness.toml through
#    submit.sh with 4 shards against a single-process sweep, with both wall times.
# 5. Cancels its jobs, stops the daemons it started and removes its files, also when a
#    check fails (a trap). Exit status 0 only if every check passed.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
repo=$PWD
full=false
case ${1:-} in
--full) full=true ;;
"") ;;
*)
    echo "usage: deploy/slurm/test.sh [--full]" >&2
    exit 2
    ;;
esac

say() { echo "== slurm: $*"; }
fail() {
    echo "slurm test FAILED: $*" >&2
    exit 1
}
if [ "$(id -u)" -eq 0 ]; then
    as_root() { "$@"; }
elif command -v sudo >/dev/null 2>&1; then
    as_root() { sudo "$@"; }
else
    echo "deploy/slurm/test.sh: needs root or sudo (it installs packages and starts slurmd)" >&2
    exit 2
fi

T="" policy="" started=()
cleanup() {
    local rc=$?
    set +e
    if [ -n "$T" ] && [ -e "$T/slurm.conf" ] && [ "${#started[@]}" -gt 0 ]; then
        if [ "$rc" -ne 0 ]; then
            echo "--- slurmctld.log (last lines)"
            tail -n 15 "$T/slurmctld.log" 2>/dev/null
            for f in "$T"/work/logs/*.out; do
                [ -e "$f" ] && { echo "--- $f"; tail -n 5 "$f"; }
            done
        fi
        export SLURM_CONF=$T/slurm.conf
        jobs=$(squeue -h -o %A 2>/dev/null)
        # shellcheck disable=SC2086
        [ -z "$jobs" ] || scancel $jobs 2>/dev/null
    fi
    # Stop the daemons this script started, newest first, by their pid files.
    local i p
    for ((i = ${#started[@]} - 1; i >= 0; i--)); do
        p=$(cat "${started[$i]}" 2>/dev/null) || continue
        as_root kill "$p" 2>/dev/null
        for _ in $(seq 50); do
            as_root kill -0 "$p" 2>/dev/null || break
            sleep 0.1
        done
    done
    [ -z "$T" ] || as_root rm -rf "$T"
    [ -z "$policy" ] || as_root rm -f "$policy"
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# 1. The packages.
missing=()
for p in slurmctld slurmd slurm-client munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' ||
        missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
    say "installing ${missing[*]}"
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        # Keep the packages from starting their services: this script starts its own.
        policy=/usr/sbin/policy-rc.d
        printf '#!/bin/sh\nexit 101\n' | as_root tee "$policy" >/dev/null
        as_root chmod 755 "$policy"
    fi
    as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends "${missing[@]}" >/dev/null
    if [ -n "$policy" ]; then
        as_root rm -f "$policy"
        policy=""
    fi
fi

# The user guide's "On a cluster" shows deploy/slurm/sweep.sbatch (mdBook includes the file itself).
python3 - docs/guide/cluster.md <<'PY' || fail "docs/guide/cluster.md does not include deploy/slurm/sweep.sbatch"
import sys
page = open(sys.argv[1], encoding="utf-8").read()
sys.exit(0 if "```bash\n{{#include ../../deploy/slurm/sweep.sbatch}}\n```\n" in page else 1)
PY

# The binary the jobs run: target/release/asgism, built (or found up to date: after the
# README's `cargo test --workspace --release`, this takes a second) from these sources.
cargo build --release --bin asgism
mkdir -p "$repo/target/slurm-bin"
ln -sf "$repo/target/release/asgism" "$repo/target/slurm-bin/asgism"
export PATH="$repo/target/slurm-bin:$PATH"

# 2. The cluster: munge key, slurm.conf, daemons.
T=$(mktemp -d /tmp/asgism-slurm.XXXXXX)
chmod 711 "$T"
mkdir -p "$T/state" "$T/spool" "$T/work"
# munged wants its socket directory and key owned by the user it runs as (root).
as_root mkdir -m 755 "$T/munge"
head -c 1024 /dev/urandom | as_root tee "$T/munge/munge.key" >/dev/null
as_root chmod 400 "$T/munge/munge.key"
cpus=$(nproc)
mem=$(awk '/^MemTotal:/ { print int($2 / 1024) }' /proc/meminfo)
cat >"$T/slurm.conf" <<EOF
# Written by asgism's deploy/slurm/test.sh: one node, this machine.
ClusterName=asgismtest
SlurmctldHost=localhost
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$T/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
NodeName=localhost CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$T/slurm.conf
say "starting munged, slurmctld, slurmd ($cpus CPUs, $mem MB) in $T"
as_root munged --force --key-file="$T/munge/munge.key" --socket="$T/munge/munge.socket" \
    --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" \
    --seed-file="$T/munge/munged.seed"
started+=("$T/munge/munged.pid")
as_root env SLURM_CONF="$SLURM_CONF" slurmctld -f "$SLURM_CONF"
started+=("$T/slurmctld.pid")
as_root env SLURM_CONF="$SLURM_CONF" slurmd -f "$SLURM_CONF" -N localhost
started+=("$T/slurmd.pid")
for _ in $(seq 150); do
    [ "$(sinfo -h -n localhost -o %t 2>/dev/null)" = idle ] && break
    sleep 0.2
done
[ "$(sinfo -h -n localhost -o %t 2>/dev/null)" = idle ] || fail "the node did not become idle"

# The work directory looks like a checkout: the commands below are the user guide's ("On a cluster").
cd "$T/work"
ln -s "$repo/deploy" deploy
mkdir campaigns
cp "$repo/campaigns/paper-robustness.toml" campaigns/
submit=deploy/slurm/submit.sh

field() { # JOBID NAME: the job's field NAME, or nothing
    { scontrol -o show job "$1" 2>/dev/null || true; } |
        grep -o " $2=[^ ]*" | head -n 1 | cut -d= -f2 || true
}
state() { field "$1" JobState; }
reason() { field "$1" Reason; }

# Waits until job $1 reaches state $2 (within $3 s); fails if it ends otherwise.
wait_for() {
    local s
    for _ in $(seq $((${3:-120} * 5))); do
        s=$(state "$1")
        [ "$s" = "$2" ] && return 0
        case $s in
        COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED)
            fail "job $1 is $s, not $2"
            ;;
        esac
        if [ "$2" != PENDING ] && [ "$(reason "$1")" = DependencyNeverSatisfied ]; then
            fail "job $1 waits for a job that failed (DependencyNeverSatisfied)"
        fi
        sleep 0.2
    done
    fail "job $1 is ${s:-unknown}, not $2, after ${3:-120} s"
}

# Runs submit.sh ARGS...; sets jid and merge from the record it wrote.
submit() {
    local before
    before=$(ls logs/asgism-*.env 2>/dev/null || true)
    deploy/slurm/submit.sh "$@"
    local rec
    rec=$(comm -13 <(echo "$before") <(ls logs/asgism-*.env) | head -n 1)
    [ -n "$rec" ] || fail "submit.sh wrote no record"
    jid=${rec#logs/asgism-}
    jid=${jid%.env}
    merge=$(sed -n 's/^MERGE=//p' "$rec")
}

# The single-process result and the merged one agree byte for byte.
same_bytes() {
    local f
    for f in samples.csv summary.json; do
        cmp "$1/$f" "$2/$f" || fail "$f differs between $1 and $2"
    done
    say "$2: samples.csv and summary.json are byte-identical to the single-process $1"
}

# 3. submit.sh's bad input.
mkdir -p "$T/noslurm"
ln -s "$(command -v dirname)" "$(command -v basename)" "$T/noslurm/"
for args in "missing.toml 4" "campaigns/paper-robustness.toml 0" \
    "campaigns/paper-robustness.toml -1" "campaigns/paper-robustness.toml x" noslurm; do
    set +e
    if [ "$args" = noslurm ]; then
        err=$(PATH=$T/noslurm /bin/bash "$submit" campaigns/paper-robustness.toml 4 2>&1 >/dev/null)
    else
        # shellcheck disable=SC2086
        err=$("$submit" $args 2>&1 >/dev/null)
    fi
    rc=$?
    set -e
    [ "$rc" -eq 2 ] || fail "submit.sh $args: exit $rc, not 2 ($err)"
    [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "submit.sh $args: not one line: $err"
    [ -z "$(squeue -h -o %A)" ] || fail "submit.sh $args: submitted a job"
    echo "submit.sh $args: exit 2: $err"
done
[ ! -e logs ] || fail "submit.sh wrote logs/ on bad input"

if $full; then
    say "the 1,000-sample campaign: a single process (--jobs $cpus)"
    t0=$(date +%s.%N)
    asgism sweep campaigns/paper-robustness.toml --jobs "$cpus" --out single >/dev/null
    t1=$(date +%s.%N)
    say "the same through submit.sh, 4 shards of 1 CPU on $cpus CPUs"
    submit campaigns/paper-robustness.toml 4
    wait_for "$merge" COMPLETED 1800
    t2=$(date +%s.%N)
    for k in 0 1 2 3; do
        [ "$(state "${jid}_$k")" = COMPLETED ] || fail "task ${jid}_$k is not COMPLETED"
    done
    same_bytes single out/paper-robustness
    awk -v a="$t0" -v b="$t1" -v c="$t2" -v l="$(cut -d' ' -f1-3 /proc/loadavg)" 'BEGIN {
        printf "wall time: single process %.1f s; submit.sh to merged result %.1f s (load average %s)\n", b - a, c - b, l }'
    exit 0
fi

# The small campaign: 24 samples of 10 s.
sed -e 's/^name = .*/name = "slurm-test"/' -e 's/^samples = .*/samples = 24/' \
    -e 's/^set = \[/set = ["simulation.duration=10", /' \
    "$repo/campaigns/paper-robustness.toml" >slurm-test.toml
grep -q '^samples = 24$' slurm-test.toml && grep -q '^set = \["simulation.duration=10", ' slurm-test.toml ||
    fail "could not derive the 24-sample campaign from campaigns/paper-robustness.toml"
asgism sweep slurm-test.toml --out single --no-figures >/dev/null 2>&1 ||
    fail "the single-process sweep failed"

# 4a. The clean run.
say "(a) 24 samples, 4 shards, through submit.sh"
submit slurm-test.toml 4 out-a
wait_for "$merge" COMPLETED
for k in 0 1 2 3; do
    [ "$(state "${jid}_$k")" = COMPLETED ] || fail "task ${jid}_$k is not COMPLETED"
done
same_bytes single out-a

# 4b. Cancel task 1 mid-run, rerun it. The test's `asgism` (first on the PATH, for the
# jobs too) freezes the first run of shard 1 once its first sample is in samples.csv.
say "(b) cancel task 1 mid-run, rerun it with rerun-shard.sh"
mkdir -p "$T/freeze"
cat >"$T/freeze/asgism" <<EOF
#!/bin/bash
real=$repo/target/release/asgism
csv=$T/work/out-b/shard-1/samples.csv
if [ "\${SLURM_ARRAY_TASK_ID:-}" = 1 ] && [ ! -e $T/work/frozen ]; then
    "\$real" "\$@" &
    pid=\$!
    for _ in \$(seq 1000); do
        [ "\$(cat "\$csv" 2>/dev/null | wc -l)" -ge 2 ] && break
        sleep 0.005
    done
    kill -STOP \$pid
    echo "\$((\$(wc -l <"\$csv") - 1))" >$T/work/frozen
    wait \$pid
    exit
fi
exec "\$real" "\$@"
EOF
chmod +x "$T/freeze/asgism"
PATH="$T/freeze:$PATH" submit slurm-test.toml 4 out-b
for _ in $(seq 300); do
    [ -s frozen ] && break
    sleep 0.2
done
[ -s frozen ] || fail "task ${jid}_1 did not start"
[ "$(state "${jid}_1")" = RUNNING ] || fail "task ${jid}_1 is $(state "${jid}_1"), not RUNNING"
[ ! -e out-b/shard-1/summary.json ] || fail "shard 1 finished before it was frozen"
rows=$(cat frozen)
scancel "${jid}_1"
wait_for "${jid}_1" CANCELLED 60
for k in 0 2 3; do wait_for "${jid}_$k" COMPLETED; done
for _ in $(seq 100); do
    [ "$(reason "$merge")" = DependencyNeverSatisfied ] && break
    sleep 0.2
done
[ "$(reason "$merge")" = DependencyNeverSatisfied ] ||
    fail "merge job $merge: $(reason "$merge"), not DependencyNeverSatisfied, after the cancel"
echo "task ${jid}_1 cancelled with $rows of 12 rows written; merge job $merge: DependencyNeverSatisfied"
deploy/slurm/rerun-shard.sh "$jid" 1
wait_for "$merge" COMPLETED
[ "$(state "${jid}_1")" = COMPLETED ] || fail "task ${jid}_1 is not COMPLETED"
grep -q "already done" "logs/sweep-${jid}_1.out" ||
    fail "the rerun of task ${jid}_1 did not resume its shard: $(cat "logs/sweep-${jid}_1.out")"
grep -h "samples to run" "logs/sweep-${jid}_1.out"
same_bytes single out-b
say "passed"
