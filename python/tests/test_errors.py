"""Bad input raises Python exceptions with the command line's messages (never a crash)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import vorocosm as vc
from conftest import run_cli, write_seeds


def cli_error(cli, *args) -> str:
    r = run_cli(cli, *args, check=False)
    assert r.returncode == 2, r.stderr
    line = r.stderr.strip()
    assert line.startswith("error: ") and "\n" not in line
    return line[len("error: "):]


SEED_CASES = [
    ("duplicate", [[0.1, 0.2, 0.3], [0.5, 0.5, 0.5], [0.1, 0.2, 0.3]], [], {}),
    ("outside", [[0.1, 0.2, 0.3], [1.5, 0.5, 0.5]], [], {}),
    ("outside-periodic", [[0.1, 0.2, 0.3], [1.0, 0.5, 0.5]], ["--periodic"], {"periodic": True}),
    ("one-seed", [[0.1, 0.2, 0.3]], [], {}),
    ("underflow", [[0.1, 0.2, 1e-300], [0.5, 0.5, 0.5]], [], {}),
    ("amplify-below-1", [[0.1, 0.2, 0.3], [0.5, 0.5, 0.5]], ["--amplify", "0.5"], {"amplify": 0.5}),
    ("outside-amplified", [[0.1, 0.2, 0.3], [1.2, 0.5, 0.5]], ["--amplify", "1.2"], {"amplify": 1.2}),
]


@pytest.mark.parametrize("name,pts,flags,kw", SEED_CASES, ids=[c[0] for c in SEED_CASES])
@pytest.mark.parametrize("func", ["cells", "sections", "mesh"])
def test_seed_errors_have_the_command_lines_message(tmp_path, cli, name, pts, flags, kw, func):
    seeds = write_seeds(tmp_path / "s.csv", np.array(pts))
    msg = cli_error(cli, "cells", "--seeds", seeds, "--side", "1", "--summary", *flags)
    extra = {"planes": [[0, 0, 1, 0.5]]} if func == "sections" else {}
    with pytest.raises(ValueError) as e:
        getattr(vc, func)(pts, **kw, **extra)
    assert str(e.value) == msg


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates(bad):
    pts = vc.poisson(10, seed=1)
    pts[7, 1] = bad
    with pytest.raises(ValueError, match=r"^seed 7: coordinate .* is not a finite number$"):
        vc.cells(pts)


def test_section_errors_have_the_command_lines_message(tmp_path, cli):
    seeds = write_seeds(tmp_path / "s.csv", vc.poisson(30, seed=2))
    msg = cli_error(cli, "section", "--seeds", seeds, "--side", "1", "--plane", "0,0,0,0.5",
                    "--summary")
    with pytest.raises(ValueError, match="^" + msg + "$"):
        vc.sections(vc.poisson(30, seed=2), planes=[[0, 0, 0, 0.5]])
    msg = cli_error(cli, "section", "--seeds", seeds, "--side", "1", "--sphere", "0.5,0.5,0.5,-1",
                    "--summary")
    with pytest.raises(ValueError) as e:
        vc.sections(vc.poisson(30, seed=2), spheres=[[0.5, 0.5, 0.5, -1]])
    assert str(e.value) == msg


def test_analytic_errors_have_the_command_lines_message(tmp_path, cli):
    msg = cli_error(cli, "curve", "no-such-curve", "--at", "1")
    with pytest.raises(ValueError) as e:
        vc.curve("no-such-curve", 1.0)
    assert str(e.value) == msg
    msg = cli_error(cli, "curve", "kiang-pdf", "--at", "1")
    with pytest.raises(ValueError) as e:
        vc.curve("kiang-pdf", 1.0)
    assert str(e.value) == msg
    msg = cli_error(cli, "curve", "kiang-pdf", "--at", "-1", "--param", "c=5")
    with pytest.raises(ValueError) as e:
        vc.curve("kiang-pdf", [1.0, -1.0], c=5)
    assert str(e.value) == msg
    msg = cli_error(cli, "meijer-g", "--order", "3,0", "--lower", "0", "--at", "1")
    with pytest.raises(ValueError) as e:
        vc.meijer_g(3, 0, [], [0.0], 1.0)
    assert str(e.value) == msg
    (tmp_path / "v.csv").write_text("v\n1\n2\n3\n")
    msg = cli_error(cli, "fit", "--data", tmp_path / "v.csv", "--column", "v", "--method", "magic")
    with pytest.raises(ValueError) as e:
        vc.fit([1.0, 2.0, 3.0], method="magic")
    assert str(e.value) == msg
    msg = cli_error(cli, "fit", "--data", tmp_path / "v.csv", "--column", "v", "--models", "kiang,zipf")
    with pytest.raises(ValueError) as e:
        vc.fit([1.0, 2.0, 3.0], "kiang,zipf")
    assert str(e.value) == msg
    msg = cli_error(cli, "lf", "nz", "--lf", "schechter", "--mag-bright", "16", "--mag-faint", "15",
                    "--summary")
    with pytest.raises(ValueError) as e:
        vc.lf_nz("schechter", 16, 15)
    assert str(e.value) == msg


def test_argument_errors():
    pts = vc.poisson(20, seed=3)
    with pytest.raises(ValueError, match=r"\(N, 3\) array, got shape \(20, 2\)"):
        vc.cells(pts[:, :2])
    with pytest.raises(ValueError, match=r"got shape \(60,\)"):
        vc.cells(pts.ravel())
    with pytest.raises(ValueError, match="threads must be a whole number >= 1"):
        vc.cells(pts, threads=0)
    with pytest.raises(ValueError, match="periodic box needs none"):
        vc.cells(pts, periodic=True, amplify=1.2)
    with pytest.raises(ValueError, match="degenerate domain: box has zero or negative extent on axis 2"):
        vc.cells(pts, ([0, 0, 0], [1, 1, 0]))
    with pytest.raises(ValueError, match="box must be None"):
        vc.cells(pts, "unit")
    with pytest.raises(ValueError, match="box lo must be a number or 3 numbers"):
        vc.cells(pts, ([0, 0], [1, 1, 1]))
    with pytest.raises(ValueError, match="select must be None"):
        vc.mesh(pts, select=[0.5, 0.2])
    with pytest.raises(ValueError, match="is not a seed id"):
        vc.mesh(pts, select=np.array([3, 20]))
    with pytest.raises(ValueError, match="lower corner exceeds upper corner"):
        vc.mesh(pts, select=("box", [1, 1, 1], [0, 0, 0]))
    with pytest.raises(ValueError):
        vc.poisson(-1)
    with pytest.raises(ValueError, match="unknown lattice 'hcp'"):
        vc.lattice("hcp", 2)
    with pytest.raises(ValueError, match="triples must be a whole number >= 1, got 0"):
        vc.sections(pts, triples=0)


def test_too_many_threads_are_capped_with_a_warning():
    pts = vc.poisson(50, seed=4)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        c = vc.cells(pts, threads=100000)
    assert any(issubclass(x.category, RuntimeWarning) and "cores" in str(x.message) for x in w)
    assert np.array_equal(c.volumes, vc.cells(pts).volumes)
