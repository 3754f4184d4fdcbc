"""vorocosm.ExactLattice: generated lattices tessellated in their exact frame, as the command
line's ``--lattice KIND --per-side K`` (bit for bit), exact polyhedra at any k and side, and the
difference from tessellating the rounded coordinates."""

from __future__ import annotations

import numpy as np
import pytest

import vorocosm as vc
from conftest import read_table, run_cli


def bits(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


# The exact cell of each lattice: (faces, vertices) and its volume in units of the box volume.
SHAPE = {"sc": (6, 8, 1), "bcc": (14, 24, 2), "fcc": (12, 14, 4)}


@pytest.mark.parametrize("kind", ["sc", "bcc", "fcc"])
@pytest.mark.parametrize("k", [3, 5, 6])
@pytest.mark.parametrize("side", [1e-3, 1.0, 1e3])
def test_periodic_cells_are_the_exact_polyhedron(kind, k, side):
    c = vc.cells(vc.ExactLattice(kind, k), side, periodic=True)
    nf, nv, per = SHAPE[kind]
    assert len(c) == per * k**3
    assert set(c.n_faces.tolist()) == {nf}
    assert set(c.n_vertices.tolist()) == {nv}
    vol = side**3 / (per * k**3)
    assert np.abs(c.volumes / vol - 1).max() < 1e-14
    # the rounded points are the ones vc.lattice gives
    assert np.array_equal(bits(c.points), bits(vc.lattice(kind, k, side)))


@pytest.mark.parametrize("kind", ["sc", "bcc", "fcc"])
@pytest.mark.parametrize("periodic", [False, True])
def test_cells_equal_the_command_line_bit_for_bit(tmp_path, cli, kind, periodic):
    args = ["cells", "--lattice", kind, "--per-side", "5", "--side", "1000"]
    if periodic:
        args.append("--periodic")
    run_cli(cli, *args, "--out", tmp_path / "c.csv", "--faces", tmp_path / "f.csv")
    ct = read_table(tmp_path / "c.csv")
    ft = read_table(tmp_path / "f.csv")
    c = vc.cells(vc.ExactLattice(kind, 5), 1000.0, periodic=periodic)
    assert np.array_equal(c.ids, ct["id"].astype(np.int64))
    assert np.array_equal(bits(c.volumes), bits(ct["volume"]))
    assert np.array_equal(bits(c.areas), bits(ct["area"]))
    assert np.array_equal(c.n_faces, ct["faces"].astype(np.int32))
    f = c.face_table()
    assert np.array_equal(f["neighbor"], ft["neighbor"].astype(np.int64))
    assert np.array_equal(bits(f["area"]), bits(ft["area"]))


def test_rounded_points_are_not_the_exact_lattice():
    # (i + 1/2) / 6 is not a binary number: the rounded seeds give tiny extra faces.
    exact = vc.cells(vc.ExactLattice("fcc", 6), periodic=True)
    rounded = vc.cells(vc.lattice("fcc", 6), periodic=True)
    assert set(exact.n_faces.tolist()) == {12}
    assert max(rounded.n_faces.tolist()) > 12


def test_sections_mesh_and_catalog_take_the_exact_lattice():
    lat = vc.ExactLattice("bcc", 3)
    s = vc.sections(lat, planes=[[0, 0, 1, 0.5]], periodic=True)
    assert abs(s.area.sum() - 1.0) < 1e-12
    m = vc.mesh(lat, faces_only=True, periodic=True)
    assert len(m.face_cells) == 54 * 14 // 2
    cat = vc.catalog(lat, 1.0, galaxies=1000, seed=3, periodic=True)
    assert len(cat) == 1000


def test_bad_lattice_is_one_clear_error():
    with pytest.raises(ValueError, match="unknown lattice"):
        vc.ExactLattice("hcp", 3)
    with pytest.raises(ValueError):
        vc.ExactLattice("sc", 0)
