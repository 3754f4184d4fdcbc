"""vorocosm.cells: equal to the command line's tables bit for bit, invariants of the arrays, and
the input/output conventions (no copy of float64 input, conversion of the rest, thread count)."""

from __future__ import annotations

import numpy as np
import pytest

import vorocosm as vc
from conftest import read_table, run_cli, write_seeds


def bits(a) -> np.ndarray:
    """The bit patterns of a float64 array (so that 0.0 and -0.0 differ, NaN equals itself)."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


# (name, points, box, periodic, amplify)
def _cases():
    rng = np.random.default_rng(20260215)
    lo, hi = [-1.0, -2.0, 0.5], [2.0, 1.0, 3.0]
    clustered = np.concatenate(
        [rng.normal(c, 0.02, size=(150, 3)) for c in rng.uniform(0.2, 0.8, size=(6, 3))]
    )
    return [
        ("poisson-walls", vc.poisson(3000, seed=11), None, False, None),
        ("poisson-periodic", vc.poisson(2500, (lo, hi), seed=12), (lo, hi), True, None),
        ("amplify", vc.poisson(2000, 1.0, seed=13, amplify=1.2), 1.0, False, 1.2),
        # A binary lattice: exact ties everywhere, merged into cubes.
        ("sc-lattice-exact-ties", vc.lattice("sc", 4), None, False, None),
        ("bcc-periodic", vc.lattice("bcc", 3, 3.0), 3.0, True, None),
        ("clustered", np.clip(clustered, 0.0, 1.0), None, False, None),
    ]


CASES = _cases()


def _cli_args(tmp_path, pts, box, periodic, amplify):
    lo, hi = vc._box(box)
    args = ["cells", "--seeds", write_seeds(tmp_path / "seeds.csv", pts)]
    args += ["--box", ",".join(repr(x) for x in lo + hi)]
    if periodic:
        args.append("--periodic")
    if amplify is not None:
        args += ["--amplify", repr(amplify)]
    return args


@pytest.mark.parametrize("name,pts,box,periodic,amplify", CASES, ids=[c[0] for c in CASES])
def test_cells_equal_the_command_line_bit_for_bit(tmp_path, cli, name, pts, box, periodic, amplify):
    args = _cli_args(tmp_path, pts, box, periodic, amplify)
    run_cli(cli, *args, "--out", tmp_path / "cells.csv", "--faces", tmp_path / "faces.csv")
    ct = read_table(tmp_path / "cells.csv")
    ft = read_table(tmp_path / "faces.csv")
    c = vc.cells(pts, box, periodic=periodic, amplify=amplify)
    assert len(c) == len(ct["id"]) > 0
    assert np.array_equal(c.ids, ct["id"].astype(np.int64))
    assert np.array_equal(bits(c.points[c.ids]), bits(np.column_stack([ct["x"], ct["y"], ct["z"]])))
    assert np.array_equal(bits(c.volumes), bits(ct["volume"]))
    assert np.array_equal(bits(c.areas), bits(ct["area"]))
    assert np.array_equal(c.n_faces, ct["faces"].astype(np.int32))
    assert np.array_equal(c.n_vertices, ct["vertices"].astype(np.int32))
    assert np.array_equal(c.n_edges, ct["edges"].astype(np.int32))
    f = c.face_table()
    assert np.array_equal(f["cell"], ft["cell"].astype(np.int64))
    assert np.array_equal(f["neighbor"], ft["neighbor"].astype(np.int64))
    assert np.array_equal(bits(f["area"]), bits(ft["area"]))
    assert np.array_equal(f["vertices"], ft["vertices"].astype(np.int32))
    for k in ("nx", "ny", "nz"):
        assert np.array_equal(bits(f[k]), bits(ft[k]))


def test_poisson_seeds_are_the_command_lines(tmp_path, cli):
    run_cli(cli, "cells", "--poisson", "500", "--seed", "77", "--amplify", "1.3",
            "--side", "2", "--out", tmp_path / "c.csv")
    t = read_table(tmp_path / "c.csv")
    pts = vc.poisson(500, 2.0, seed=77, amplify=1.3)
    ids = t["id"].astype(np.int64)
    assert np.array_equal(bits(pts[ids]), bits(np.column_stack([t["x"], t["y"], t["z"]])))
    c = vc.cells(pts, 2.0, amplify=1.3)
    assert np.array_equal(c.ids, ids)
    assert np.array_equal(bits(c.volumes), bits(t["volume"]))


@pytest.mark.parametrize("periodic", [False, True])
def test_volumes_tile_the_box_and_faces_are_reciprocal(periodic):
    pts = vc.poisson(1500, 2.0, seed=3)
    c = vc.cells(pts, 2.0, periodic=periodic)
    assert abs(c.volumes.sum() - 8.0) < 1e-12 * 8
    assert np.all(c.n_vertices - c.n_edges + c.n_faces == 2)
    assert np.array_equal(np.diff(c.face_offsets), c.n_faces)
    assert c.face_offsets[-1] == len(c.face_neighbors) == len(c.face_areas) == len(c.face_normals)
    assert np.allclose(np.linalg.norm(c.face_normals, axis=1), 1.0, rtol=0, atol=1e-14)
    walls = c.face_neighbors < 0
    assert walls.any() != periodic
    assert np.array_equal(c.touches_wall, np.add.reduceat(walls, c.face_offsets[:-1]) > 0)
    # Each interior face has its twin in the neighbour's list, with the same area bits and the
    # opposite normal (and, periodic, the opposite image shift).
    cell = c.face_cells
    key = {}
    for f in np.flatnonzero(~walls):
        s = tuple(c.face_shifts[f]) if periodic else ()
        key[(int(cell[f]), int(c.face_neighbors[f]), s)] = f
    for (a, b, s), f in key.items():
        g = key[(b, a, tuple(-x for x in s) if periodic else ())]
        assert bits(c.face_areas[f]) == bits(c.face_areas[g])
        assert np.allclose(c.face_normals[f], -c.face_normals[g], rtol=0, atol=1e-12)


def test_polygons_reproduce_areas_and_volumes():
    pts = vc.poisson(600, seed=5)
    c = vc.cells(pts, polygons=True)
    assert np.array_equal(np.diff(c.vertex_offsets), c.n_vertices)
    assert np.array_equal(np.diff(c.face_vertex_offsets), c.face_n_vertices)
    assert c.face_vertices.min() >= 0 and c.face_vertices.max() < len(c.vertices)
    cell_of_face = np.repeat(np.arange(len(c)), c.n_faces)
    vol = np.zeros(len(c))
    moment = np.zeros((len(c), 3))
    for f in range(len(c.face_neighbors)):
        poly = c.polygon(f)
        i = cell_of_face[f]
        # each loop uses only its own cell's vertices
        lo, hi = c.vertex_offsets[i], c.vertex_offsets[i + 1]
        loop = c.face_vertices[c.face_vertex_offsets[f]:c.face_vertex_offsets[f + 1]]
        assert np.all((loop >= lo) & (loop < hi))
        # Newell area vector = area × outward normal (to rounding, relative to the cell's size).
        area_vec = 0.5 * np.cross(poly, np.roll(poly, -1, axis=0)).sum(axis=0)
        err = np.linalg.norm(area_vec - c.face_areas[f] * c.face_normals[f])
        assert err <= 1e-12 * c.areas[i]
        # Tetrahedra (seed, p0, pk, pk+1): volume and first moment.
        s = c.points[c.ids[i]]
        for k in range(1, len(poly) - 1):
            t = np.array([poly[0], poly[k], poly[k + 1]]) - s
            v = np.dot(t[0], np.cross(t[1], t[2])) / 6.0
            vol[i] += v
            moment[i] += v * (s + t.sum(axis=0) / 4)
    assert np.allclose(vol, c.volumes, rtol=1e-12, atol=0)
    assert np.allclose(moment / vol[:, None], c.centroids, rtol=0, atol=1e-12)


def test_no_copy_of_float64_input_and_one_conversion_of_others():
    pts = vc.poisson(400, seed=9)
    c = vc.cells(pts)
    assert c.points is pts  # used in place
    f32 = pts.astype(np.float32)
    c32 = vc.cells(f32)
    assert c32.points.dtype == np.float64 and c32.points is not f32
    ref = vc.cells(f32.astype(np.float64))
    assert np.array_equal(bits(c32.volumes), bits(ref.volumes))
    fortran = np.asfortranarray(pts)
    assert np.array_equal(bits(vc.cells(fortran).volumes), bits(c.volumes))
    strided = np.zeros((400, 6))
    strided[:, ::2] = pts
    assert np.array_equal(bits(vc.cells(strided[:, ::2]).volumes), bits(c.volumes))
    assert np.array_equal(bits(vc.cells(pts.tolist()).volumes), bits(c.volumes))


def test_outputs_are_owned_contiguous_arrays():
    c = vc.cells(vc.poisson(300, seed=2), polygons=True)
    for k in c.keys():
        v = c[k]
        if isinstance(v, np.ndarray) and k != "points":
            assert v.flags.c_contiguous, k
            assert v.flags.writeable, k
    assert c.ids.dtype == np.int64 and c.face_offsets.dtype == np.int64
    assert c.n_faces.dtype == np.int32 and c.touches_wall.dtype == np.bool_
    assert c.centroids.shape == (300, 3) and c.face_normals.shape[1] == 3


def test_results_do_not_depend_on_the_thread_count():
    pts = vc.poisson(3000, seed=21)
    ref = vc.cells(pts, threads=1, polygons=True)
    for t in (2, 3):
        c = vc.cells(pts, threads=t, polygons=True)
        for k in ref.keys():
            if isinstance(ref[k], np.ndarray):
                assert np.array_equal(ref[k], c[k]), (t, k)


def test_faces_false_skips_the_face_table():
    pts = vc.poisson(200, seed=4)
    c = vc.cells(pts, faces=False)
    assert "face_offsets" not in c
    assert np.array_equal(bits(c.volumes), bits(vc.cells(pts).volumes))
    with pytest.raises(ValueError, match="faces=False"):
        c.neighbors(0)


def test_lattices_give_their_polyhedra():
    for kind, k, faces, per in (("sc", 4, 6, 1), ("bcc", 3, 14, 2), ("fcc", 2, 12, 4)):
        c = vc.cells(vc.lattice(kind, k), periodic=True)
        assert len(c) == per * k**3
        assert np.all(c.n_faces == faces), kind
        assert np.allclose(c.volumes, 1.0 / len(c), rtol=1e-13, atol=0)
