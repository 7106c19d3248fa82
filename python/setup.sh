#!/usr/bin/env bash
# Sets up the Python side of asgism and builds the package into a virtual environment:
#
#   bash python/setup.sh
#
# 1. creates `.venv` at the repository root if it is missing (with `python3`, or
#    $PYTHON);
# 2. installs from PyPI whichever of maturin, numpy, pandas, matplotlib, pytest and
#    mujoco the venv does not have yet (nothing is downloaded when all are there);
# 3. builds the Rust extension (`crates/asgism-py`) with maturin, in release mode,
#    and installs the `asgism` package into the venv (an editable install: the
#    Python files of `python/asgism/` are used in place).
#
# Run it again after changing Rust code; cargo rebuilds only what changed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
if [ ! -x "$venv/bin/python" ]; then
    echo "setup: creating $venv"
    "${PYTHON:-python3}" -m venv "$venv"
fi
py="$venv/bin/python"
missing=()
# "pip name:import name"
for pkg in "maturin:maturin" "numpy:numpy" "pandas:pandas" "matplotlib:matplotlib" \
           "pytest:pytest" "mujoco:mujoco"; do
    if ! "$py" -c "import ${pkg#*:}" >/dev/null 2>&1; then
        missing+=("${pkg%%:*}")
    fi
done
if [ "${#missing[@]}" -gt 0 ]; then
    echo "setup: installing ${missing[*]}"
    # maturin >= 1.9.4 sets PYO3_BUILD_EXTENSION_MODULE (the module must not link libpython).
    specs=()
    for m in "${missing[@]}"; do
        if [ "$m" = maturin ]; then specs+=("maturin>=1.9.4,<2"); else specs+=("$m"); fi
    done
    "$py" -m pip install --disable-pip-version-check --quiet "${specs[@]}"
fi
echo "setup: building the asgism extension (maturin develop --release)"
cd "$root/python"
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" "$venv/bin/maturin" develop --release --quiet
"$py" -c "import asgism; print('setup: asgism', asgism.__version__, 'in', '$venv')"
