#!/usr/bin/env bash
# Runs the Python tests of asgism:
#
#   bash python/test.sh [PYTEST ARGS...]
#
# Runs python/setup.sh first (it creates the venv and installs only what is missing,
# then rebuilds the extension incrementally), builds the `asgism` binary the tests
# compare with, then pytest on python/tests. Fails when a
# test fails, and also when no test was collected (pytest's exit status 5).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/python/setup.sh"
# The tests compare with the CLI: build it from the same sources (quick when up to date).
(cd "$root" && cargo build --release --quiet --bin asgism)
cd "$root/python"
set +e
"$root/.venv/bin/python" -m pytest tests "$@"
status=$?
set -e
if [ "$status" -eq 5 ]; then
    echo "test.sh: pytest collected no tests" >&2
    exit 1
fi
exit "$status"
