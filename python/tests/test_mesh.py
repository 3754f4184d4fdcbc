"""vorocosm.mesh: the same welded mesh as the command line (files written by both are byte for
byte equal but for the lines describing the run), VTK-ready arrays, and files that VTK reads."""

from __future__ import annotations

import errno

import numpy as np
import pytest

import vorocosm as vc
from conftest import run_cli, write_seeds

SELECTIONS = [
    (None, None),
    (("box", [0.2, 0.2, 0.2], [0.6, 0.7, 0.8]), "box:0.2,0.2,0.2,0.6,0.7,0.8"),
    (("sphere", [0.5, 0.5, 0.5], 0.25), "sphere:0.5,0.5,0.5,0.25"),
    (("plane", [0.0, 0.3, 1.0], 0.6), "plane:0,0.3,1,0.6"),
]


def without_metadata(data: bytes, ext: str) -> bytes:
    """The mesh file without the lines that describe the run (the CLI writes its command line and
    seed source there, Python its own): the legacy VTK title line, PLY `comment` lines, OBJ `#`
    lines. What remains is the geometry and topology, which must be the same bytes."""
    if ext == "vtk":
        lines = data.split(b"\n")
        assert lines[1].startswith(b"vorocosm "), lines[1][:80]
        return b"\n".join(lines[:1] + lines[2:])
    if ext == "ply":
        head, sep, body = data.partition(b"end_header\n")
        keep = [l for l in head.split(b"\n") if not l.startswith(b"comment ")]
        return b"\n".join(keep) + sep + body
    if ext == "obj":
        return b"\n".join(l for l in data.split(b"\n") if not l.startswith(b"#"))
    return data


@pytest.mark.parametrize("faces_only", [False, True])
@pytest.mark.parametrize("select,cli_select", SELECTIONS, ids=["all", "box", "sphere", "plane"])
@pytest.mark.parametrize("fmt", ["vtk", "ply", "ply-ascii", "obj"])
def test_files_equal_the_command_lines(tmp_path, cli, faces_only, select, cli_select, fmt):
    pts = vc.poisson(400, seed=41)
    seeds = write_seeds(tmp_path / "seeds.csv", pts)
    ext = fmt.split("-")[0]
    ours, theirs = tmp_path / f"py.{ext}", tmp_path / f"cli.{ext}"
    args = ["mesh", "--seeds", seeds, "--side", "1", "--format", ext, "--out", theirs]
    if fmt == "ply-ascii":
        args.append("--ascii")
    if faces_only:
        args.append("--faces-only")
    if cli_select:
        args += ["--select", cli_select]
    run_cli(cli, *args)
    m = vc.mesh(pts, select=select, faces_only=faces_only)
    vc.write_mesh(ours, m, format=fmt if fmt == "ply-ascii" else None)
    assert without_metadata(ours.read_bytes(), ext) == without_metadata(theirs.read_bytes(), ext)


def test_id_selection_and_periodic_meshes(tmp_path, cli):
    pts = vc.poisson(300, seed=42)
    seeds = write_seeds(tmp_path / "seeds.csv", pts)
    (tmp_path / "ids.txt").write_text("5 17 3 200\n")
    run_cli(cli, "mesh", "--seeds", seeds, "--side", "1", "--periodic", "--format", "vtk",
            "--select", f"ids:{tmp_path / 'ids.txt'}", "--out", tmp_path / "cli.vtk")
    m = vc.mesh(pts, periodic=True, select=np.array([5, 17, 3, 200]))
    assert m.cell_ids.tolist() == [3, 5, 17, 200]
    m.write(tmp_path / "py.vtk")
    assert without_metadata((tmp_path / "py.vtk").read_bytes(), "vtk") == without_metadata(
        (tmp_path / "cli.vtk").read_bytes(), "vtk"
    )


