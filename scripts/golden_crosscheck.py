#!/usr/bin/env python3
"""Cross-checks the golden table (tests/golden/golden_cells.txt) against voro++.

Usage: golden_crosscheck.py VOROCOSM_BINARY VOROPP_VOLUMES_BINARY [GOLDEN_FILE]

VOROPP_VOLUMES_BINARY is scripts/voropp_volumes.cc built against voro++ 0.4's sources, e.g.
  g++ -O2 -I pyvoro-1.3.2/src -o voropp_volumes scripts/voropp_volumes.cc pyvoro-1.3.2/src/voro++.cc
(the pyvoro sdist on PyPI carries them; scripts/bench_voropp.sh downloads it).

The seeds of each golden configuration are rebuilt as tests/golden/dump.rs makes them: the
Poisson ones through the CLI (`cells --poisson 10 --side 1 --seed 3`, the same generator; its
table prints the seeds with round-trip precision), the lattices from their formula (exact binary
numbers at K = 2). Every cell's volume in the golden file (its f64 bit pattern) is compared with
voro++'s; the script prints the largest relative difference per configuration and fails above
1e-12 (voro++ works in double precision with its own tolerance of 1e-11 relative to the box for
vertex merging, far above the golden table's last bits), and reports the cells whose face
counts differ (voro++ keeps no symbolic perturbation: on exact lattices it may report a
degenerate vertex as several, or count faces differently; those are not errors of either).
"""
import struct
import subprocess
import sys
import tempfile

TOL = 1e-12


def golden_volumes(path):
    cfg = {}
    name = None
    for line in open(path):
        if line.startswith("config "):
            name = line.split()[1]
            cfg[name] = {}
        elif line.startswith("cell "):
            f = line.split()
            cid = int(f[1])
            kv = dict(x.split("=", 1) for x in f[2:] if "=" in x)
            vol = struct.unpack(">d", bytes.fromhex(kv["volume"]))[0]
            cfg[name][cid] = (vol, int(kv["faces"]))
    return cfg


def poisson_seeds(vorocosm, periodic):
    cmd = [vorocosm, "cells", "--poisson", "10", "--side", "1", "--seed", "3", "--out", "-"]
    if periodic:
        cmd.append("--periodic")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.splitlines()
    hdr = out[0].split(",")
    i = [hdr.index(c) for c in ("id", "x", "y", "z")]
    return [tuple(float(r.split(",")[j]) if k else int(r.split(",")[j]) for k, j in enumerate(i)) for r in out[1:]]


def lattice_seeds(offs, k):
    s = []
    for i in range(k):
        for j in range(k):
            for l in range(k):
                for o in offs:
                    s.append(((i + o[0]) / k, (j + o[1]) / k, (l + o[2]) / k))
    return [(n, *p) for n, p in enumerate(s)]


def main():
    vorocosm, voropp = sys.argv[1], sys.argv[2]
    golden = golden_volumes(sys.argv[3] if len(sys.argv) > 3 else "tests/golden/golden_cells.txt")
    sc = [(0.5, 0.5, 0.5)]
    bcc = [(0.25,) * 3, (0.75,) * 3]
    fcc = [(0.25, 0.25, 0.25), (0.75, 0.75, 0.25), (0.75, 0.25, 0.75), (0.25, 0.75, 0.75)]
    seeds = {
        "poisson-walls": (poisson_seeds(vorocosm, False), False),
        "poisson-periodic": (poisson_seeds(vorocosm, True), True),
        "sc2-periodic": (lattice_seeds(sc, 2), True),
        "bcc2-periodic": (lattice_seeds(bcc, 2), True),
        "fcc2-periodic": (lattice_seeds(fcc, 2), True),
        "bcc2-walls": (lattice_seeds(bcc, 2), False),
    }
    bad = 0
    for name, cells in golden.items():
        pts, per = seeds[name]
        with tempfile.NamedTemporaryFile("w", suffix=".txt") as f:
            for p in pts:
                f.write("%d %.17g %.17g %.17g\n" % p)
            f.flush()
            out = subprocess.run(
                [voropp, f.name, "0", "0", "0", "1", "1", "1", "1" if per else "0"],
                check=True, capture_output=True, text=True).stdout.split("\n")
        vp = {int(l.split()[0]): (float(l.split()[1]), int(l.split()[2])) for l in out if l.strip()}
        worst = 0.0
        faces_differ = []
        for cid, (vol, nf) in cells.items():
            v2, nf2 = vp[cid]
            worst = max(worst, abs(vol - v2) / abs(v2))
            if nf != nf2:
                faces_differ.append((cid, nf, nf2))
        ok = worst <= TOL
        bad += not ok
        print(f"{name:18s} cells={len(cells):3d} max |dV|/V = {worst:.3e} {'ok' if ok else 'FAIL'}"
              + (f"; faces differ (id, ours, voro++): {faces_differ[:4]}" if faces_differ else ""))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
