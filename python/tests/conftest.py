"""Shared fixtures: the repository root and the `asgism` CLI binary."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The release `asgism` binary (built with cargo if it is missing; $ASGISM_BIN
    names another)."""
    env = os.environ.get("ASGISM_BIN")
    if env:
        return pathlib.Path(env)
    exe = ROOT / "target" / "release" / "asgism"
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--bin", "asgism"], cwd=ROOT, check=True
        )
    return exe
