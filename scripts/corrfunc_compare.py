#!/usr/bin/env python3
"""Pair counts of vorocosm against Corrfunc on the same points and bins, in the same run.

For each N and geometry (periodic / open) it writes the points (uniform in a box of side L,
seeded numpy) as CSV and the bins as a Corrfunc bins file, then runs, interleaved and
REPEATS times each, `vorocosm corr --counts-only` (timing taken by vorocosm around the count,
CSV reading excluded) and `Corrfunc.theory.DD` (timing around the call), both on THREADS
threads. It prints the best time of each, pairs/s, the ratio, and whether the npairs arrays
are identical (they must be: exit status 1 otherwise).

Usage: corrfunc_compare.py VOROCOSM_BINARY WORKDIR [--n 100000,300000,1000000] [--ravg]
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np
from Corrfunc.theory.DD import DD

ap = argparse.ArgumentParser()
ap.add_argument("binary")
ap.add_argument("workdir")
ap.add_argument("--n", default="100000,300000,1000000")
ap.add_argument("--side", type=float, default=100.0)
ap.add_argument("--rmin", type=float, default=0.1)
ap.add_argument("--rmax", type=float, default=20.0)
ap.add_argument("--nbins", type=int, default=10)
ap.add_argument("--threads", type=int, default=2)
ap.add_argument("--repeats", type=int, default=2)
ap.add_argument("--ravg", action="store_true", help="also accumulate the mean separation")
ap.add_argument("--geometries", default="periodic,open")
args = ap.parse_args()
os.makedirs(args.workdir, exist_ok=True)

edges = np.logspace(np.log10(args.rmin), np.log10(args.rmax), args.nbins + 1)
binfile = os.path.join(args.workdir, "bins.txt")
with open(binfile, "w") as f:
    for lo, hi in zip(edges[:-1], edges[1:]):
        f.write(f"{float(lo)!r} {float(hi)!r}\n")

print(f"# uptime: {open('/proc/loadavg').read().strip()}")
print(f"# L = {args.side}, {args.nbins} log bins {args.rmin}..{args.rmax}, {args.threads} threads, "
      f"ravg = {args.ravg}, best of {args.repeats}")
print(f"{'N':>8} {'geometry':>9} {'pairs':>14} {'vorocosm s':>11} {'Corrfunc s':>11} "
      f"{'vorocosm pairs/s':>17} {'Corrfunc pairs/s':>17} {'speed-up':>8} equal")
ok = True
for n in [int(float(v)) for v in args.n.split(",")]:
    rng = np.random.default_rng(20260213 + n)
    pts = rng.random((n, 3)) * args.side
    csv = os.path.join(args.workdir, f"points_{n}.csv")
    np.savetxt(csv, pts, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
    # Corrfunc reorders its input arrays in place: give it fresh copies each time.
    for geom in args.geometries.split(","):
        periodic = geom == "periodic"
        cmd = [args.binary, "corr", "--counts-only", "--data", csv, "--bins", binfile,
               "--threads", str(args.threads), "--summary"]
        if periodic:
            cmd += ["--periodic", "--side", repr(args.side)]
        if not args.ravg:
            cmd += ["--no-ravg"]
        tv, tc = [], []
        ours = theirs = None
        for _ in range(args.repeats):
            out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            s = json.loads(out)
            tv.append(s["seconds"])
            ours = np.array(s["npairs"], dtype=np.uint64)
            x, y, z = (np.ascontiguousarray(pts[:, k]) for k in range(3))
            t = time.perf_counter()
            r = DD(1, args.threads, binfile, x, y, z, periodic=periodic, boxsize=args.side,
                   output_ravg=args.ravg)
            tc.append(time.perf_counter() - t)
            theirs = np.array(r["npairs"], dtype=np.uint64)
        equal = np.array_equal(ours, theirs)
        ok &= bool(equal)
        pairs = int(ours.sum())
        bv, bc = min(tv), min(tc)
        print(f"{n:>8} {geom:>9} {pairs:>14} {bv:>11.3f} {bc:>11.3f} {pairs / bv:>17.3e} "
              f"{pairs / bc:>17.3e} {bc / bv:>8.2f} {'yes' if equal else 'NO'}")
        if not equal:
            print("   vorocosm:", list(ours))
            print("   Corrfunc:", list(theirs))
        sys.stdout.flush()
print(f"# uptime: {open('/proc/loadavg').read().strip()}")
sys.exit(0 if ok else 1)
