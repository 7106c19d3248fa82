#!/usr/bin/env bash
# Map scenes (issue #26, docs/maps.md): CPU time and peak memory of `asgism run
# --no-figures` on the 600 x 600-cell warehouse (30 m x 30 m at 0.05 m), the same with
# ragged SLAM-like wall edges, and a 2,000 x 2,000-cell one (100 m x 100 m), with
# asg-ism-safe:
#   setup  = load the map, merge its rectangles, plan (0.001 s of simulation);
#   nomap  = the same with smc (no plan): setup − nomap is the planning at reset;
#   60 s   = a 60 s run at 1 kHz (stop_at_goal off), everything included.
# User CPU seconds and peak RSS from GNU time; run = 60 s − setup, the run itself
# excluding the planning. Needs python3 (scripts/make-maps.py --bench) and /usr/bin/time.
#
#   bash bench/maps.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin asgism
bin=$PWD/target/release/asgism
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 scripts/make-maps.py --bench "$tmp/maps"
cp scenarios/maps/warehouse.* "$tmp/maps/"
echo "nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
printf "%-18s %16s %16s %16s %8s\n" scene "setup (s, MB)" "nomap (s, MB)" "60 s run (s, MB)" "run (s)"
for m in warehouse warehouse-ragged warehouse-2000; do
    s="$tmp/maps/$m.toml"
    t() {
        /usr/bin/time -f "%U %M" -o "$tmp/t" "$bin" run "$s" --no-figures --out "$tmp/out-$1" "${@:2}" >/dev/null 2>&1
        read -r u k <"$tmp/t"
        echo "$u" >"$tmp/u-$1"
        printf "%.2f, %.0f" "$u" "$(echo "$k / 1024" | bc -l)"
    }
    setup=$(t setup --set simulation.duration=0.001 --set simulation.record_period=0.001)
    nomap=$(t nomap --set simulation.duration=0.001 --set simulation.record_period=0.001 --set controller.kind=smc)
    full=$(t full --set simulation.duration=60 --set simulation.stop_at_goal=false)
    run=$(echo "$(cat "$tmp/u-full") - $(cat "$tmp/u-setup")" | bc -l)
    printf "%-18s %16s %16s %16s %8.2f\n" "$m" "$setup" "$nomap" "$full" "$run"
done
