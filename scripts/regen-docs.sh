#!/bin/bash
# scripts/regen-docs.sh: regenerates every generated document, in dependency order.
# Run it after a change that alters what they show, e.g. a new controller in the
# registry (`crates/asgism-sim/src/controllers/`): every one of them lists the
# registry's controllers.
#
# 1. docs/mujoco-table.md  `python/examples/cosim.py --all` (every controller on the
#    paper scene, on the Rust plant and on MuJoCo), only when the Python venv `.venv`
#    exists (python/setup.sh makes it; the script reruns it to rebuild the bindings);
#    otherwise it is left alone and the script says so. It comes first: `asgism
#    report` embeds it.
# 2. docs/reproduction.md and its figures  `asgism report --out docs` (pinned by
#    `report_reproduces_the_committed_docs`).
# 3. docs/reliability.md  `ASGISM_BLESS=1 cargo test --release -p asgism-cli --test
#    reliability` (its cases list the controllers' error messages).
#
# Builds the release binary first. The slow parts are the report's robustness
# sections and, with the venv, the MuJoCo runs (every controller, 60 s each).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo build --release -p asgism-cli
if [ -x .venv/bin/python ]; then
    bash python/setup.sh
    .venv/bin/python python/examples/cosim.py --all --markdown docs/mujoco-table.md
    # `asgism report` embeds docs/mujoco-table.md at compile time: rebuild it now, or the
    # report writes the old table (a CI run failed on exactly that).
    cargo build --release -p asgism-cli
else
    echo "scripts/regen-docs.sh: no .venv (python/setup.sh makes it): docs/mujoco-table.md left as it is" >&2
fi
target/release/asgism report --out docs
ASGISM_BLESS=1 cargo test --release -p asgism-cli --test reliability
echo "scripts/regen-docs.sh: regenerated docs/reproduction.md, docs/reliability.md (and docs/mujoco-table.md when the venv exists)"