def test_arrays_are_consistent_and_vtk_ready():
    pts = vc.poisson(300, seed=43)
    c = vc.cells(pts)
    m = vc.mesh(pts)
    assert np.array_equal(m.cell_ids, c.ids)
    assert np.array_equal(m.cell_volumes, c.volumes)
    assert np.array_equal(m.cell_n_faces, c.n_faces)
    assert np.array_equal(np.diff(m.cell_face_offsets), c.n_faces)
    assert m.face_connectivity.max() < len(m.points)
    # Padded faces: [n, ids...] per face.
    pad = m.polydata_faces()
    assert len(pad) == len(m.face_connectivity) + len(m.face_cells)
    at, f = 0, 0
    while at < len(pad):
        n = pad[at]
        assert np.array_equal(pad[at + 1 : at + 1 + n], m.face_connectivity[m.face_offsets[f]:m.face_offsets[f + 1]])
        at, f = at + 1 + n, f + 1
    assert f == len(m.face_cells)
    # Polyhedron streams: [length, n_faces, (n, ids...) per face] per cell.
    cells, types = m.polyhedra()
    assert np.all(types == vc.VTK_POLYHEDRON) and len(types) == len(m)
    at = 0
    for i in range(len(m)):
        length, nf = cells[at], cells[at + 1]
        assert nf == m.cell_n_faces[i]
        j = at + 2
        for f in range(m.cell_face_offsets[i], m.cell_face_offsets[i + 1]):
            n = cells[j]
            assert np.array_equal(cells[j + 1 : j + 1 + n], m.face_connectivity[m.face_offsets[f]:m.face_offsets[f + 1]])
            j += 1 + n
        assert j - at - 1 == length
        at = j
    assert at == len(cells)
    # Watertight: in polyhedra mode every directed edge of a cell has its opposite in that cell.
    for i in range(0, len(m), 37):
        edges = set()
        for f in range(m.cell_face_offsets[i], m.cell_face_offsets[i + 1]):
            loop = m.face_connectivity[m.face_offsets[f]:m.face_offsets[f + 1]].tolist()
            edges |= {(a, b) for a, b in zip(loop, loop[1:] + loop[:1])}
        assert all((b, a) in edges for a, b in edges)


def test_vtk_reads_the_xml_files(tmp_path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    pts = vc.poisson(200, seed=44)
    m = vc.mesh(pts)
    for fmt in ("vtu", "vtu-zlib", "vtu-ascii"):
        p = tmp_path / f"m-{fmt}.vtu"
        m.write(p, format=fmt)
        r = vtk.vtkXMLUnstructuredGridReader()
        r.SetFileName(str(p))
        r.Update()
        g = r.GetOutput()
        assert g.GetNumberOfCells() == len(m) and g.GetNumberOfPoints() == len(m.points)
        assert np.array_equal(vtk_to_numpy(g.GetPoints().GetData()), m.points)
        fd = g.GetFieldData()
        names = {fd.GetAbstractArray(i).GetName() for i in range(fd.GetNumberOfArrays())}
        assert "version" in names and "interface" in names
    mf = vc.mesh(pts, faces_only=True)
    mf.write(tmp_path / "f.vtp")
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(tmp_path / "f.vtp"))
    r.Update()
    assert r.GetOutput().GetNumberOfPolys() == len(mf.face_cells)


def test_pyvista_objects():
    pv = pytest.importorskip("pyvista")
    pts = vc.poisson(150, seed=45)
    mf = vc.mesh(pts, faces_only=True)
    pd = mf.to_pyvista()
    assert pd.n_cells == len(mf.face_cells) and pd.n_points == len(mf.points)
    assert abs(pd.area - mf.face_areas.sum()) < 1e-12 * pd.area
    g = vc.mesh(pts).to_pyvista()
    assert isinstance(g, pv.UnstructuredGrid) and g.n_cells == 150
    assert np.array_equal(g.cell_data["cell_id"], np.arange(150))


def test_write_errors(tmp_path):
    m = vc.mesh(vc.poisson(50, seed=46))
    with pytest.raises(FileNotFoundError) as e:
        m.write(tmp_path / "no" / "such" / "dir" / "m.vtu")
    assert e.value.errno == errno.ENOENT and e.value.filename.endswith("m.vtu")
    with pytest.raises(ValueError, match="unknown mesh format 'stl'"):
        m.write(tmp_path / "m.stl", format="stl")
    with pytest.raises(ValueError, match="cannot tell the format"):
        m.write(tmp_path / "m.dat")
    empty = vc.mesh(vc.poisson(50, seed=46), select=("box", [0.0] * 3, [1e-9] * 3))
    assert len(empty) == 0
    with pytest.raises(ValueError, match="nothing to write"):
        empty.write(tmp_path / "e.vtu")
    assert not list(tmp_path.iterdir())  # nothing half-written
    bad = vc.Mesh(dict(m.to_dict(), face_connectivity=m.face_connectivity + len(m.points)))
    with pytest.raises(ValueError, match="out of range"):
        bad.write(tmp_path / "b.vtu")
