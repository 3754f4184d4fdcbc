"""astropy reads the tables the `vorocosm` command line writes (cells, faces, sections,
polygons, lf curves, catalogs, lattice face pixels) as ECSV and FITS, with units, the run's
metadata and the input's ids (`--id-column`) carried to every seed column.

Run by .ci/run in its venv after `cargo build --release --bins`; VOROCOSM_TARGET overrides
target/release.
"""
import os
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest
from astropy import units as u
from astropy.table import Table

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("VOROCOSM_TARGET", ROOT / "target" / "release"))
BIN = TARGET / "vorocosm"


def run(*args):
    if not BIN.exists():
        pytest.fail(f"{BIN} missing: run cargo build --release --bins first")
    r = subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def read(p):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no unit or header warnings
        return Table.read(p)


def meta(t, key, fits):
    return t.meta[key.upper() if fits else key]


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    d = tmp_path_factory.mktemp("seeds")
    rng = np.random.default_rng(11)
    n = 120
    s = Table()
    s["objid"] = (np.arange(n, dtype=np.int64) * 13 + 5 * 10**12)
    s["px"] = rng.random(n) * 50 * u.Mpc
    s["py"] = rng.random(n) * 50 * u.Mpc
    s["pz"] = rng.random(n) * 50 * u.Mpc
    p = d / "seeds.fits"
    s.write(p)
    return p, s


@pytest.mark.parametrize("fmt", ["ecsv", "fits"])
def test_cells_and_faces_with_ids_units_and_meta(tmp_path, seeds, fmt):
    p, s = seeds
    c, f = tmp_path / f"cells.{fmt}", tmp_path / f"faces.{fmt}"
    run("cells", "--seeds", p, "--columns", "px,py,pz", "--id-column", "objid", "--side", 50,
        "--length-unit", "Mpc", "--out", c, "--faces", f)
    t, ft = read(c), read(f)
    fits = fmt == "fits"
    assert list(t["id"]) == list(s["objid"])
    assert t["volume"].unit == u.Mpc**3 and t["x"].unit == u.Mpc
    assert abs(t["volume"].sum() - 50.0**3) < 1e-8
    assert meta(t, "id_column", fits) == "objid"
    assert meta(t, "length_unit" if not fits else "LENUNIT", False) == "Mpc"
    ids = set(s["objid"])
    assert set(ft["cell"]) <= ids
    nb = np.asarray(ft["neighbor"])
    assert set(nb[nb >= 0]) <= ids and set(nb[nb < 0]) <= {-1, -2, -3, -4, -5, -6}
    assert ft["area"].unit == u.Mpc**2


def test_sections_and_polygons(tmp_path, seeds):
    p, s = seeds
    sec, pol = tmp_path / "sections.fits", tmp_path / "polygons.ecsv"
    run("section", "--seeds", p, "--columns", "px,py,pz", "--id-column", "objid", "--side", 50,
        "--length-unit", "Mpc", "--plane", "0,0,1,25", "--out", sec, "--polygons", pol)
    t, pt = read(sec), read(pol)
    assert abs(t["area"].sum() - 2500.0) < 1e-8
    assert t["area"].unit == u.Mpc**2 and t["perimeter"].unit == u.Mpc
    assert set(t["cell"]) <= set(s["objid"])
    assert pt["z"].unit == u.Mpc and np.allclose(pt["z"], 25.0, rtol=0, atol=1e-9)
    assert t.meta["CREATOR"].startswith("vorocosm ")


def test_lf_curve_and_catalog(tmp_path):
    nz = tmp_path / "nz.ecsv"
    run("lf", "nz", "--lf", "schechter", "--mag-bright", "15.27", "--mag-faint", "15.65",
        "--points", "40", "--out", nz)
    t = read(nz)
    assert len(t) == 40 and t["n"].unit == u.sr**-1
    assert t.meta["mag_faint"] == 15.65
    cat = tmp_path / "cat.fits"
    run("catalog", "--poisson", "300", "--side", "10", "--galaxies", "500", "--out", cat)
    c = read(cat)
    assert len(c) == 500 and c["ra"].unit == u.deg
    assert c.meta["SURVEY"] == "box" and c.meta["LENUNIT"] == "Mpc/h"


def test_lattice_face_pixels(tmp_path):
    f = tmp_path / "pixels.fits"
    run("lattice", "--poisson", "200", "--pixels", "24", "--compare", "--faces-out", f)
    t = read(f)
    assert t.colnames == ["x", "y", "z", "i", "j", "k", "cell", "distance"]
    assert len(t) > 100 and np.all(t["distance"] >= 0)


def test_legacy_meshes_carry_the_metadata(tmp_path):
    import vtk
    from plyfile import PlyData

    ply, leg = tmp_path / "m.ply", tmp_path / "m.vtk"
    common = ["--poisson", "40", "--seed", "5", "--length-unit", "Mpc/h"]
    run("mesh", *common, "--format", "ply", "--out", ply)
    run("mesh", *common, "--format", "vtk", "--out", leg)
    c = PlyData.read(str(ply)).comments
    assert "rng_seed: 5" in c and "length_unit: Mpc/h" in c
    assert any(x.startswith("command: ") and "mesh" in x for x in c)
    r = vtk.vtkUnstructuredGridReader()
    r.SetFileName(str(leg))
    r.Update()
    assert r.GetOutput().GetNumberOfCells() == 40
    h = r.GetHeader()
    h = h.decode() if isinstance(h, bytes) else h
    assert "rng_seed=5" in h and "length_unit=Mpc/h" in h and len(h) <= 255
