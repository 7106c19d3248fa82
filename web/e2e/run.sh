#!/usr/bin/env bash
# Browser tests of replay.html and `asgism serve` in headless Debian chromium driven by
# playwright-core. Installs what is missing (chromium, node_modules with playwright-core
# and axe-core), builds target/release/asgism if missing or older than the web assets,
# runs the suite; exits non-zero on failure.
# Screenshots go to target/e2e/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"

if [ ! -x /usr/bin/chromium ]; then
  echo "e2e: installing chromium" >&2
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium
fi
if ! command -v node >/dev/null 2>&1; then
  echo "e2e: node is required (Debian: apt-get install -y nodejs npm)" >&2
  exit 1
fi
# node_modules missing or older than the lock file (a dependency was added: axe-core).
if [ ! -f "$here/node_modules/.package-lock.json" ] || [ "$here/package-lock.json" -nt "$here/node_modules/.package-lock.json" ]; then
  (cd "$here" && npm ci --no-audit --no-fund)
fi
# The pages are compiled into the binary: build it when missing or older than them.
if [ ! -x "$root/target/release/asgism" ] || [ -n "$(find "$root/crates/asgism-web" "$root/crates/asgism-plot/assets" "$root/crates/asgism-plot/src" -newer "$root/target/release/asgism" -type f -print -quit)" ]; then
  (cd "$root" && cargo build --release -p asgism-cli)
fi
mkdir -p "$root/target/e2e"
cd "$here"
ASGISM="$root/target/release/asgism" node --test --test-concurrency=1 tests/
