"""Speed of ``vorocosm.cells`` against the same work in Rust, measured in one run.

Usage (from the repository root, after ``cargo build --release --examples --bins`` and
installing the package)::

    python python/bench/bench_cells.py [N] [REPEATS] [THREADS]

For N Poisson seeds in the unit cube (the command line's ``--poisson N``; default 10^6) it runs,
interleaved REPEATS times (default 3):

* ``library``: ``examples/cells_arrays`` — the tessellation plus one visit of every cell
  collecting exactly the arrays ``vorocosm.cells`` returns (per-cell numbers and the CSR face
  table), in Rust alone (its own timer, excluding seed generation);
* ``cli``: ``vorocosm cells --poisson N --summary`` — the command line's run over all cells
  without its text output (its ``seconds``, excluding nothing else: seed generation included);
* ``python``: ``vorocosm.cells(points)`` timed around the call (validation, grid, cells, the
  numpy arrays), the seeds generated beforehand.

It prints the minimum and median of each and the ratios python / library and python / cli,
with the load average (``os.getloadavg``) before and after: wall-clock figures on a shared
machine are only comparable within one run.
"""

from __future__ import annotations

import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

import vorocosm as vc

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = pathlib.Path(os.environ.get("VOROCOSM_BIN", ROOT / "target" / "release" / "vorocosm"))
EXAMPLE = ROOT / "target" / "release" / "examples" / "cells_arrays"


def library(n: int, threads: int) -> float:
    out = subprocess.run([str(EXAMPLE), str(n), str(vc.DEFAULT_RNG_SEED), str(threads)],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)["seconds"]


def cli(n: int, threads: int) -> float:
    args = [str(BIN), "--threads", str(threads), "cells", "--poisson", str(n), "--summary", "-q"]
    out = subprocess.run(args, capture_output=True, text=True, check=True).stdout
    return json.loads(out)["seconds"]


def python(pts, threads: int) -> float:
    t = time.perf_counter()
    c = vc.cells(pts, threads=threads)
    s = time.perf_counter() - t
    assert len(c) == len(pts)
    del c
    return s


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    reps = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    threads = int(sys.argv[3]) if len(sys.argv) > 3 else (os.cpu_count() or 1)
    pts = vc.poisson(n, seed=vc.DEFAULT_RNG_SEED)
    python(pts[: min(n, 20000)], threads)  # warm the pool
    load0 = os.getloadavg()
    times = {"library": [], "cli": [], "python": []}
    for i in range(reps):
        for name, f in (("library", lambda: library(n, threads)),
                        ("python", lambda: python(pts, threads)),
                        ("cli", lambda: cli(n, threads))):
            times[name].append(f())
            print(f"repeat {i}: {name} {times[name][-1]:.3f} s, load {os.getloadavg()[0]:.2f}",
                  file=sys.stderr, flush=True)
    load1 = os.getloadavg()
    res = {k: {"min": min(v), "median": statistics.median(v), "all": v} for k, v in times.items()}
    res["ratio_python_library_min"] = res["python"]["min"] / res["library"]["min"]
    res["ratio_python_library_median"] = res["python"]["median"] / res["library"]["median"]
    res["ratio_python_cli_min"] = res["python"]["min"] / res["cli"]["min"]
    res["ratio_python_cli_median"] = res["python"]["median"] / res["cli"]["median"]
    res.update({"n": n, "repeats": reps, "threads": threads, "load_before": load0,
                "load_after": load1})
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
