"""Correlation functions and pair counts: equal to ``vorocosm corr`` bit for bit, pair counts
equal to an independent count (scipy's cKDTree), the command line's errors."""

from __future__ import annotations

import numpy as np
import pytest

import vorocosm as vc
from conftest import run_cli, write_seeds


def read_table(path):
    """The command line's ξ table as float columns (an empty cell, e.g. DR without randoms,
    becomes NaN)."""
    import csv

    with open(path, newline="") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    head, body = rows[0], rows[1:]
    return {h: np.array([float(r[i]) if r[i] else np.nan for r in body])
            for i, h in enumerate(head)}


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def same_floats(a, b) -> bool:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and bool(
        np.all((bits(a) == bits(b)) | (np.isnan(a) & np.isnan(b)))
    )


def clustered(n, side, seed):
    """Points in clumps (a non-trivial ξ)."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0, side, (n // 20, 3))
    p = centres[rng.integers(0, len(centres), n)] + rng.normal(0, side / 60, (n, 3))
    return np.mod(p, side)


CASES = [
    ("periodic-natural", ["--periodic", "--side", "100", "--rmin", "1", "--rmax", "20",
                          "--nbins", "8", "--log"],
     {"box": 100.0, "periodic": True}, (1.0, 20.0, 8, True)),
    ("ls-random-factor-jackknife-fit", ["--side", "100", "--random-factor", "2", "--seed", "9",
                                        "--rmin", "1", "--rmax", "25", "--nbins", "6", "--log",
                                        "--jackknife", "12", "--fit", "1,25"],
     {"box": 100.0, "random_factor": 2.0, "seed": 9, "jackknife": 12, "fit": (1.0, 25.0)},
     (1.0, 25.0, 6, True)),
    ("linear-rmin-0", ["--periodic", "--side", "100", "--rmin", "0", "--rmax", "10",
                       "--nbins", "5"],
     {"box": 100.0, "periodic": True}, (0.0, 10.0, 5, False)),
]


@pytest.mark.parametrize("name,flags,kw,b", CASES, ids=[c[0] for c in CASES])
def test_xi_equals_the_command_line_bit_for_bit(tmp_path, cli, name, flags, kw, b):
    pts = clustered(3000, 100.0, 1)
    data = write_seeds(tmp_path / "d.csv", pts)
    run_cli(cli, "corr", "--data", data, *flags, "--out", tmp_path / "xi.csv")
    t = read_table(tmp_path / "xi.csv")
    c = vc.xi(pts, vc.bin_edges(b[0], b[1], b[2], log=b[3]), **kw)
    tab = c.table()
    for k in ("rmin", "rmax", "ravg", "weightavg", "xi", "sigma_xi", "DD", "RR"):
        assert same_floats(tab[k], t[k]), k
    assert np.array_equal(c.npairs, t["npairs"].astype(np.uint64))
    if "DR" in tab:
        assert same_floats(tab["DR"], t["DR"])
    if "fit" in kw:
        assert c.fit is not None and c.fit["gamma"] > 0 and c.error_kind == "jackknife"


def test_sky_input_equals_the_command_line(tmp_path, cli):
    """ra, dec, z columns (``sky=True`` / ``--sky``): shuffled randoms, equal-count sky
    jackknife regions and weights, bit for bit."""
    rng = np.random.default_rng(4)
    n = 2500
    ra = rng.uniform(120.0, 240.0, n)
    dec = np.degrees(np.arcsin(rng.uniform(0.0, 0.8, n)))
    z = rng.uniform(0.01, 0.03, n)
    w = rng.uniform(0.5, 2.0, n)
    with open(tmp_path / "sky.csv", "w") as f:
        f.write("ra,dec,z,w\n")
        for row in zip(ra, dec, z, w):
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    run_cli(cli, "corr", "--data", tmp_path / "sky.csv", "--sky", "ra,dec,z", "--weights", "w",
            "--random-factor", "2", "--seed", "5", "--jackknife", "6", "--rmin", "2",
            "--rmax", "30", "--nbins", "5", "--log", "--out", tmp_path / "xi.csv")
    t = read_table(tmp_path / "xi.csv")
    c = vc.xi(np.column_stack([ra, dec, z]), vc.bin_edges(2.0, 30.0, 5, log=True), sky=True,
              weights=w, random_factor=2, seed=5, jackknife=6)
    assert c.estimator == "ls" and c.error_kind == "jackknife"
    for k in ("ravg", "weightavg", "xi", "sigma_xi", "DD", "DR", "RR"):
        assert same_floats(c.table()[k], t[k]), k
    with pytest.raises(ValueError, match="declination"):
        vc.xi(np.column_stack([ra, dec + 90.0, z]), vc.bin_edges(2.0, 30.0, 5), sky=True,
              random_factor=1)
    with pytest.raises(ValueError, match="sky"):
        vc.xi(np.column_stack([ra, dec, z]), vc.bin_edges(2.0, 30.0, 5), sky=True,
              box=100.0, periodic=True)


def test_randoms_and_weights_equal_the_command_line(tmp_path, cli):
    rng = np.random.default_rng(3)
    pts = clustered(1500, 50.0, 2)
    ran = rng.uniform(0, 50.0, (3000, 3))
    w = rng.uniform(0.5, 2.0, len(pts))
    wr = np.ones(len(ran))
    with open(tmp_path / "d.csv", "w") as f:
        f.write("x,y,z,w\n")
        for p, v in zip(pts, w):
            f.write(f"{float(p[0])!r},{float(p[1])!r},{float(p[2])!r},{float(v)!r}\n")
    with open(tmp_path / "r.csv", "w") as f:
        f.write("x,y,z,w\n")
        for p in ran:
            f.write(f"{float(p[0])!r},{float(p[1])!r},{float(p[2])!r},1.0\n")
    run_cli(cli, "corr", "--data", tmp_path / "d.csv", "--randoms", tmp_path / "r.csv",
            "--weights", "w", "--rmin", "0.5", "--rmax", "12", "--nbins", "6", "--log",
            "--out", tmp_path / "xi.csv")
    t = read_table(tmp_path / "xi.csv")
    c = vc.xi(pts, vc.bin_edges(0.5, 12.0, 6, log=True), randoms=ran, weights=w,
              random_weights=wr)
    assert c.estimator == "ls"
    for k in ("ravg", "weightavg", "xi", "sigma_xi", "DD", "DR", "RR"):
        assert same_floats(c.table()[k], t[k]), k


@pytest.mark.parametrize("periodic", [False, True])
def test_pair_counts_equal_an_independent_count(periodic):
    spatial = pytest.importorskip("scipy.spatial")
    pts = clustered(2000, 30.0, 4)
    edges = vc.bin_edges(0.5, 10.0, 7, log=True)
    r = vc.pair_counts(pts, edges, box=30.0 if periodic else None, periodic=periodic)
    tree = spatial.cKDTree(pts, boxsize=30.0 if periodic else None)
    # cKDTree counts pairs with distance <= r (ordered, self-pairs included); the bins are
    # [lo, hi): count strictly below each edge with the previous float.
    cum = tree.count_neighbors(tree, np.nextafter(edges, -np.inf))
    assert np.array_equal(r["npairs"], np.diff(cum).astype(np.uint64))
    # Cross-count of two catalogues equals the brute force.
    a, b = pts[:300], pts[300:700]
    rc = vc.pair_counts(a, edges, b)
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2).ravel()
    ref = np.histogram(d, bins=edges)[0]
    assert np.array_equal(rc["npairs"], ref.astype(np.uint64))
    assert not rc["autocorr"]


def test_results_do_not_depend_on_threads():
    pts = clustered(2000, 40.0, 5)
    e = vc.bin_edges(1.0, 15.0, 5, log=True)
    a = vc.xi(pts, e, box=40.0, random_factor=1.5, jackknife=4, threads=1)
    b = vc.xi(pts, e, box=40.0, random_factor=1.5, jackknife=4, threads=3)
    for k in ("ravg", "xi", "sigma_xi", "DD", "DR", "RR"):
        assert np.array_equal(bits(getattr(a, k)), bits(getattr(b, k))), k


def test_clustering_errors(tmp_path, cli):
    pts = vc.poisson(100, 10.0, seed=1)
    data = write_seeds(tmp_path / "d.csv", pts)
    msg = run_cli(cli, "corr", "--data", data, "--periodic", "--side", "10", "--rmin", "1",
                  "--rmax", "6", "--nbins", "3", "--out", tmp_path / "x.csv",
                  check=False).stderr.strip()
    with pytest.raises(ValueError) as e:
        vc.xi(pts, vc.bin_edges(1.0, 6.0, 3), box=10.0, periodic=True)
    assert msg == "error: --" + str(e.value)
    msg = run_cli(cli, "corr", "--data", data, "--side", "10", "--rmin", "1",
                  "--rmax", "3", "--nbins", "3", "--out", tmp_path / "x.csv",
                  check=False).stderr.strip()
    with pytest.raises(ValueError) as e:
        vc.xi(pts, vc.bin_edges(1.0, 3.0, 3), box=10.0)
    assert "needs randoms" in str(e.value) and "needs randoms" in msg
    with pytest.raises(ValueError, match="edges must increase strictly"):
        vc.pair_counts(pts, [1.0, 3.0, 2.0])
    bad = pts.copy()
    bad[5, 2] = np.nan
    with pytest.raises(ValueError, match="row 5: column 'z' is NaN"):
        vc.xi(bad, [1.0, 2.0], box=10.0, periodic=True)
    with pytest.raises(ValueError, match=r"weights must have shape \(100,\)"):
        vc.pair_counts(pts, [1.0, 2.0], weights=np.ones(3))
