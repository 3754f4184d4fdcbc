"""The analytic curves, Meijer G, the fits, N(z) and the completeness: equal to the command
line's JSON output (shortest round-trip floats, so bit for bit)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vorocosm as vc
from conftest import read_table, run_cli, run_json, write_seeds  # noqa: F401

CURVES = [
    ("kiang-pdf", {"c": 5.0}, [0.0, 0.5, 1.0, 2.0, 7.5]),
    ("kiang-sf", {"d": 2.75}, [0.1, 1.0, 30.0, 300.0]),
    ("gengamma-pdf", {"a": 1.1, "b": 0.8, "c": 4.2}, [0.2, 1.0, 3.0]),
    ("fn-sf", {"d": 3.0}, [0.5, 1.0, 11.1]),
    ("pvt-section-area-pdf", {}, [0.05, 0.5, 1.0, 4.0]),
    ("pvt-section-radius-df", {"b": 1.0}, [0.2, 0.6, 1.0, 1.5]),
    ("npvt-section-radius-sf", {"b": 1.0}, [0.3, 1.0]),
]


@pytest.mark.parametrize("name,params,xs", CURVES, ids=[c[0] for c in CURVES])
def test_curves_equal_the_command_line(cli, name, params, xs):
    args = ["curve", name, "--at", ",".join(map(repr, xs)), "--ln"]
    for k, v in params.items():
        args += ["--param", f"{k}={v!r}"]
    ref = run_json(cli, *args)["points"]
    vals, lns = vc.curve(name, xs, ln=True, **params)
    assert vals.tolist() == [r["value"] for r in ref]
    assert [None if not math.isfinite(v) else v for v in lns.tolist()] == [r["ln_value"] for r in ref]


def test_curve_shapes_and_known_values():
    x = np.linspace(0.0, 3.0, 12).reshape(3, 4)
    v = vc.curve("exp-sf", x, b=1.5)
    assert v.shape == (3, 4) and np.allclose(v, np.exp(-x / 1.5), rtol=1e-15)
    assert float(vc.curve("exp-pdf", 1.0)) == math.exp(-1.0)
    assert "kiang-pdf" in vc.curve_names() and len(vc.curve_names()) == len(set(vc.curve_names()))


def test_meijer_g_equals_the_command_line_and_bessel(cli):
    kv = pytest.importorskip("scipy.special").kv
    z = [0.1, 0.5, 2.0, 7.0]
    b = [0.0, 0.5]
    ref = run_json(cli, "meijer-g", "--order", "2,0", "--lower", "0,0.5", "--at", ",".join(map(repr, z)))["points"]
    g = vc.meijer_g(2, 0, [], b, z)
    assert g.tolist() == [r["value"] for r in ref]
    # G^{2,0}_{0,2}(b1, b2 | z) = 2 z^((b1+b2)/2) K_{b1-b2}(2 sqrt z) (DLMF 16.18).
    zz = np.array(z)
    bessel = 2 * zz**0.25 * kv(-0.5, 2 * np.sqrt(zz))
    assert np.allclose(g, bessel, rtol=1e-10, atol=0)


def test_fits_equal_the_command_line(tmp_path, cli):
    v = vc.cells(vc.poisson(1500, seed=51), periodic=True).volumes
    with open(tmp_path / "v.csv", "w") as f:
        f.write("volume\n" + "".join(f"{float(x)!r}\n" for x in v))
    for method in ("ml", "chi2"):
        ref = run_json(cli, "fit", "--data", tmp_path / "v.csv", "--column", "volume",
                       "--models", "kiang,fn,exp", "--normalize", "mean", "--method", method,
                       "--bins", "25")
        r = vc.fit(v, ["kiang", "fn", "exp"], method=method, bins=25, normalize="mean")
        assert r["n"] == ref["n"] and r["mean"] == ref["mean"]
        for m in ref["models"]:
            assert r["models"][m["model"]] == m
    # The Poisson–Voronoi volume distribution is close to a gamma with c ≈ 5.6 (Kiang).
    c = vc.fit(v, "kiang", normalize="mean")["models"]["kiang"]["parameters"]["c"]
    assert 5.0 < c < 6.2


def test_lf_nz_and_completeness_equal_the_command_line(tmp_path, cli):
    ref = run_json(cli, "lf", "nz", "--lf", "ml", "--mag-bright", "15.27", "--mag-faint",
                   "15.65", "--shape-c", "0.12", "--out", tmp_path / "nz.csv", "--summary")
    r = vc.lf_nz("ml", 15.27, 15.65, c=0.12)
    for k in ("flux_min", "flux_max", "flux_mid", "z_pos_max_analytic", "z_pos_max_numeric",
              "z_pos_max_analytic_at_flux_max", "z_pos_max_analytic_at_flux_min", "n_max"):
        assert r[k] == ref[k], k
    assert r["lf"] == ref["lf"]
    t = read_table(tmp_path / "nz.csv")  # written with 11 significant digits
    assert np.allclose(r["z"], t["z"], rtol=1e-10, atol=0)
    assert np.allclose(r["n"], t["n"], rtol=1e-10, atol=0)
    ref = run_json(cli, "lf", "completeness", "--mag-limit", "19.61", "--out", tmp_path / "e.csv",
                   "--summary")
    e = vc.completeness(19.61)
    assert e["z_complete"] == ref["z_complete"] and e["z_empty"] == ref["z_empty"]
    assert abs(e["z_complete"] - 0.0442) < 5e-5  # the paper's 2dFGRS value
    t = read_table(tmp_path / "e.csv")
    assert np.allclose(e["epsilon"], t["epsilon"], rtol=1e-10, atol=1e-12)
