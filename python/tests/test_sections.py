"""vorocosm.sections: plane and sphere sections equal to the command line's tables bit for bit,
and their invariants."""

from __future__ import annotations

import numpy as np
import pytest

import vorocosm as vc
from conftest import read_table, run_cli, write_seeds
from test_cells import bits


def _seed_args(tmp_path, pts, box, periodic, amplify):
    lo, hi = vc._box(box)
    a = ["--seeds", write_seeds(tmp_path / "seeds.csv", pts), "--box", ",".join(map(repr, lo + hi))]
    if periodic:
        a.append("--periodic")
    if amplify is not None:
        a += ["--amplify", repr(amplify)]
    return a


PLANE_CASES = [
    ("walls", vc.poisson(1500, seed=31), None, False, None),
    ("periodic", vc.poisson(1500, 2.0, seed=32), 2.0, True, None),
    ("amplify", vc.poisson(1500, 1.0, seed=33, amplify=1.2), 1.0, False, 1.2),
]


@pytest.mark.parametrize("name,pts,box,periodic,amplify", PLANE_CASES, ids=[c[0] for c in PLANE_CASES])
def test_plane_sections_equal_the_command_line(tmp_path, cli, name, pts, box, periodic, amplify):
    planes = np.array([[0.0, 0.0, 1.0, 0.5], [0.3, -0.5, 0.8, 0.21], [1.0, 0.0, 0.0, 0.25]])
    if box == 2.0:
        planes[:, 3] *= 2
    args = ["section", *_seed_args(tmp_path, pts, box, periodic, amplify)]
    for p in planes:
        args += ["--plane", ",".join(map(repr, p.tolist()))]
    run_cli(cli, *args, "--out", tmp_path / "s.csv", "--polygons", tmp_path / "p.csv")
    st = read_table(tmp_path / "s.csv")
    pt = read_table(tmp_path / "p.csv")
    s = vc.sections(pts, box, planes=planes, periodic=periodic, amplify=amplify)
    assert len(s) == len(st["cell"]) > 0
    assert np.array_equal(s.plane, st["plane"].astype(np.int32))
    assert np.array_equal(s.cell, st["cell"].astype(np.int64))
    assert np.array_equal(bits(s.area), bits(st["area"]))
    assert np.array_equal(bits(s.perimeter), bits(st["perimeter"]))
    assert np.array_equal(s.n_sides, st["vertices"].astype(np.int32))
    assert np.array_equal(s.boundary, st["boundary"].astype(bool))
    assert np.array_equal(bits(s.vertices), bits(np.column_stack([pt["x"], pt["y"], pt["z"]])))
    assert np.array_equal(np.diff(s.vertex_offsets), s.n_sides)


def test_random_triples_equal_the_command_line(tmp_path, cli):
    pts = vc.poisson(1200, seed=34)
    run_cli(cli, "section", *_seed_args(tmp_path, pts, None, False, None), "--triples", "2",
            "--plane-seed", "99", "--out", tmp_path / "s.csv")
    st = read_table(tmp_path / "s.csv")
    s = vc.sections(pts, triples=2, plane_seed=99, vertices=False)
    assert s.planes.shape == (6, 4) and "vertices" not in s
    assert np.array_equal(s.cell, st["cell"].astype(np.int64))
    assert np.array_equal(bits(s.area), bits(st["area"]))
    # Each triple is three mutually perpendicular planes through one point.
    n = s.planes[:, :3] / np.linalg.norm(s.planes[:, :3], axis=1)[:, None]
    for t in range(2):
        g = n[3 * t : 3 * t + 3] @ n[3 * t : 3 * t + 3].T
        assert np.allclose(g, np.eye(3), atol=1e-12)


def test_sphere_sections_equal_the_command_line(tmp_path, cli):
    pts = vc.poisson(1500, seed=35)
    spheres = np.array([[0.5, 0.5, 0.5, 0.2], [0.3, 0.6, 0.4, 0.11]])
    args = ["section", *_seed_args(tmp_path, pts, None, False, None)]
    for sp in spheres:
        args += ["--sphere", ",".join(map(repr, sp.tolist()))]
    run_cli(cli, *args, "--out", tmp_path / "s.csv")
    st = read_table(tmp_path / "s.csv")
    s = vc.sections(pts, spheres=spheres, arcs=True)
    assert np.array_equal(s.sphere, st["sphere"].astype(np.int32))
    assert np.array_equal(s.cell, st["cell"].astype(np.int64))
    assert np.array_equal(bits(s.solid_angle), bits(st["solid_angle"]))
    assert np.array_equal(bits(s.area), bits(st["area"]))
    assert np.array_equal(s.n_arcs, st["arcs"].astype(np.int32))
    assert np.array_equal(np.diff(s.arc_offsets), s.n_arcs)
    for k in range(2):
        assert abs(s.solid_angle[s.sphere == k].sum() - 4 * np.pi) < 1e-10
    # Arc points lie on their sphere and on their face plane's circle.
    c = spheres[s.sphere[np.repeat(np.arange(len(s)), s.n_arcs)]]
    p = s.arc_center + s.arc_radius[:, None] * (
        np.cos(s.arc_theta0)[:, None] * s.arc_e1 + np.sin(s.arc_theta0)[:, None] * s.arc_e2
    )
    assert np.allclose(np.linalg.norm(p - c[:, :3], axis=1), c[:, 3], atol=1e-12)


@pytest.mark.parametrize("periodic", [False, True])
def test_plane_polygons_tile_the_section(periodic):
    pts = vc.poisson(2000, seed=36)
    s = vc.sections(pts, planes=[[0, 0, 1, 0.37], [1, 1, 1, 1.5]], periodic=periodic)
    assert abs(s.area[s.plane == 0].sum() - 1.0) < 1e-12
    # x + y + z = 1.5 cuts the unit cube in a regular hexagon of side sqrt(2)/2.
    hexagon = 3 * np.sqrt(3) / 2 * 0.5
    assert abs(s.area[s.plane == 1].sum() - hexagon) < 1e-12
    for i in range(0, len(s), 97):
        poly = s.polygon(i)
        assert len(poly) == s.n_sides[i]
        a = 0.5 * np.linalg.norm(np.cross(poly, np.roll(poly, -1, axis=0)).sum(axis=0))
        assert abs(a - s.area[i]) < 1e-13


def test_exactly_one_kind_of_section():
    pts = vc.poisson(50, seed=1)
    with pytest.raises(ValueError, match="exactly one"):
        vc.sections(pts)
    with pytest.raises(ValueError, match="exactly one"):
        vc.sections(pts, planes=[[0, 0, 1, 0.5]], triples=1)
    with pytest.raises(ValueError, match=r"\(k, 4\)"):
        vc.sections(pts, planes=[[0, 0, 1]])
