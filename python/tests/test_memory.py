"""Memory of vorocosm.cells on 10^6 Poisson seeds: the peak resident set of a fresh process,
above what it held before the call, is bounded by the bytes of the returned arrays plus a
stated allowance per cell (the neighbour grid, the chunk of cells in flight, the per-thread
scratch). The measured figures are printed (run with -s to see them)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

N = int(os.environ.get("VOROCOSM_MEMORY_N", "1000000"))

#: Allowed peak above the returned arrays, per cell: the grid (~34 B/seed: coordinates in block
#: order, ids, inverse permutation, block starts) and slack for the 8192-cell chunk in flight,
#: the per-thread scratch tables and allocator rounding.
ALLOWANCE_PER_CELL = 100.0

SCRIPT = r"""
import json, resource, sys, time
import numpy as np, vorocosm as vc
n, polygons = int(sys.argv[1]), sys.argv[2] == "1"
rss = lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
pts = vc.poisson(n, seed=1)
vc.cells(pts[:2000], polygons=polygons)   # pool threads and their scratch exist before the baseline
before = rss()
t = time.perf_counter()
c = vc.cells(pts, polygons=polygons)
seconds = time.perf_counter() - t
peak = rss()
print(json.dumps({"n": n, "polygons": polygons, "before": before, "peak": peak,
                  "output_bytes": c.nbytes, "faces": int(c.face_offsets[-1]),
                  "seconds": seconds}))
"""


def measure(n: int, polygons: bool) -> dict:
    r = subprocess.run([sys.executable, "-c", SCRIPT, str(n), "1" if polygons else "0"],
                       capture_output=True, text=True, check=True)
    return json.loads(r.stdout)


def test_peak_memory_of_cells_is_bounded_by_the_outputs():
    for polygons in (False, True):
        m = measure(N, polygons)
        extra = m["peak"] - m["before"]
        per_cell = extra / m["n"]
        out_per_cell = m["output_bytes"] / m["n"]
        print(
            f"\ncells(n={m['n']}, polygons={polygons}): outputs {out_per_cell:.0f} B/cell, "
            f"peak above baseline {per_cell:.0f} B/cell "
            f"(allowance {ALLOWANCE_PER_CELL:.0f}), {m['seconds']:.1f} s"
        )
        assert extra <= m["output_bytes"] + ALLOWANCE_PER_CELL * m["n"], m


if __name__ == "__main__":
    for polygons in (False, True):
        print(json.dumps(measure(N, polygons)))
