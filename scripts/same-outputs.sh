#!/bin/bash
# scripts/same-outputs.sh OUTDIR: writes a fixed set of `asgism` outputs into OUTDIR
# with the current release build (target/release/asgism; build it first with
# `cargo build --release -p asgism-cli`), so that two trees can be compared byte for
# byte: run it before a refactoring into /tmp/before, after it into /tmp/after, and
# `diff -r /tmp/before /tmp/after` must print nothing (issue #10, "Must show").
# ASGISM_BIN=PATH uses that binary instead (e.g. a copy of the build before a change,
# so that the tree can be rebuilt while the script runs).
#
# OUTDIR/report/     `asgism report` (reproduction.md and its figures)
# OUTDIR/compare/    `asgism compare` of the paper scene (comparison.csv/.md, figures)
#                    and compare.stdout (the table it prints)
# OUTDIR/run/        `asgism run scenarios/paper.toml` (summary.json, trajectory.csv,
#                    figures) and run.stdout
# OUTDIR/sweep/      a 20-sample campaigns/paper-robustness.toml (`--samples 20`):
#                    samples.csv, summary.json, figures; sweep.stdout
# OUTDIR/rerun/      `asgism run --from-sweep OUTDIR/sweep --sample 3` and rerun.stdout
# OUTDIR/merge/      the same campaign as 2 shards merged with `asgism sweep merge`
# OUTDIR/scenes/     every scenario of scenarios/*.toml and of $ASGISM_SCENES/*/*.toml
#                    (default ../shared/scenes, skipped when absent), each 0.2 s long:
#                    `run --no-figures` (its scenario.toml, the effective file, shows
#                    every value as parsed, defaults included) and `compare --no-figures`
#                    (every controller's parameters as validated, through their runs)
#
# Figures are included: they are deterministic (no timestamps). Normalised, and
# nothing else: the output directory, written OUTDIR, in the *.stdout files and in
# rerun/scenario.toml; the sweep's wall time ("in 1.23 s" -> "in T s"); and the one
# wall-clock measurement in the files, compare's mean time per control update (the
# last column of comparison.csv, comparison.md and the printed table, "mean_update_ns"
# in compare.html), written T; the lock files (`.asgism.lock`, a process id) are
# removed. Takes about 4 minutes on 2 idle cores.
set -euo pipefail
if [ $# -ne 1 ]; then
    echo "usage: scripts/same-outputs.sh OUTDIR" >&2
    exit 2
fi
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=${ASGISM_BIN:-$PWD/target/release/asgism}
[ -x "$bin" ] || {
    echo "scripts/same-outputs.sh: $bin missing; run cargo build --release -p asgism-cli" >&2
    exit 2
}
out=$1
if [ -e "$out" ]; then
    echo "scripts/same-outputs.sh: $out exists; give a new directory" >&2
    exit 2
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)
# Normalise what depends on the wall clock or on the output path.
norm() { sed -E -e "s#$out#OUTDIR#g" -e 's/ in [0-9]+\.[0-9]+ s / in T s /'; }

"$bin" report --out "$out/report" | norm >"$out/report.stdout"
"$bin" compare --out "$out/compare" | norm >"$out/compare.stdout"
"$bin" run scenarios/paper.toml --out "$out/run" | norm >"$out/run.stdout"
"$bin" sweep campaigns/paper-robustness.toml --samples 20 --out "$out/sweep" | norm >"$out/sweep.stdout"
"$bin" run --from-sweep "$out/sweep" --sample 3 --out "$out/rerun" | norm >"$out/rerun.stdout"
for k in 0 1; do
    "$bin" sweep campaigns/paper-robustness.toml --samples 20 --shard "$k/2" --no-figures \
        --out "$out/shards/shard-$k" | norm >"$out/shard-$k.stdout"
done
"$bin" sweep merge "$out/shards/shard-0" "$out/shards/shard-1" --out "$out/merge" | norm >"$out/merge.stdout"
scenes=${ASGISM_SCENES:-../shared/scenes}
for f in scenarios/*.toml $( [ -d "$scenes" ] && ls "$scenes"/*/*.toml ); do
    n=$(basename "$(dirname "$f")")-$(basename "$f" .toml)
    mkdir -p "$out/scenes/$n"
    for cmd in run compare; do
        "$bin" $cmd "$f" --set simulation.duration=0.2 --no-figures --out "$out/scenes/$n/$cmd" 2>&1 \
            | norm >"$out/scenes/$n/$cmd.stdout" || echo "exit $?" >>"$out/scenes/$n/$cmd.stdout"
    done
    if [ -f "$out/scenes/$n/compare/comparison.csv" ]; then
        sed -i -E '2,$s/,[0-9.e+-]+$/,T/' "$out/scenes/$n/compare/comparison.csv"
        sed -i -E 's/^(\| .*\| )[0-9.]+ \|$/\1T |/' "$out/scenes/$n/compare/comparison.md" "$out/scenes/$n/compare.stdout"
    fi
done
# The rerun's scenario.toml names the sweep directory it came from.
sed -i "s#$out#OUTDIR#g" "$out/rerun/scenario.toml"
# compare's timing column (see above).
sed -i -E '2,$s/,[0-9.e+-]+$/,T/' "$out/compare/comparison.csv"
sed -i -E 's/^(\| .*\| )[0-9.]+ \|$/\1T |/' "$out/compare/comparison.md" "$out/compare.stdout"
sed -i -E 's/"mean_update_ns":[0-9.e+-]+/"mean_update_ns":T/g' "$out/compare/compare.html"
# The lock files hold the writer's process id (crates/asgism-cli/src/lock.rs).
find "$out" -name .asgism.lock -delete
echo "scripts/same-outputs.sh: wrote $out"
