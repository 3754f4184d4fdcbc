"""Shared fixtures: the command-line binary the results are compared with, and helpers to write
seeds and read its CSV tables with exact (round-trip) floats."""

from __future__ import annotations

import csv
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary() -> pathlib.Path:
    env = os.environ.get("VOROCOSM_BIN")
    return pathlib.Path(env) if env else ROOT / "target" / "release" / "vorocosm"


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The release binary (``VOROCOSM_BIN`` or ``target/release/vorocosm``). Missing: the tests
    comparing with it are skipped, unless ``VOROCOSM_REQUIRE_CLI=1`` (CI) makes that a failure."""
    b = _binary()
    if not b.exists():
        msg = f"{b} not found: build it with `cargo build --release`"
        if os.environ.get("VOROCOSM_REQUIRE_CLI") == "1":
            pytest.fail(msg)
        pytest.skip(msg)
    return b


def run_cli(cli: pathlib.Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the binary with ``args`` (text output)."""
    r = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"vorocosm {' '.join(map(str, args))} failed: {r.stderr}")
    return r


def run_json(cli: pathlib.Path, *args: str):
    return json.loads(run_cli(cli, *args).stdout)


def write_seeds(path: pathlib.Path, pts: np.ndarray) -> pathlib.Path:
    """Seeds as CSV ``x,y,z`` with round-trip decimal floats (repr), so the binary reads the
    same bits."""
    with open(path, "w") as f:
        f.write("x,y,z\n")
        for p in pts:
            f.write(f"{float(p[0])!r},{float(p[1])!r},{float(p[2])!r}\n")
    return path


def read_table(path: pathlib.Path) -> dict:
    """A CSV table as columns of Python floats (exact: ``float()`` of the shortest round-trip
    text the binary writes)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    head, body = rows[0], rows[1:]
    return {h: np.array([float(r[i]) for r in body]) for i, h in enumerate(head)}
