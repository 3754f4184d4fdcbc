#!/usr/bin/env python3
"""Optional independent check of `vorocosm mesh` output with the meshio package (not part of
`cargo test`; the Rust tests use their own small readers).

    pip install meshio==5.3.5
    cargo build --release
    python3 scripts/check_mesh_meshio.py [path/to/vorocosm]

It writes a Poisson tessellation of the box [0,2]x[0,1]x[0,1] and a cubic lattice, reads the
files back with meshio and checks the numbers of points, cells and faces against the command's
JSON summary, that every polyhedron is a closed oriented surface, and that the divergence-theorem
volumes of the polyhedra meshio returns sum to the box volume (relative 1e-12).

meshio 5.3.5 cannot read every valid file, and the script works around what it can:
  * legacy .vtk: meshio reads neither VTK_POLYHEDRON (type 42) cells nor POLYDATA -> skipped;
  * .vtu polyhedra with cell data of polyhedra of different sizes fail to load (meshio PR #1463,
    open) -> the <CellData> block is stripped before reading, the geometry is checked;
  * PLY: meshio's binary reader reads face properties column by column (the PLY layout is row by
    row), and its ASCII reader rejects per-face data with mixed polygon sizes -> skipped;
  * .obj is read as is.

If the `vtk` Python package is installed as well (`pip install vtk`, 9.x), the same files and the
legacy .vtk (polyhedra and POLYDATA) and PLY (binary and ASCII) files are also read with VTK's own
readers (those ParaView uses): numbers of points and cells, the names of the cell-data arrays,
and the volume of every polyhedron VTK returns, computed by vtkMassProperties on its faces, against
the `volume` cell data (relative 1e-12) and the box. (vtkCellSizeFilter is not used: it
tetrahedralises polyhedra and is off by up to ~9 % on Poisson cells, by its own documentation
"the accuracy may be diminished"; vtkMassProperties on the same VTK-read faces agrees to 1e-14.)
"""
import json
import re
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

import meshio
import numpy as np

BIN = sys.argv[1] if len(sys.argv) > 1 else "target/release/vorocosm"


def run(args, out):
    r = subprocess.run([BIN, "mesh", *args, "--out", str(out)], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"vorocosm failed: {r.stderr}")
    return json.loads(r.stdout)


def read_stripped_vtu(path):
    s = re.sub(r"<CellData.*?</CellData>", "", path.read_text(), flags=re.S)
    p = path.with_suffix(".nodata.vtu")
    p.write_text(s)
    return meshio.read(p)


def closed(faces):
    d = Counter()
    for f in faces:
        for k in range(len(f)):
            d[(int(f[k]), int(f[(k + 1) % len(f)]))] += 1
    return all(n == 1 and d[(b, a)] == 1 for (a, b), n in d.items())


def volume(points, faces):
    o = points[faces[0][0]]
    v = 0.0
    for f in faces:
        a = points[f[0]] - o
        for k in range(1, len(f) - 1):
            v += np.dot(a, np.cross(points[f[k]] - o, points[f[k + 1]] - o))
    return v / 6.0


def polyhedra(m):
    for block in m.cells:
        assert block.type.startswith("polyhedron"), block.type
        for cell in block.data:
            yield [np.asarray(f) for f in cell]


