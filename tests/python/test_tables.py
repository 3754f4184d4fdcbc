"""astropy reads vorocosm's ECSV and FITS tables with units, dtypes, descriptions and metadata,
and seed files that astropy writes (CSV, ECSV, FITS) give vorocosm identical cells.

Run by .ci/run in its venv: `python -m pytest tests/python`. Needs the release build of the
`tables` example (`cargo build --release --examples`); VOROCOSM_TARGET overrides target/release.
"""
import json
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
EXAMPLE = TARGET / "examples" / "tables"


def run_example(out, seeds=None):
    if not EXAMPLE.exists():
        pytest.fail(f"{EXAMPLE} missing: run cargo build --release --examples first")
    cmd = [str(EXAMPLE), str(out)] + ([str(seeds)] if seeds else [])
    subprocess.run(cmd, check=True)


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    out = tmp_path_factory.mktemp("tables")
    run_example(out)
    return out


def check_meta(meta, fits):
    key = (lambda k: k.upper()) if fits else (lambda k: k)
    names = {
        "version": "CREATOR", "command": "CMDLINE", "rng_seed": "RNGSEED",
        "length_unit": "LENUNIT", "periodic": "PERIODIC", "note": "NOTE",
    }
    k = (lambda n: names[n]) if fits else (lambda n: n)
    assert meta[k("version")].startswith("vorocosm ")
    assert "tables" in meta[k("command")]
    assert meta[k("rng_seed")] == 42
    assert meta[k("length_unit")] == "Mpc/h"
    assert meta[k("periodic")] is False
    assert meta[k("note")] == "example tables: 200 Poisson seeds"
    if fits:
        assert [meta[f"DOMHI{i}"] for i in (1, 2, 3)] == [2.0, 1.0, 1.0]
        assert all(isinstance(meta[f"DOMLO{i}"], float) for i in (1, 2, 3))
    else:
        assert meta["domain_lo"] == [0.0, 0.0, 0.0]
        assert meta["domain_hi"] == [2.0, 1.0, 1.0]


@pytest.mark.parametrize("fmt", ["ecsv", "fits"])
def test_astropy_reads_cells_with_units_and_meta(tables, fmt):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no unit or header warnings
        t = Table.read(tables / f"cells.{fmt}")
    assert t.colnames == ["id", "x", "y", "z", "volume", "area", "faces", "vertices", "edges"]
    assert len(t) == 200
    L = u.Unit("Mpc/h")
    assert t["x"].unit == L and t["z"].unit == L
    assert t["volume"].unit == L**3
    assert t["area"].unit == L**2
    assert t["faces"].unit is None
    native = lambda c: t[c].dtype.newbyteorder("=")  # FITS columns are big-endian
    assert native("id") == np.int64
    assert native("faces") == np.uint32
    assert native("volume") == np.float64
    if fmt == "ecsv":
        assert t["volume"].description == "cell volume"
    check_meta(t.meta, fmt == "fits")
    # Euler for every cell, and the volumes fill the box [0,2]x[0,1]^2.
    assert np.all(t["vertices"].astype(int) - t["edges"].astype(int) + t["faces"].astype(int) == 2)
    assert abs(np.sum(t["volume"]) - 2.0) < 1e-12
    q = (t["volume"].quantity).to(u.Unit("Mpc3 / h3"))
    assert q.unit == L**3


def test_formats_hold_identical_values(tables):
    e = Table.read(tables / "cells.ecsv")
    f = Table.read(tables / "cells.fits")
    c = Table.read(tables / "cells.csv", format="ascii.csv")
    for name in e.colnames:
        assert np.array_equal(np.asarray(e[name]), np.asarray(f[name])), name
        assert np.array_equal(np.asarray(e[name]), np.asarray(c[name])), name
    fe = Table.read(tables / "faces.ecsv")
    ff = Table.read(tables / "faces.fits")
    assert fe.colnames == ["cell", "neighbor", "area", "vertices", "nx", "ny", "nz"]
    for name in fe.colnames:
        assert np.array_equal(np.asarray(fe[name]), np.asarray(ff[name])), name
    assert ff["area"].unit == u.Unit("Mpc/h") ** 2
    assert set(np.unique(fe["neighbor"][fe["neighbor"] < 0])) == {-1, -2, -3, -4, -5, -6}
    # Each cell's face areas add up to its surface area.
    areas = np.bincount(fe["cell"], weights=fe["area"], minlength=len(e))
    assert np.allclose(areas, e["area"], rtol=1e-12, atol=0)


def test_plain_csv_reads_with_pandas_and_numpy_defaults(tables):
    import pandas as pd

    d = pd.read_csv(tables / "cells.csv")
    assert list(d.columns)[:5] == ["id", "x", "y", "z", "volume"]
    a = np.genfromtxt(tables / "cells.csv", delimiter=",", names=True)
    assert a.shape == (200,)
    # The ECSV body is a CSV with '#' header lines.
    e = pd.read_csv(tables / "cells.ecsv", comment="#")
    assert np.array_equal(e["volume"].to_numpy(), d["volume"].to_numpy())


def test_json_meta(tables):
    j = json.loads((tables / "meta.json").read_text())
    m = j["meta"]
    assert m["rng_seed"] == 42 and m["length_unit"] == "Mpc/h"
    assert m["amplify"] is None and m["periodic"] is False
    assert m["domain_hi"] == [2.0, 1.0, 1.0]


def test_seed_files_written_by_astropy_give_identical_cells(tmp_path):
    rng = np.random.default_rng(3)
    n = 150
    seeds = Table()
    seeds["galaxy"] = np.arange(n, dtype=np.int64) * 11 + 10**15
    seeds["x"] = rng.random(n) * u.Mpc
    seeds["y"] = rng.random(n) * u.Mpc
    seeds["z"] = rng.random(n) * u.Mpc
    seeds["id"] = seeds["galaxy"]  # the default id column
    outs = {}
    for fmt, kw in [("ecsv", {}), ("fits", {}), ("csv", {"format": "ascii.csv"})]:
        p = tmp_path / f"seeds.{fmt}"
        seeds.write(p, **kw)
        o = tmp_path / f"out_{fmt}"
        run_example(o, p)
        outs[fmt] = Table.read(o / "cells.ecsv")
    # numpy.savetxt with a '#' header, whitespace-separated.
    p = tmp_path / "seeds.txt"
    np.savetxt(p, np.column_stack([seeds["id"], seeds["x"], seeds["y"], seeds["z"]]),
               header="id x y z", fmt=["%d", "%.17g", "%.17g", "%.17g"])
    run_example(tmp_path / "out_txt", p)
    outs["txt"] = Table.read(tmp_path / "out_txt" / "cells.ecsv")
    ref = outs["ecsv"]
    assert np.array_equal(ref["id"], seeds["galaxy"])  # ids carried, not row numbers
    assert abs(np.sum(ref["volume"]) - 1.0) < 1e-12
    for fmt, t in outs.items():
        for name in ["id", "x", "y", "z", "volume", "area", "faces"]:
            assert np.array_equal(np.asarray(t[name]), np.asarray(ref[name])), (fmt, name)
    assert ref["x"].unit == u.Mpc  # the length unit comes from the seed file
