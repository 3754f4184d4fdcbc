#!/usr/bin/env python3
"""Cross-check `vorocosm cells` against voro++ (through freud, `pip install freud-analysis`).

Outside `cargo test` (CI needs no Python). Periodic Poisson seeds: per-cell volumes and numbers of
faces (neighbours) from vorocosm and from freud.locality.Voronoi (voro++ inside), matched by id.

usage: python3 scripts/crosscheck_freud.py [N] [--bin target/release/vorocosm]
prints a JSON summary; exit code 1 if any cell disagrees beyond the stated tolerances.
"""
import json
import subprocess
import sys
import tempfile

import numpy as np
import freud


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 and not sys.argv[1].startswith("--") else 2000
    binary = "target/release/vorocosm"
    if "--bin" in sys.argv:
        binary = sys.argv[sys.argv.index("--bin") + 1]
    rng = np.random.default_rng(12345)
    L = 10.0
    # freud stores positions in float32: give both tools the same (float32-exact) coordinates.
    # freud boxes are centred on the origin: use [-L/2, L/2)^3 for both.
    pts = rng.uniform(-L / 2, L / 2, size=(n, 3)).astype(np.float32).astype(np.float64)
    with tempfile.TemporaryDirectory() as d:
        seeds = f"{d}/seeds.csv"
        cells = f"{d}/cells.csv"
        np.savetxt(seeds, pts, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
        h = L / 2
        faces = f"{d}/faces.csv"
        subprocess.run([binary, "cells", "--seeds", seeds, "--box", f"{-h},{-h},{-h},{h},{h},{h}",
                        "--periodic", "--out", cells, "--faces", faces], check=True)
        ours = np.genfromtxt(cells, delimiter=",", names=True)
        of = np.genfromtxt(faces, delimiter=",", names=True)
    box = freud.box.Box.cube(L)
    vor = freud.locality.Voronoi()
    vor.compute((box, pts))
    vols = np.asarray(vor.volumes)
    nl = vor.nlist
    qi = np.asarray(nl.query_point_indices)
    pj = np.asarray(nl.point_indices)
    fr = set(zip(qi.tolist(), pj.tolist()))
    mine = set(zip(of["cell"].astype(int).tolist(), of["neighbor"].astype(int).tolist()))
    only_ours = mine - fr
    only_freud = fr - mine
    area = {(int(c), int(j)): a for c, j, a in zip(of["cell"], of["neighbor"], of["area"])}
    missing_areas = sorted(area[k] for k in only_ours)
    rel = np.abs(ours["volume"] - vols) / vols
    out = {
        "cells": n,
        "volume_sum_vorocosm": float(ours["volume"].sum()),
        "volume_sum_freud": float(vols.sum()),
        "max_rel_volume_diff": float(rel.max()),
        "median_rel_volume_diff": float(np.median(rel)),
        "faces_vorocosm": len(mine),
        "faces_freud": len(fr),
        "faces_only_in_freud": len(only_freud),
        "faces_only_in_vorocosm": len(only_ours),
        "largest_face_only_in_vorocosm": float(missing_areas[-1]) if missing_areas else 0.0,
        "mean_face_area": float(of["area"].mean()),
        "freud_version": freud.__version__,
    }
    print(json.dumps(out, indent=2))
    # freud's neighbour list is not a complete face list: it omits some faces (mostly tiny ones,
    # but measured up to 17% of the mean face area) although its volumes, which need those faces,
    # agree with ours to ~1e-14. So faces are compared one way: every freud face must be here.
    ok = out["max_rel_volume_diff"] < 1e-12 and out["faces_only_in_freud"] == 0
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
