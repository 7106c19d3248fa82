#!/usr/bin/env bash
# Browser tests of replay.html and `asgism serve` in headless Debian chromium driven by
# playwright-core. Installs what is missing (chromium, node_modules), builds
# target/release/asgism if missing, runs the suite; exits non-zero on failure.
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
if [ ! -d "$here/node_modules" ]; then
  (cd "$here" && npm ci --no-audit --no-fund)
fi
if [ ! -x "$root/target/release/asgism" ]; then
  (cd "$root" && cargo build --release -p asgism-cli)
fi
mkdir -p "$root/target/e2e"
cd "$here"
ASGISM="$root/target/release/asgism" node --test --test-concurrency=1 tests/
