"""Mock catalogs: equal to the command line's ``vorocosm catalog`` bit for bit on the same seeds,
reproducible from their seed whatever the thread count, with the command line's errors."""

from __future__ import annotations

import numpy as np
import pytest

import vorocosm as vc
from conftest import read_table, run_cli, write_seeds

COLUMNS = ("x", "y", "z", "ra", "dec", "distance", "redshift", "l", "b", "mag", "abs_mag")


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def same_floats(a, b) -> bool:
    """Bitwise equality, NaN (no photometry) equal to NaN."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and bool(
        np.all((bits(a) == bits(b)) | (np.isnan(a) & np.isnan(b)))
    )


CASES = [
    # name, CLI flags, Python keywords
    ("faces-total", ["--galaxies", "3000", "--sample-seed", "7"], {"galaxies": 3000, "seed": 7}),
    ("edges-thick-density", ["--on", "edges", "--thick", "0.8", "--density", "0.05",
                             "--sample-seed", "11"],
     {"on": "edges", "thick": 0.8, "density": 0.05, "seed": 11}),
    ("vertices-default-seed", ["--on", "vertices", "--density", "1"],
     {"on": "vertices", "density": 1.0}),
    ("2dfgrs-schechter", ["--survey", "2dfgrs", "--density", "0.2", "--lf", "schechter",
                          "--mag-max", "17.5", "--zmax", "0.03", "--sample-seed", "3"],
     {"survey": "2dfgrs", "density": 0.2, "lf": "schechter", "mag_max": 17.5, "zmax": 0.03,
      "seed": 3}),
    ("rc3-walls-flat", ["--survey", "rc3", "--walls", "--galaxies", "2000", "--cosmology",
                        "flat:h=0.7,om=0.3", "--zmax", "0.02", "--sample-seed", "5"],
     {"survey": "rc3", "walls": True, "galaxies": 2000, "cosmology": "flat:h=0.7,om=0.3",
      "zmax": 0.02, "seed": 5}),
]


@pytest.mark.parametrize("name,flags,kw", CASES, ids=[c[0] for c in CASES])
def test_catalog_equals_the_command_line_bit_for_bit(tmp_path, cli, name, flags, kw):
    pts = vc.poisson(400, 200.0, seed=21)
    seeds = write_seeds(tmp_path / "s.csv", pts)
    run_cli(cli, "catalog", "--seeds", seeds, "--side", "200", *flags, "--out",
            tmp_path / "c.csv", "-q")
    t = read_table(tmp_path / "c.csv")
    c = vc.catalog(pts, 200.0, **kw)
    assert len(c) == len(t["x"]) > 0
    tab = c.table()
    for k in COLUMNS:
        assert same_floats(tab[k], t[k]), k
    assert np.array_equal(c.cell, t["cell"].astype(np.int64))
    assert np.array_equal(bits(c.measure), bits(t["measure"]))
    if kw.get("on", "faces") == "faces":
        assert np.array_equal(c.generators[:, 1], t["neighbor"].astype(np.int64))


def test_catalog_is_reproducible_from_its_seed_for_any_thread_count():
    pts = vc.poisson(300, 100.0, seed=4)
    a = vc.catalog(pts, 100.0, galaxies=4000, thick=0.5, seed=99, threads=1)
    b = vc.catalog(pts, 100.0, galaxies=4000, thick=0.5, seed=99, threads=3)
    for k in ("positions", "ra", "dec", "redshift", "measure", "offset", "key", "index"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    c = vc.catalog(pts, 100.0, galaxies=4000, thick=0.5, seed=100)
    assert not np.array_equal(a.positions, c.positions)
    # Exactly the total drawn; thick galaxies pushed out of the box are not kept.
    assert a.sample_seed == 99 and a.stats["galaxies_sampled"] == 4000
    assert a.stats["kept"] == len(a) <= 4000


def test_catalog_galaxies_lie_on_their_faces():
    """Thin face galaxies are equidistant from the two seeds whose cells share the face."""
    pts = vc.poisson(200, 1.0, seed=8)
    c = vc.catalog(pts, 1.0, galaxies=2000, seed=1)
    own, nb = c.generators[:, 0], c.generators[:, 1]
    assert np.all(nb >= 0)  # walls excluded by default
    d0 = np.linalg.norm(c.positions - pts[own], axis=1)
    d1 = np.linalg.norm(c.positions - pts[nb], axis=1)
    assert np.max(np.abs(d0 - d1)) < 1e-12
    # Inside the cell of `own`: no seed is nearer than the two generators.
    dall = np.linalg.norm(c.positions[:, None, :] - pts[None, :, :], axis=2).min(axis=1)
    assert np.all(dall >= d0 - 1e-12)


def test_catalog_periodic_positions_are_wrapped():
    pts = vc.poisson(300, 10.0, seed=6)
    c = vc.catalog(pts, 10.0, periodic=True, density=2.0, seed=2)
    assert len(c) > 0
    assert np.all((c.positions >= 0) & (c.positions <= 10.0))


def cli_error(cli, *args) -> str:
    r = run_cli(cli, *args, check=False)
    assert r.returncode == 2, r.stderr
    return r.stderr.strip()[len("error: "):]


def test_catalog_errors(tmp_path, cli):
    pts = vc.poisson(50, 100.0, seed=1)
    seeds = write_seeds(tmp_path / "s.csv", pts)
    for flags, kw in [
        (["--survey", "moon"], {"survey": "moon"}),
        (["--on", "cells"], {"on": "cells"}),
        (["--lf", "magic", "--mag-max", "17"], {"lf": "magic", "mag_max": 17.0}),
        (["--cosmology", "flat:h=-1"], {"cosmology": "flat:h=-1"}),
    ]:
        msg = cli_error(cli, "catalog", "--seeds", seeds, "--side", "100", "--galaxies", "10",
                        "--summary", *flags)
        with pytest.raises(ValueError) as e:
            vc.catalog(pts, 100.0, galaxies=10, **kw)
        assert str(e.value) == msg
    with pytest.raises(ValueError, match="give density=D or galaxies=N"):
        vc.catalog(pts, 100.0)
    with pytest.raises(ValueError, match="seed 1 at"):
        vc.catalog(np.array([[1.0, 2, 3], [500.0, 2, 3]]), 100.0, galaxies=1)