def main():
    failures = 0
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for name, args, box_volume in [
            ("poisson", ["--poisson", "500", "--seed", "3", "--box", "0,0,0,2,1,1"], 2.0),
            ("sc", ["--lattice", "sc", "--per-side", "4"], 1.0),
        ]:
            j = run([*args, "--format", "vtu"], d / f"{name}.vtu")
            m = read_stripped_vtu(d / f"{name}.vtu")
            cells = list(polyhedra(m))
            vols = [volume(m.points, c) for c in cells]
            ok = (
                len(m.points) == j["points"]
                and len(cells) == j["cells"]
                and sum(len(c) for c in cells) == j["faces"]
                and all(closed(c) for c in cells)
                and abs(sum(vols) - box_volume) < 1e-12 * box_volume
            )
            print(f"{name} vtu polyhedra: points {len(m.points)} cells {len(cells)} "
                  f"sum volumes {sum(vols)!r}: {'ok' if ok else 'FAIL'}")
            failures += not ok

            j = run([*args, "--format", "vtu", "--faces-only"], d / f"{name}_f.vtu")
            m = read_stripped_vtu(d / f"{name}_f.vtu")
            nf = sum(len(b.data) for b in m.cells)
            ok = len(m.points) == j["points"] and nf == j["faces"]
            print(f"{name} vtu faces: points {len(m.points)} faces {nf}: {'ok' if ok else 'FAIL'}")
            failures += not ok

            j = run([*args, "--format", "obj"], d / f"{name}.obj")
            m = meshio.read(d / f"{name}.obj")
            nf = sum(len(b.data) for b in m.cells)
            ok = len(m.points) == j["points"] and nf == j["faces"]
            print(f"{name} obj: points {len(m.points)} faces {nf}: {'ok' if ok else 'FAIL'}")
            failures += not ok
        failures += check_vtk(d)
    sys.exit(1 if failures else 0)


def check_vtk(d):
    try:
        import vtk
        from vtk.util.numpy_support import vtk_to_numpy
    except ImportError:
        print("vtk not installed: VTK reader checks skipped")
        return 0
    failures = 0
    args = ["--poisson", "300", "--seed", "7", "--box", "0,0,0,2,1,1"]
    files = {
        "p.vtk": ([], vtk.vtkUnstructuredGridReader),
        "p.vtu": ([], vtk.vtkXMLUnstructuredGridReader),
        "f.vtk": (["--faces-only"], vtk.vtkPolyDataReader),
        "f.vtu": (["--faces-only"], vtk.vtkXMLUnstructuredGridReader),
        "f.ply": (["--faces-only"], vtk.vtkPLYReader),
        "fa.ply": (["--faces-only", "--ascii"], vtk.vtkPLYReader),
        "p.obj": ([], vtk.vtkOBJReader),
    }
    for name, (extra, reader) in files.items():
        fmt = name.split(".")[1]
        j = run([*args, *extra, "--format", fmt], d / name)
        r = reader()
        r.SetFileName(str(d / name))
        r.Update()
        o = r.GetOutput()
        cd = o.GetCellData()
        arrays = {cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())}
        n_cells = o.GetNumberOfCells()
        expect_cells = j["cells"] if name.startswith("p.vt") else j["faces"]
        ok = o.GetNumberOfPoints() == j["points"] and n_cells == expect_cells
        if name.startswith("p.vt"):
            ok &= arrays >= {"seed_id", "volume", "surface_area", "n_faces"}
            ok &= all(o.GetCellType(i) == 42 for i in range(n_cells))
            vol = vtk_to_numpy(cd.GetArray("volume"))
            mp = []
            for i in range(n_cells):
                c = o.GetCell(i)
                pd = vtk.vtkPolyData()
                pd.SetPoints(o.GetPoints())
                polys = vtk.vtkCellArray()
                for k in range(c.GetNumberOfFaces()):
                    f = c.GetFace(k)
                    polys.InsertNextCell(f.GetNumberOfPoints())
                    for q in range(f.GetNumberOfPoints()):
                        polys.InsertCellPoint(f.GetPointId(q))
                pd.SetPolys(polys)
                tf = vtk.vtkTriangleFilter()
                tf.SetInputData(pd)
                tf.Update()
                m = vtk.vtkMassProperties()
                m.SetInputData(tf.GetOutput())
                m.Update()
                mp.append(m.GetVolume())
            mp = np.array(mp)
            rel = float(np.max(np.abs(mp - vol) / vol))
            ok &= rel < 1e-12 and abs(mp.sum() - 2.0) < 2e-12
            extra_msg = f" max rel volume diff {rel:.2e}, sum {mp.sum()!r}"
        elif fmt in ("vtk", "vtu"):
            ok &= arrays >= {"cell", "neighbor", "area"}
            extra_msg = ""
        else:
            extra_msg = ""
        print(f"VTK {name}: points {o.GetNumberOfPoints()} cells {n_cells} arrays {sorted(arrays)}"
              f"{extra_msg}: {'ok' if ok else 'FAIL'}")
        failures += not ok
    return failures


if __name__ == "__main__":
    main()
