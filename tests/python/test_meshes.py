"""The `vtk` wheel (what ParaView runs) opens vorocosm's binary and zlib-compressed VTU
polyhedra and VTP faces; polyhedron volumes computed from the face stream match the `volume`
cell data and fill the box; FieldData carries the metadata; plyfile reads the PLY with its
per-face cell/neighbor/area properties.

Needs `cargo build --release --examples` (the `meshes` example); run by .ci/run.
"""
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import vtk  # noqa: E402
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("VOROCOSM_TARGET", ROOT / "target" / "release"))
BOX = 2.0


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    out = tmp_path_factory.mktemp("meshes")
    exe = TARGET / "examples" / "meshes"
    if not exe.exists():
        pytest.fail(f"{exe} missing: run cargo build --release --examples first")
    subprocess.run([str(exe), str(out)], check=True)
    return out


def read(path, reader):
    r = reader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


def polyhedron_volumes(grid):
    pts = vtk_to_numpy(grid.GetPoints().GetData())
    vols = []
    for i in range(grid.GetNumberOfCells()):
        cell = grid.GetCell(i)
        assert cell.GetCellType() == 42  # VTK_POLYHEDRON
        v = 0.0
        for j in range(cell.GetNumberOfFaces()):
            ids = cell.GetFace(j).GetPointIds()
            loop = [ids.GetId(k) for k in range(ids.GetNumberOfIds())]
            p0 = pts[loop[0]]
            for a, b in zip(loop[1:-1], loop[2:]):
                v += np.dot(p0, np.cross(pts[a], pts[b])) / 6.0
        vols.append(v)
    return np.array(vols)


def field_string(data, name):
    a = data.GetFieldData().GetAbstractArray(name)
    assert a is not None, name
    return a.GetValue(0)


@pytest.mark.parametrize("name", ["cells.vtu", "cells_zlib.vtu", "cells_ascii.vtu"])
def test_vtk_reads_polyhedra(meshes, name):
    g = read(meshes / name, vtk.vtkXMLUnstructuredGridReader)
    assert g.GetNumberOfCells() == 300
    vol = vtk_to_numpy(g.GetCellData().GetArray("volume"))
    ids = vtk_to_numpy(g.GetCellData().GetArray("seed_id"))
    assert np.array_equal(ids, np.arange(300))
    v = polyhedron_volumes(g)
    assert np.all(v > 0), "faces are oriented outwards"
    assert np.max(np.abs(v - vol) / vol) < 1e-12
    assert abs(v.sum() - BOX) < 1e-12
    assert field_string(g, "length_unit") == "Mpc/h"
    assert field_string(g, "version").startswith("vorocosm ")
    seed = vtk_to_numpy(g.GetFieldData().GetArray("rng_seed"))
    assert seed[0] == 5


def test_binary_is_smaller_and_identical(meshes):
    sizes = {n: (meshes / n).stat().st_size for n in ["cells.vtu", "cells_zlib.vtu", "cells_ascii.vtu"]}
    assert sizes["cells_zlib.vtu"] < sizes["cells.vtu"] < sizes["cells_ascii.vtu"]
    a = read(meshes / "cells.vtu", vtk.vtkXMLUnstructuredGridReader)
    b = read(meshes / "cells_ascii.vtu", vtk.vtkXMLUnstructuredGridReader)
    assert np.array_equal(vtk_to_numpy(a.GetPoints().GetData()), vtk_to_numpy(b.GetPoints().GetData()))


@pytest.mark.parametrize("name", ["faces.vtp", "faces_zlib.vtp"])
def test_vtk_reads_faces(meshes, name):
    p = read(meshes / name, vtk.vtkXMLPolyDataReader)
    n = p.GetNumberOfPolys()
    cell = vtk_to_numpy(p.GetCellData().GetArray("cell"))
    nb = vtk_to_numpy(p.GetCellData().GetArray("neighbor"))
    area = vtk_to_numpy(p.GetCellData().GetArray("area"))
    assert len(cell) == len(nb) == len(area) == n > 300
    assert set(np.unique(nb[nb < 0])) == {-1, -2, -3, -4, -5, -6}
    # Each interior face once, from the lower id.
    assert np.all((nb < 0) | (cell < nb))
    # vtk's own polygon areas equal the area cell data.
    pts = vtk_to_numpy(p.GetPoints().GetData())
    polys = p.GetPolys()
    offs = vtk_to_numpy(polys.GetOffsetsArray())
    conn = vtk_to_numpy(polys.GetConnectivityArray())
    for f in range(0, n, 7):
        loop = pts[conn[offs[f]:offs[f + 1]]]
        a = 0.5 * np.linalg.norm(sum(np.cross(loop[k] - loop[0], loop[k + 1] - loop[0]) for k in range(1, len(loop) - 1)))
        assert abs(a - area[f]) <= 1e-12 * area[f]
    # Wall faces tile the box surface.
    assert abs(area[nb < 0].sum() - 2 * (2 + 2 + 1)) < 1e-12


def test_plyfile_reads_faces_with_properties(meshes):
    from plyfile import PlyData

    ply = PlyData.read(str(meshes / "faces.ply"))
    f = ply["face"]
    vtp = read(meshes / "faces.vtp", vtk.vtkXMLPolyDataReader)
    assert f.count == vtp.GetNumberOfPolys()
    assert np.array_equal(f["cell"], vtk_to_numpy(vtp.GetCellData().GetArray("cell")))
    assert np.array_equal(f["area"], vtk_to_numpy(vtp.GetCellData().GetArray("area")))
    assert ply["vertex"].count == vtp.GetNumberOfPoints()
    cells = PlyData.read(str(meshes / "cells.ply"))
    # Polyhedra mode: every cell's faces, so each interior face twice.
    assert cells["face"].count == 2 * np.sum(f["neighbor"] >= 0) + np.sum(f["neighbor"] < 0)
