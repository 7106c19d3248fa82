#!/bin/bash
# bench/web_api.sh [N]: the time of `POST /api/compare` (paper scene, every controller,
# with trajectories) and of its stream form, at the server alone (curl on loopback, no
# browser beside it): starts `asgism serve` on a free port, answers N times each
# (default 5), prints each time and the machine's load. A measurement, not a test.
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-5}
bin=target/release/asgism
[ -x "$bin" ] || cargo build --release -p asgism-cli
log=$(mktemp)
"$bin" serve --port 0 >"$log" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null; rm -f "$log"' EXIT
for _ in $(seq 100); do
    url=$(grep -o 'http://[0-9.:]*' "$log" | head -1 || true)
    [ -n "$url" ] && break
    sleep 0.1
done
[ -n "$url" ] || { echo "bench/web_api.sh: the server did not start: $(cat "$log")" >&2; exit 1; }
echo "load average $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores"
for path in /api/compare /api/compare/stream; do
    for _ in $(seq "$n"); do
        curl -s -o /dev/null -w "$path: HTTP %{http_code}, %{time_total} s, %{size_download} bytes\n" \
            -X POST -H 'content-type: application/json' -d '{}' "$url$path"
    done
done
