#!/usr/bin/env python3
"""Times freud's Voronoi (voro++ inside) against `vorocosm cells --summary` on the same periodic
Poisson seeds, one thread each, back to back. Outside cargo (needs `pip install freud-analysis`).

usage: python3 scripts/bench_vs_freud.py [N] [--bin target/release/vorocosm]
"""
import json
import subprocess
import sys
import tempfile
import time

import numpy as np
import freud


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 and not sys.argv[1].startswith("--") else 100000
    binary = "target/release/vorocosm"
    if "--bin" in sys.argv:
        binary = sys.argv[sys.argv.index("--bin") + 1]
    L = n ** (1 / 3)
    rng = np.random.default_rng(7)
    pts = rng.uniform(-L / 2, L / 2, size=(n, 3)).astype(np.float32).astype(np.float64)
    freud.parallel.set_num_threads(1)
    box = freud.box.Box.cube(L)
    best_f = 1e9
    for _ in range(3):
        t0 = time.perf_counter()
        v = freud.locality.Voronoi()
        v.compute((box, pts))
        vol = float(np.sum(v.volumes))
        best_f = min(best_f, time.perf_counter() - t0)
    with tempfile.TemporaryDirectory() as d:
        seeds = f"{d}/s.csv"
        np.savetxt(seeds, pts, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
        h = L / 2
        best_v = 1e9
        for _ in range(3):
            out = subprocess.run([binary, "cells", "--seeds", seeds, "--box", f"{-h},{-h},{-h},{h},{h},{h}",
                                  "--periodic", "--threads", "1", "--summary"], check=True,
                                 capture_output=True, text=True)
            best_v = min(best_v, json.loads(out.stdout)["seconds"])
    print(json.dumps({
        "cells": n,
        "freud_voropp_seconds_1thread": best_f,
        "freud_cells_per_second": n / best_f,
        "vorocosm_seconds_1thread": best_v,
        "vorocosm_cells_per_second": n / best_v,
        "ratio_vorocosm_over_freud": best_f / best_v,
        "freud_volume_sum": vol,
        "note": "freud time includes its neighbour-list construction; vorocosm time excludes reading the CSV",
    }, indent=2))


if __name__ == "__main__":
    main()
