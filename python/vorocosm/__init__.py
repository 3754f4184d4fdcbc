"""vorocosm: exact Voronoi cells for the large-scale structure of the universe, as numpy arrays.

The cells are computed by half-space clipping with exact predicates and a consistent symbolic
perturbation (topology exact for any finite input; positions, areas and volumes accurate to
O(eps * scale)), in parallel, with the GIL released. Every result is a set of owned numpy
arrays (faces and polygons in CSR form); ids are rows of the input array.

>>> import numpy as np, vorocosm as vc
>>> pts = vc.poisson(1000, seed=1)               # the CLI's --poisson 1000 --seed 1
>>> c = vc.cells(pts)                            # unit cube with walls
>>> round(float(c.volumes.sum()), 12)
1.0
>>> int(c.face_offsets[-1]) == int(c.n_faces.sum())
True

Functions: :func:`cells`, :func:`sections`, :func:`mesh` / :func:`write_mesh`, the seed
generators :func:`poisson` and :func:`lattice`, mock galaxy catalogs :func:`catalog`, the
correlation function :func:`xi` with :func:`pair_counts` and :func:`bin_edges`, the analytic
curves :func:`curve` and :func:`meijer_g`, the fits :func:`fit`, :func:`lf_nz` and
:func:`completeness`.

Errors are Python exceptions with the command line's messages: ``ValueError`` for bad input
(NaN, duplicate seeds, seeds outside the box, bad parameters), ``OSError`` for files,
``RuntimeError`` when a numerical procedure misses its accuracy (or for a bug).
Ctrl-C interrupts a computation within one chunk of cells and raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Iterable, Optional, Sequence, Tuple, Union

import numpy as np

from . import _vorocosm as _native

__version__: str = _native.__version__

#: The RNG seed of every random process when none is given (as the command line's).
DEFAULT_RNG_SEED: int = _native.DEFAULT_RNG_SEED

#: Wall ids of the face tables (negative neighbour ids) and their names.
WALLS: Dict[int, str] = {-1: "x0", -2: "x1", -3: "y0", -4: "y1", -5: "z0", -6: "z1"}

BoxLike = Union[None, float, Tuple[Any, Any], Sequence[Sequence[float]], np.ndarray]

__all__ = [
    "__version__",
    "DEFAULT_RNG_SEED",
    "WALLS",
    "Cells",
    "PlaneSections",
    "SphereSections",
    "Mesh",
    "cells",
    "sections",
    "mesh",
    "write_mesh",
    "poisson",
    "lattice",
    "ExactLattice",
    "curve",
    "curve_names",
    "meijer_g",
    "fit",
    "fit_models",
    "lf_nz",
    "completeness",
    "Catalog",
    "catalog",
    "bin_edges",
    "pair_counts",
    "Correlation",
    "xi",
]


# ---------------------------------------------------------------------------------------------
# Argument handling


def _box(box: BoxLike) -> Tuple[list, list]:
    """``(lo, hi)`` as two lists of 3 floats from ``None`` (unit cube), a side ``L`` (the cube
    ``[0, L]^3``), or a pair ``(lo, hi)`` of scalars or 3-vectors."""
    if box is None:
        return [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]
    if isinstance(box, (str, bytes)):
        raise ValueError(
            "box must be None (the unit cube), a side L (the cube [0, L]^3) or a pair (lo, hi)"
        )
    if isinstance(box, (int, float, np.number)) or (isinstance(box, np.ndarray) and box.ndim == 0):
        side = float(box)
        return [0.0, 0.0, 0.0], [side, side, side]
    try:
        lo, hi = box  # type: ignore[misc]
    except (TypeError, ValueError):
        raise ValueError(
            "box must be None (the unit cube), a side L (the cube [0, L]^3) or a pair (lo, hi)"
        ) from None

    def three(v: Any, what: str) -> list:
        a = np.asarray(v, dtype=np.float64)
        if a.ndim == 0:
            return [float(a)] * 3
        if a.shape != (3,):
            raise ValueError(f"box {what} must be a number or 3 numbers, got shape {a.shape}")
        return [float(x) for x in a]

    return three(lo, "lo"), three(hi, "hi")


def _points(points: Any) -> np.ndarray:
    """The points as an (N, 3) float64 C-contiguous array: the input itself when it already is
    one (no copy), else converted once."""
    a = np.ascontiguousarray(points, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"points must be an (N, 3) array, got shape {a.shape}")
    return a


class ExactLattice:
    """Seeds on the lattice ``kind`` (``"sc"``, ``"bcc"``, ``"fcc"``) with ``k`` cells per side of
    the box, to be tessellated *exactly*: pass it where :func:`cells`, :func:`sections`,
    :func:`mesh` and :func:`catalog` take ``points``. The cells are then computed in the
    lattice's integer frame and scaled to the box (the command line's ``--lattice KIND
    --per-side K``), so every cell is the exact cube, truncated octahedron or rhombic
    dodecahedron (with walls: its exact truncated pieces) at any ``k`` and side. Passing
    ``lattice(kind, k)``'s rounded coordinates instead tessellates those points as given: for
    ``k`` that is not a power of two they are not a lattice, and their cells have tiny extra faces.

    >>> import vorocosm as vc
    >>> c = vc.cells(vc.ExactLattice("fcc", 6), periodic=True)       # rhombic dodecahedra
    >>> sorted(set(c.n_faces.tolist())), bool(abs(c.volumes - 1 / 864).max() < 1e-16)
    ([12], True)
    >>> sorted(set(vc.cells(vc.lattice("fcc", 6), periodic=True).n_faces.tolist()))[-1] > 12
    True
    """

    __slots__ = ("kind", "k")

    def __init__(self, kind: str, k: int) -> None:
        kind = str(kind).lower()
        if kind not in ("sc", "bcc", "fcc"):
            raise ValueError(f"unknown lattice '{kind}' (expected sc, bcc or fcc)")
        self.kind = kind
        self.k = _count(k, "k", 1)

    def __repr__(self) -> str:
        return f"ExactLattice({self.kind!r}, {self.k})"

    def points(self, box: "BoxLike" = None, *, amplify: Optional[float] = None,
               amplify_of: str = "volume") -> np.ndarray:
        """The lattice's seed coordinates in ``box`` (rounded to float64; :func:`lattice`)."""
        return lattice(self.kind, self.k, box, amplify=amplify, amplify_of=amplify_of)


def _seeds(points: Any, box: "BoxLike", amplify: Optional[float], amplify_of: str):
    """``(points array, lattice argument of the native functions)``: an :class:`ExactLattice`
    gives its rounded points (for ids and counts) and ``(kind, k)``; anything else is points."""
    if isinstance(points, ExactLattice):
        pts = points.points(box, amplify=amplify, amplify_of=amplify_of)
        return pts, (points.kind, points.k)
    return _points(points), None


def _threads(threads: Optional[int]) -> Optional[int]:
    if threads is None:
        return None
    t = int(threads)
    if t != threads or t < 1:
        raise ValueError(f"threads must be a whole number >= 1, got {threads!r}")
    return t


def _amplify(amplify: Optional[float], amplify_of: str = "volume") -> Optional[Tuple[float, str]]:
    """The guard as the native ``(factor, reading)``; ``None`` without one."""
    if amplify is None:
        return None
    if amplify_of not in ("volume", "side"):
        raise ValueError(f"amplify_of must be 'volume' or 'side', got {amplify_of!r}")
    return float(amplify), str(amplify_of)


def _rows4(a: Any, what: str) -> np.ndarray:
    r = np.ascontiguousarray(a, dtype=np.float64)
    if r.ndim == 1 and r.shape == (4,):
        r = r.reshape(1, 4)
    if r.ndim != 2 or r.shape[1] != 4:
        raise ValueError(f"{what} must be a (k, 4) array, got shape {r.shape}")
    return r


def _count(v: Any, what: str, least: int) -> int:
    i = int(v)
    if i != v or i < least:
        raise ValueError(f"{what} must be a whole number >= {least}, got {v!r}")
    return i


class _Arrays:
    """A set of named numpy arrays (and a few scalars), readable as attributes or as a mapping."""

    _summary: Tuple[str, ...] = ()

    def __init__(self, d: Dict[str, Any]) -> None:
        self.__dict__.update(d)

    def keys(self) -> Iterable[str]:
        """Names of the arrays and scalars."""
        return list(self.__dict__)

    def __getitem__(self, k: str) -> Any:
        return self.__dict__[k]

    def __contains__(self, k: object) -> bool:
        return k in self.__dict__

    def to_dict(self) -> Dict[str, Any]:
        """The arrays and scalars as a plain dict (no copies)."""
        return dict(self.__dict__)

    @property
    def nbytes(self) -> int:
        """Bytes held by the numpy arrays of the result (not counting the input points)."""
        return sum(
            v.nbytes for k, v in self.__dict__.items() if isinstance(v, np.ndarray) and k != "points"
        )

    def __repr__(self) -> str:
        parts = [f"{k}={self.__dict__[k]!r}" for k in self._summary if k in self.__dict__]
        return f"{type(self).__name__}({', '.join(parts)})"


# ---------------------------------------------------------------------------------------------
# Cells


class Cells(_Arrays):
    """Voronoi cells as arrays (see :func:`cells`). ``m`` cells (the reported ones, in
    increasing id order), ``F`` faces in all.

    Per cell (length ``m``):
        ``ids`` (int64, rows of the input), ``volumes``, ``areas``, ``centroids`` (m, 3),
        ``n_faces``, ``n_vertices``, ``n_edges`` (int32; V - E + F = 2), ``touches_wall`` (bool).
    Face table, CSR (with ``faces=True``):
        faces of cell ``i`` are ``face_offsets[i]:face_offsets[i+1]`` (``face_offsets`` has
        m + 1 int64 entries); ``face_neighbors`` (int64: the neighbour's id, or a wall -1 ... -6
        for x0, x1, y0, y1, z0, z1 as in the command line's faces.csv), ``face_areas``,
        ``face_normals`` (F, 3; outward unit normals), ``face_n_vertices`` (int32), and in a
        periodic box ``face_shifts`` (F, 3; int32 image of the neighbour, in periods).
    Polygons, CSR (with ``polygons=True``):
        vertices of cell ``i`` are ``vertices[vertex_offsets[i]:vertex_offsets[i+1]]``; face
        ``f``'s loop, counter-clockwise seen from outside, is
        ``vertices[face_vertices[face_vertex_offsets[f]:face_vertex_offsets[f+1]]]``.
    Also ``points`` (the input array), ``n_seeds``, ``box``, ``periodic``, ``amplify``.
    """

    _summary = ("n_seeds", "box", "periodic", "amplify")

    def __len__(self) -> int:
        return len(self.ids)

    def __repr__(self) -> str:
        extra = f", faces={len(self.face_neighbors)}" if "face_neighbors" in self else ""
        return f"Cells(cells={len(self)}{extra}, " + super().__repr__()[len("Cells(") :]

    def _need_faces(self) -> None:
        if "face_offsets" not in self:
            raise ValueError("computed with faces=False: call cells(..., faces=True)")

    def faces_of(self, i: int) -> slice:
        """The rows of the face arrays of cell number ``i`` (index into ``ids``)."""
        self._need_faces()
        return slice(int(self.face_offsets[i]), int(self.face_offsets[i + 1]))

    def neighbors(self, i: int) -> np.ndarray:
        """Neighbour ids (walls < 0) of cell number ``i``."""
        rows = self.faces_of(i)
        return self.face_neighbors[rows]

    @property
    def face_cells(self) -> np.ndarray:
        """The id of the cell each face belongs to (int64, length F)."""
        self._need_faces()
        return np.repeat(self.ids, np.diff(self.face_offsets))

    def polygon(self, f: int) -> np.ndarray:
        """The vertex loop (k, 3) of face ``f`` (needs ``polygons=True``)."""
        if "face_vertex_offsets" not in self:
            raise ValueError("computed with polygons=False: call cells(..., polygons=True)")
        a, b = int(self.face_vertex_offsets[f]), int(self.face_vertex_offsets[f + 1])
        return self.vertices[self.face_vertices[a:b]]

    def cell_table(self) -> Dict[str, np.ndarray]:
        """The columns of the command line's cells table (id, x, y, z, volume, area, faces,
        vertices, edges), e.g. for ``pandas.DataFrame(c.cell_table())``."""
        p = self.points[self.ids]
        return {
            "id": self.ids,
            "x": p[:, 0],
            "y": p[:, 1],
            "z": p[:, 2],
            "volume": self.volumes,
            "area": self.areas,
            "faces": self.n_faces,
            "vertices": self.n_vertices,
            "edges": self.n_edges,
        }

    def face_table(self) -> Dict[str, np.ndarray]:
        """The columns of the command line's faces table (cell, neighbor, area, vertices, nx,
        ny, nz)."""
        self._need_faces()
        return {
            "cell": self.face_cells,
            "neighbor": self.face_neighbors,
            "area": self.face_areas,
            "vertices": self.face_n_vertices,
            "nx": self.face_normals[:, 0],
            "ny": self.face_normals[:, 1],
            "nz": self.face_normals[:, 2],
        }


def cells(
    points: Any,
    box: BoxLike = None,
    *,
    periodic: bool = False,
    amplify: Optional[float] = None,
    amplify_of: str = "volume",
    threads: Optional[int] = None,
    faces: bool = True,
    polygons: bool = False,
) -> Cells:
    """Exact Voronoi cells of ``points`` in ``box``.

    Parameters
    ----------
    points : array_like, shape (N, 3), or ExactLattice
        Seed coordinates; the id of a seed is its row. A float64 C-contiguous array is used
        without a copy, anything else is converted once. An :class:`ExactLattice` is
        tessellated in its exact integer frame (exact lattice cells at any ``k`` and side).
    box : None, float or (lo, hi)
        The analysis box: ``None`` is the unit cube (the command line's default), ``L`` the cube
        ``[0, L]^3``, ``(lo, hi)`` a box given by two corners (numbers or 3-vectors). With
        walls the box is closed (seeds may lie on it); a periodic box is ``[lo, hi)``.
    periodic : bool
        Fully periodic box instead of walls.
    amplify : float, optional
        The paper's guard: the seeds fill the box enlarged by the factor F = ``amplify`` about
        its centre and only the cells of seeds inside ``box`` are reported (walls only). See
        :func:`poisson` for seeds generated the command line's way.
    amplify_of : {"volume", "side"}
        What F multiplies (the command line's ``--amplify-of``): ``"volume"`` (the paper's
        reading, the default: sides x F^(1/3)) or ``"side"`` (sides x F, volume x F^3).
    threads : int, optional
        Worker threads (default: all cores, or ``RAYON_NUM_THREADS``). Results are identical
        for any count.
    faces : bool
        Compute the face table (neighbours, areas, normals, vertex counts).
    polygons : bool
        Also the cells' vertices and each face's vertex loop (implies ``faces``).

    Returns
    -------
    Cells
        The arrays described in :class:`Cells` (owned numpy arrays, built without copies).

    Raises
    ------
    ValueError
        NaN or infinite coordinates, duplicate seeds, seeds outside the box, fewer than two
        seeds, a degenerate box, an invalid parameter (the command line's messages).
    KeyboardInterrupt
        On Ctrl-C, within one chunk of cells.

    Examples
    --------
    >>> import numpy as np, vorocosm as vc
    >>> c = vc.cells(vc.lattice("bcc", 2), periodic=True)   # truncated octahedra
    >>> c.n_faces.tolist()
    [14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14]
    >>> bool(np.allclose(c.volumes, 1 / 16))
    True
    >>> c = vc.cells([[0.25, 0.5, 0.5], [0.75, 0.5, 0.5]])
    >>> c.volumes.tolist(), sorted(c.neighbors(0).tolist())   # walls x0, y0, y1, z0, z1; seed 1
    ([0.5, 0.5], [-6, -5, -4, -3, -1, 1])
    """
    pts, lat = _seeds(points, box, amplify, amplify_of)
    lo, hi = _box(box)
    d = _native._cells(
        pts, lo, hi, bool(periodic), _amplify(amplify, amplify_of), _threads(threads), bool(faces),
        bool(polygons), lattice=lat,
    )
    d["points"] = pts
    return Cells(d)


# ---------------------------------------------------------------------------------------------
# Sections


class PlaneSections(_Arrays):
    """Plane sections (see :func:`sections`): one row per polygon (plane ∩ cell), ``P`` rows,
    in increasing cell id, then plane order (the rows of the command line's sections.csv).

    ``plane`` (int32, row of ``planes``), ``cell`` (int64 id), ``area``, ``perimeter``,
    ``n_sides`` (int32), ``boundary`` (bool: cut by the box, a cell touching a wall, or in the
    amplify guard), in a periodic box ``shift`` (P, 3; the cell's image); with
    ``vertices=True`` the polygons in CSR: polygon ``i`` is
    ``vertices[vertex_offsets[i]:vertex_offsets[i+1]]``, counter-clockwise seen from the side
    the plane normal points to. ``planes`` (k, 4) holds the planes ``nx, ny, nz, d`` used
    (``n·x = d``; for ``triples`` the random ones).
    """

    _summary = ("box", "periodic", "amplify")

    def __len__(self) -> int:
        return len(self.cell)

    def __repr__(self) -> str:
        return (
            f"PlaneSections(planes={len(self.planes)}, polygons={len(self)}, "
            + super().__repr__()[len("PlaneSections(") :]
        )

    def polygon(self, i: int) -> np.ndarray:
        """The vertices (k, 3) of polygon ``i`` (needs ``vertices=True``)."""
        return self.vertices[int(self.vertex_offsets[i]) : int(self.vertex_offsets[i + 1])]


class SphereSections(_Arrays):
    """Sphere sections (see :func:`sections`): one row per region (sphere ∩ cell), ``R`` rows,
    in increasing cell id.

    ``sphere`` (int32, row of ``spheres``), ``cell`` (int64 id), ``solid_angle`` (sr, about the
    sphere's centre), ``area`` (R^2 Ω), ``n_arcs`` (int32), in a periodic box ``shift``. With
    ``arcs=True`` the boundary arcs in CSR: region ``i``'s arcs are rows
    ``arc_offsets[i]:arc_offsets[i+1]`` of ``arc_loop`` (loop number within the region),
    ``arc_face`` (generator id of the face plane: a seed, or a wall < 0), ``arc_center`` (A, 3),
    ``arc_radius``, ``arc_axis`` (A, 3; outward normal of the face plane), ``arc_e1``,
    ``arc_e2`` (A, 3; points are ``center + radius (cos θ e1 + sin θ e2)``), ``arc_theta0``,
    ``arc_span`` (the arc runs with decreasing θ from θ0 to θ0 - span).
    """

    _summary = ("box", "periodic", "amplify")

    def __len__(self) -> int:
        return len(self.cell)

    def __repr__(self) -> str:
        return (
            f"SphereSections(spheres={len(self.spheres)}, regions={len(self)}, "
            + super().__repr__()[len("SphereSections(") :]
        )


def sections(
    points: Any,
    box: BoxLike = None,
    *,
    planes: Any = None,
    triples: Optional[int] = None,
    spheres: Any = None,
    plane_seed: int = DEFAULT_RNG_SEED,
    periodic: bool = False,
    amplify: Optional[float] = None,
    amplify_of: str = "volume",
    threads: Optional[int] = None,
    vertices: bool = True,
    arcs: bool = False,
) -> Union[PlaneSections, SphereSections]:
    """Exact sections of the Voronoi cells of ``points`` by planes or spheres.

    Give exactly one of ``planes``, ``triples`` and ``spheres``.

    Parameters
    ----------
    points, box, periodic, amplify, amplify_of, threads
        As in :func:`cells`.
    planes : array_like, shape (k, 4)
        Planes ``nx, ny, nz, d`` (``n·x = d``; the normal need not be a unit vector).
    triples : int
        The paper's protocol: ``triples`` random triples of mutually perpendicular planes (a
        uniformly random rotation each) through uniform random points of the box, from the RNG
        seed ``plane_seed`` (the command line's ``--triples K --plane-seed S``).
    spheres : array_like, shape (k, 4)
        Spheres ``cx, cy, cz, R``: V_s(2,3), with solid angles by Gauss–Bonnet.
    vertices : bool
        Plane sections: also return the polygon vertices (CSR).
    arcs : bool
        Sphere sections: also return the boundary arcs (CSR).

    Returns
    -------
    PlaneSections or SphereSections

    Examples
    --------
    >>> import numpy as np, vorocosm as vc
    >>> pts = vc.poisson(500, seed=3)
    >>> s = vc.sections(pts, planes=[[0, 0, 1, 0.5]])
    >>> round(float(s.area.sum()), 12)                    # the polygons tile the square
    1.0
    >>> int(s.n_sides.sum()) == len(s.vertices)
    True
    >>> sph = vc.sections(pts, spheres=[[0.5, 0.5, 0.5, 0.2]])
    >>> round(float(sph.solid_angle.sum() / (4 * np.pi)), 10)
    1.0
    """
    pts, lat = _seeds(points, box, amplify, amplify_of)
    lo, hi = _box(box)
    given = [planes is not None, triples is not None, spheres is not None]
    if sum(given) != 1:
        raise ValueError("give exactly one of planes, triples and spheres")
    common = (pts, lo, hi, bool(periodic), _amplify(amplify, amplify_of), _threads(threads))
    if spheres is not None:
        rows = _rows4(spheres, "spheres")
        d = _native._sphere_sections(*common, rows, bool(arcs), lattice=lat)
        d["spheres"] = rows
        return SphereSections(d)
    rows4 = None if planes is None else _rows4(planes, "planes")
    k = None if triples is None else _count(triples, "triples", 1)
    d = _native._plane_sections(*common, rows4, k, int(plane_seed), bool(vertices), lattice=lat)
    return PlaneSections(d)


# ---------------------------------------------------------------------------------------------
# Meshes

#: VTK cell type of a polyhedron (``vtkPolyhedron``).
VTK_POLYHEDRON = 42


class Mesh(_Arrays):
    """The welded face mesh of selected cells (see :func:`mesh`): ``P`` points, ``F`` faces,
    ``C`` cells; vertices are welded combinatorially (by their generators, never by rounding),
    so the mesh is watertight.

    ``points`` (P, 3); faces in CSR: face ``f`` is
    ``face_connectivity[face_offsets[f]:face_offsets[f+1]]`` (int64 point indices, VTK's
    ``vtkCellArray`` offsets/connectivity), counter-clockwise seen from outside
    ``face_cells[f]``; ``face_neighbors`` (the other side: a seed id or a wall -1 ... -6),
    ``face_areas``; cells: ``cell_ids``, ``cell_volumes``, ``cell_areas``, ``cell_n_faces``,
    and the faces written from cell ``c`` are ``cell_face_offsets[c]:cell_face_offsets[c+1]``.
    With ``faces_only`` each face appears once (from the lower id, its normal pointing into
    ``face_neighbors``); otherwise every cell with all its faces (a closed polyhedron).

    :meth:`polydata_faces` and :meth:`polyhedra` give the arrays ``pyvista.PolyData`` and
    ``pyvista.UnstructuredGrid`` take; :meth:`to_pyvista` builds the object;
    :meth:`write` writes VTK (legacy, VTU, VTP), PLY or OBJ.
    """

    _summary = ("faces_only", "box", "periodic", "amplify")

    def __len__(self) -> int:
        return len(self.cell_ids)

    def __repr__(self) -> str:
        return (
            f"Mesh(cells={len(self)}, points={len(self.points)}, faces={len(self.face_cells)}, "
            + super().__repr__()[len("Mesh(") :]
        )

    def polydata_faces(self) -> np.ndarray:
        """The faces as VTK's padded cell array ``[n0, i..., n1, i..., ...]`` (int64), as
        ``pyvista.PolyData(mesh.points, mesh.polydata_faces())`` takes."""
        sizes = np.diff(self.face_offsets)
        return np.insert(self.face_connectivity, self.face_offsets[:-1], sizes)

    def polyhedra(self) -> Tuple[np.ndarray, np.ndarray]:
        """``(cells, celltypes)`` for ``pyvista.UnstructuredGrid(cells, celltypes, points)``: one
        ``VTK_POLYHEDRON`` per cell, each as the face stream
        ``[length, n_faces, n_pts(f0), ids..., n_pts(f1), ids...]`` (polyhedra mode only)."""
        if self.faces_only:
            raise ValueError("a faces_only mesh has no polyhedra: use polydata_faces()")
        padded = self.polydata_faces()
        # Start of each cell's faces in the padded array: face offset + one count per face.
        first = self.cell_face_offsets[:-1]
        starts = self.face_offsets[first] + first
        ends = np.append(starts[1:], len(padded))
        n_faces = np.diff(self.cell_face_offsets)
        length = ends - starts + 1
        pos = np.repeat(starts, 2)
        vals = np.column_stack([length, n_faces]).ravel()
        cells = np.insert(padded, pos, vals)
        return cells, np.full(len(self), VTK_POLYHEDRON, dtype=np.uint8)

    def to_pyvista(self) -> Any:
        """A ``pyvista.PolyData`` (faces_only) or ``pyvista.UnstructuredGrid`` (polyhedra) with
        the cell and face data (``cell_id``, ``volume``, ``area``, ``neighbor``) attached."""
        import pyvista as pv  # optional dependency

        if self.faces_only:
            m = pv.PolyData(self.points, self.polydata_faces())
            m.cell_data["cell_id"] = self.face_cells
            m.cell_data["neighbor"] = self.face_neighbors
            m.cell_data["area"] = self.face_areas
            return m
        cells, types = self.polyhedra()
        g = pv.UnstructuredGrid(cells, types, self.points)
        g.cell_data["cell_id"] = self.cell_ids
        g.cell_data["volume"] = self.cell_volumes
        g.cell_data["area"] = self.cell_areas
        return g

    def write(self, path: Union[str, os.PathLike], format: Optional[str] = None) -> None:
        """Writes the mesh with the library's writers (atomically: the file appears complete
        or not at all; the VTK XML formats carry the version, command line and domain as
        FieldData).

        ``format``: ``vtk`` (legacy ASCII), ``vtu`` (binary), ``vtu-ascii``, ``vtu-zlib``,
        ``vtp`` (PolyData of the faces), ``vtp-ascii``, ``vtp-zlib``, ``ply`` (binary),
        ``ply-ascii``, ``obj``; by default chosen from the extension (.vtk, .vtu, .vtp, .ply,
        .obj). Raises ``OSError`` when the file cannot be written.
        """
        lo, hi = self.box
        _native._write_mesh(
            os.fspath(path),
            format,
            np.ascontiguousarray(self.points, dtype=np.float64),
            np.ascontiguousarray(self.face_offsets, dtype=np.int64),
            np.ascontiguousarray(self.face_connectivity, dtype=np.int64),
            np.ascontiguousarray(self.face_cells, dtype=np.int64),
            np.ascontiguousarray(self.face_neighbors, dtype=np.int64),
            np.ascontiguousarray(self.face_areas, dtype=np.float64),
            np.ascontiguousarray(self.cell_ids, dtype=np.int64),
            np.ascontiguousarray(self.cell_volumes, dtype=np.float64),
            np.ascontiguousarray(self.cell_areas, dtype=np.float64),
            np.ascontiguousarray(self.cell_n_faces, dtype=np.int32),
            np.ascontiguousarray(self.cell_face_offsets, dtype=np.int64),
            bool(self.faces_only),
            list(lo),
            list(hi),
            bool(self.periodic),
            _amplify(self.amplify, self.__dict__.get("amplify_of") or "volume"),
        )


def _selection(select: Any) -> Tuple[str, list, Optional[np.ndarray]]:
    if select is None:
        return "all", [], None
    if isinstance(select, tuple) and select and isinstance(select[0], str):
        kind, *args = select
        kind = kind.lower()
        flat = [float(x) for a in args for x in np.atleast_1d(np.asarray(a, dtype=np.float64))]
        if kind == "box":
            if len(flat) != 6:
                raise ValueError("select=('box', lo, hi) needs two 3-vectors")
            for k in range(3):
                if flat[k] > flat[k + 3]:
                    raise ValueError(
                        f"select box: lower corner exceeds upper corner on axis {k}"
                    )
        elif kind in ("sphere", "plane"):
            if len(flat) != 4:
                raise ValueError(f"select=('{kind}', vector, number) needs 3 + 1 numbers")
        else:
            raise ValueError(f"select '{kind}': expected 'box', 'sphere', 'plane' or an id array")
        return kind, flat, None
    ids = np.asarray(select)
    if ids.dtype.kind not in "iu" or ids.ndim != 1:
        raise ValueError(
            "select must be None, ('box', lo, hi), ('sphere', center, radius), "
            "('plane', normal, offset) or a 1-D array of seed ids"
        )
    return "ids", [], np.ascontiguousarray(ids, dtype=np.int64)


def mesh(
    points: Any,
    box: BoxLike = None,
    *,
    select: Any = None,
    faces_only: bool = False,
    periodic: bool = False,
    amplify: Optional[float] = None,
    amplify_of: str = "volume",
    threads: Optional[int] = None,
) -> Mesh:
    """The exact, welded face mesh of the Voronoi cells of ``points`` (for ParaView, pyvista,
    VTK; the command line's ``vorocosm mesh``).

    Parameters
    ----------
    points, box, periodic, amplify, amplify_of, threads
        As in :func:`cells`.
    select : optional
        Which cells: ``None`` (all), ``("box", lo, hi)`` (seeds in the closed box),
        ``("sphere", center, radius)`` (seeds in the ball), ``("plane", normal, offset)`` (the
        cells cut by ``normal·x = offset``, decided exactly), or an array of seed ids.
    faces_only : bool
        Each face once with both cell ids, instead of one closed polyhedron per cell.

    Returns
    -------
    Mesh

    Examples
    --------
    >>> import vorocosm as vc
    >>> m = vc.mesh(vc.lattice("sc", 2), faces_only=True)
    >>> len(m.points), len(m.face_cells)               # (K+1)^3 welded corners; 12 + 24 squares
    (27, 36)
    >>> m.polydata_faces()[:5].tolist()
    [4, 0, 1, 2, 3]
    """
    pts, lat = _seeds(points, box, amplify, amplify_of)
    lo, hi = _box(box)
    kind, vals, ids = _selection(select)
    d = _native._mesh(
        pts, lo, hi, bool(periodic), _amplify(amplify, amplify_of), _threads(threads), kind, vals, ids,
        bool(faces_only), lattice=lat,
    )
    return Mesh(d)


def write_mesh(path: Union[str, os.PathLike], mesh: Mesh, format: Optional[str] = None) -> None:
    """Writes ``mesh`` to ``path`` (see :meth:`Mesh.write`)."""
    mesh.write(path, format)


# ---------------------------------------------------------------------------------------------
# Seeds


def poisson(
    n: int,
    box: BoxLike = None,
    *,
    seed: int = DEFAULT_RNG_SEED,
    amplify: Optional[float] = None,
    amplify_of: str = "volume",
) -> np.ndarray:
    """``n`` uniform random points in the box (the amplified box with ``amplify``), exactly
    those of the command line's ``--poisson N --seed S`` (PCG64 stream of ``seed``).

    >>> import vorocosm as vc
    >>> p = vc.poisson(4, seed=7)
    >>> p.shape, bool((p >= 0).all() and (p < 1).all())
    ((4, 3), True)
    """
    lo, hi = _box(box)
    return _native._poisson(_count(n, "n", 0), lo, hi, False, _amplify(amplify, amplify_of), int(seed))


def lattice(
    kind: str,
    k: int,
    box: BoxLike = None,
    *,
    amplify: Optional[float] = None,
    amplify_of: str = "volume",
) -> np.ndarray:
    """A lattice with ``k`` cells per side (spacing side / k): ``"sc"`` (k^3 points), ``"bcc"``
    (2 k^3), ``"fcc"`` (4 k^3), no point on a wall (the command line's ``--lattice KIND
    --per-side K``).

    >>> import vorocosm as vc
    >>> vc.lattice("sc", 2)[:2].tolist()
    [[0.25, 0.25, 0.25], [0.25, 0.25, 0.75]]
    """
    lo, hi = _box(box)
    return _native._lattice(str(kind), _count(k, "k", 1), lo, hi, False, _amplify(amplify, amplify_of))


# ---------------------------------------------------------------------------------------------
# Analytic curves, fits, luminosity functions


def curve_names() -> list:
    """The names accepted by :func:`curve` (``kiang-pdf``, ``fn-sf``, ``pvt-section-area-df``,
    ...)."""
    return list(_native._curve_names())


def curve(name: str, x: Any, *, ln: bool = False, **params: float) -> Any:
    """The paper's analytic curve ``name`` at ``x`` (the command line's ``vorocosm curve``).

    Parameters
    ----------
    name : str
        See :func:`curve_names`; e.g. ``kiang-pdf`` (parameter ``c``, or ``d`` = c/2),
        ``gengamma-pdf`` (a, b, c), ``fn-pdf`` (d), ``exp-pdf`` (b), ``kiang-radius-pdf``
        (c, rho), ``pvt-section-area-pdf``, ``pvt-section-radius-df`` (b), and their ``-sf``.
    x : array_like
        Points (x >= 0); the result has the shape of ``x``.
    ln : bool
        Also return ``ln`` of the values (finite where the value underflows, e.g. far tails).
    **params : float
        The curve's parameters.

    >>> import vorocosm as vc
    >>> float(vc.curve("exp-pdf", 0.0, b=2.0))
    0.5
    >>> vc.curve("kiang-sf", [0.0, 1.0], c=5).round(6).tolist()
    [1.0, 0.440493]
    """
    xa = np.asarray(x, dtype=np.float64)
    p = {str(k): float(v) for k, v in params.items()}
    vals, lns = _native._curve(str(name), np.ascontiguousarray(xa.ravel()), p, bool(ln))
    vals = vals.reshape(xa.shape)
    if ln:
        return vals, lns.reshape(xa.shape)
    return vals


def meijer_g(m: int, n: int, a: Sequence[float], b: Sequence[float], z: Any) -> Any:
    """Meijer's G function G^{m,n}_{p,q}(a_1..a_p; b_1..b_q | z) for z >= 0 (DLMF 16.17;
    mpmath's ``meijerg([[a_1..a_n], [a_n+1..a_p]], [[b_1..b_m], [b_m+1..b_q]], z)``), by
    Mellin–Barnes integration; the result has the shape of ``z``.

    >>> import math, vorocosm as vc
    >>> abs(float(vc.meijer_g(1, 0, [], [0.0], 2.0)) - math.exp(-2.0)) < 1e-12
    True
    """
    za = np.asarray(z, dtype=np.float64)
    out = _native._meijer_g(
        _count(m, "m", 0), _count(n, "n", 0), [float(v) for v in a], [float(v) for v in b],
        np.ascontiguousarray(za.ravel()),
    )
    return out.reshape(za.shape)


def fit_models() -> list:
    """The model names of :func:`fit`."""
    return list(_native._fit_models())


def fit(
    x: Any,
    models: Union[str, Sequence[str]] = ("kiang", "fn", "exp"),
    *,
    method: str = "ml",
    bins: int = 30,
    normalize: Optional[str] = None,
) -> Dict[str, Any]:
    """Fits the paper's one-parameter models to the sample ``x`` (the command line's
    ``vorocosm fit``).

    Parameters
    ----------
    x : array_like
        The sample (values >= 0), e.g. cell volumes.
    models : str or sequence of str
        ``kiang`` (gamma with shape c: H(x; c)), ``kiang-d`` (c = 2d), ``fn`` (Ferenc–Neda),
        ``exp``, ``pvt-radius``, ``npvt-radius``, ``pvt-area``; a comma-separated string works.
    method : str
        ``ml`` (maximum likelihood), ``lsq`` (least squares on the histogram) or ``chi2``
        (minimum of the paper's χ²).
    bins : int
        Histogram bins of χ².
    normalize : None or "mean"
        Divide the sample by its mean first (the paper's x = V / <V>).

    Returns
    -------
    dict
        ``n``, ``mean`` (before normalising), ``normalize``, ``bins``, ``method`` and
        ``models``: for each model name a dict with ``parameters``, ``chi2``, ``bins``,
        ``d_max``, ``ks_p_value``, ``ln_likelihood``, ``n``, ``method``.

    >>> import vorocosm as vc
    >>> v = vc.cells(vc.poisson(2000, seed=5)).volumes
    >>> r = vc.fit(v, "kiang", normalize="mean")
    >>> 4.5 < r["models"]["kiang"]["parameters"]["c"] < 7
    True
    """
    names = [m.strip() for m in models.split(",")] if isinstance(models, str) else list(models)
    names = [m for m in names if m]
    xa = np.ascontiguousarray(np.asarray(x, dtype=np.float64).ravel())
    return _native._fit(xa, names, str(method), _count(bins, "bins", 1), normalize)


def lf_nz(
    lf: str,
    mag_min: float,
    mag_max: float,
    *,
    h: float = 1.0,
    msun: float = 5.33,
    mstar: Optional[float] = None,
    alpha: Optional[float] = None,
    phistar: Optional[float] = None,
    c: Optional[float] = None,
    a: Optional[float] = None,
    k: Optional[float] = None,
    psistar: Optional[float] = None,
    zmax: float = 0.3,
    points: int = 300,
) -> Dict[str, Any]:
    """N(z) of a luminosity function between two apparent magnitudes, and its photometric
    maximum (the command line's ``vorocosm lf nz``).

    ``lf``: ``schechter`` (2dFGRS defaults M* = -19.79, α = -1.19, Φ* = 1.59e-2), ``ml``
    (mass–luminosity: M* = -19, a = 1.3, c = 0.1, Ψ* = 0.4) or ``gengamma`` (M*, c, k, Ψ*);
    the keyword arguments override the preset (magnitudes are M - 5 log10 h, densities in
    h^3 Mpc^-3). Returns a dict with the grid ``z`` and ``n`` (galaxies per steradian per unit
    z), ``z_pos_max_numeric``, ``z_pos_max_analytic`` (and at both fluxes), ``n_max``, the
    fluxes (L_sun / Mpc^2) and the ``lf`` used.

    >>> import vorocosm as vc
    >>> r = vc.lf_nz("schechter", 15.27, 15.65)
    >>> 0.0 < r["z_pos_max_numeric"] < 0.3 and len(r["z"]) == 300
    True
    """
    return _native._lf_nz(
        str(lf), float(mag_min), float(mag_max), float(h), float(msun),
        *[None if v is None else float(v) for v in (mstar, alpha, phistar, c, a, k, psistar)],
        float(zmax), _count(points, "points", 1),
    )


def completeness(
    mag_limit: float,
    *,
    m_min: float = -22.0,
    m_max: float = -16.0,
    h: float = 1.0,
    q0: Optional[float] = None,
    zmax: float = 0.3,
    points: int = 300,
) -> Dict[str, Any]:
    """The Malmquist completeness ε(z) (percent) of a catalog limited at apparent magnitude
    ``mag_limit`` for absolute magnitudes in [m_min, m_max] (M - 5 log10 h; the command line's
    ``vorocosm lf completeness``); ``q0`` uses Mattig's Λ = 0 distance instead of cz/H0.
    Returns ``z``, ``epsilon``, ``z_complete`` and ``z_empty``.

    >>> import vorocosm as vc
    >>> r = vc.completeness(19.61)
    >>> round(r["z_complete"], 4)
    0.0442
    """
    return _native._completeness(
        float(mag_limit), float(m_min), float(m_max), float(h),
        None if q0 is None else float(q0), float(zmax), _count(points, "points", 1),
    )


# ---------------------------------------------------------------------------------------------
# Mock catalogs


class Catalog(_Arrays):
    """A mock galaxy catalog (see :func:`catalog`): ``n`` galaxies in seed-id order of their
    owner cells.

    Per galaxy (length ``n``):
        ``positions`` (n, 3; box unit, wrapped into a periodic box), ``ra``, ``dec`` (degrees,
        ICRS: box axes = equatorial, +x at ra = dec = 0, +z the north pole), ``distance``
        (comoving, from the observer), ``redshift``, ``l``, ``b`` (galactic, degrees),
        ``mag``, ``abs_mag`` (apparent and M - 5 log10 h; NaN without ``lf``), ``cell`` (the
        owner cell's seed id), ``generators`` (n, 4; faces: owner and neighbour (< 0: a wall);
        edges/vertices: the smallest ids of the cells meeting there, unused slots
        -2^63), ``n_generators``, ``measure`` (face area, edge length, 0 for vertices),
        ``offset`` (thick sampling), ``key`` (uint64 stream key of the element), ``index``
        (galaxy within its element).
    Also ``stats`` (cells, elements, total_measure, galaxies_sampled, in_footprint, kept,
    solid_angle_sr, r_min, r_max), ``survey``, ``structure``, ``observer``, ``cosmology``,
    ``sample_seed``, ``box``, ``periodic``, ``amplify``.
    """

    _summary = ("survey", "structure", "sample_seed", "box", "periodic")

    def __len__(self) -> int:
        return len(self.ra)

    def __repr__(self) -> str:
        return f"Catalog(galaxies={len(self)}, " + super().__repr__()[len("Catalog(") :]

    def table(self) -> Dict[str, np.ndarray]:
        """Flat columns (x, y, z, ra, dec, distance, redshift, l, b, mag, abs_mag, cell, …),
        e.g. for ``pandas.DataFrame(cat.table())`` or ``astropy.table.Table(cat.table())``."""
        t: Dict[str, np.ndarray] = {
            "x": self.positions[:, 0],
            "y": self.positions[:, 1],
            "z": self.positions[:, 2],
        }
        for k in ("ra", "dec", "distance", "redshift", "l", "b", "mag", "abs_mag", "cell",
                  "n_generators", "measure", "offset", "key", "index"):
            t[k] = self.__dict__[k]
        return t


def catalog(
    points: Any,
    box: BoxLike = None,
    *,
    on: str = "faces",
    density: Optional[float] = None,
    galaxies: Optional[int] = None,
    thick: float = 0.0,
    walls: bool = False,
    seed: Optional[int] = None,
    survey: str = "box",
    observer: Optional[Sequence[float]] = None,
    zmax: Optional[float] = None,
    zoa: float = 10.0,
    lf: Optional[str] = None,
    mag_min: Optional[float] = None,
    mag_max: Optional[float] = None,
    abs_min: float = -24.0,
    abs_max: float = -14.0,
    select: str = "physical",
    target: Optional[int] = None,
    lat_bands: Optional[float] = None,
    radio: Optional[float] = None,
    cosmology: str = "euclid",
    footprint: Union[None, str, os.PathLike] = None,
    periodic: bool = False,
    amplify: Optional[float] = None,
    amplify_of: str = "volume",
    threads: Optional[int] = None,
) -> Catalog:
    """A mock galaxy catalog on the exact Voronoi structure of ``points`` (the command line's
    ``vorocosm catalog``).

    Galaxies are drawn uniformly on the faces (by area), edges (by length) or vertices,
    each element once, optionally displaced by a Gaussian of width ``thick`` (the paper's
    thick walls); then seen from ``observer`` through a survey footprint and, with ``lf``, a
    photometric selection.

    Parameters
    ----------
    points, box, periodic, amplify, amplify_of, threads
        As in :func:`cells`.
    on : {"faces", "edges", "vertices"}
        The structure that carries the galaxies.
    density, galaxies : float, int
        Exactly one: the mean number per unit area / length / per vertex (Poisson per
        element), or the exact total (multinomial over the elements by measure).
    thick : float
        Standard deviation of the Gaussian offset from the structure (0: thin).
    walls : bool
        Also sample the faces (edges, vertices) on the box walls.
    seed : int, optional
        The sampling seed (the command line's ``--sample-seed``). ``None`` uses the command
        line's default, derived from ``DEFAULT_RNG_SEED``. The same seed gives the same
        catalog, bit for bit, for any thread count.
    survey : {"box", "2dfgrs", "cfa2", "rc3", "sdss"}
        The footprint (``"sdss"`` reads the DR7 catalog at ``footprint``).
    observer : 3 floats, optional
        Default: the centre of the analysis box.
    zmax, zoa, lf, mag_min, mag_max, abs_min, abs_max, select, target, lat_bands, radio
        The command line's ``--zmax``, ``--zoa`` (Zone of Avoidance, degrees), ``--lf``
        (schechter, ml, gengamma), ``--mag-min/--mag-max`` (apparent band), ``--abs-min/
        --abs-max`` (absolute range drawn), ``--select`` (physical or paper), ``--target``,
        ``--lat-bands``, ``--radio`` (p_rs).
    cosmology : str
        ``"euclid"`` (D = cz/H0, Mpc/h) or ``"flat:h=..,om=.."`` (the command line's
        ``--cosmology``).

    Returns
    -------
    Catalog

    Examples
    --------
    >>> import vorocosm as vc
    >>> pts = vc.poisson(200, 100.0, seed=3)
    >>> a = vc.catalog(pts, 100.0, galaxies=5000, seed=7)
    >>> b = vc.catalog(pts, 100.0, galaxies=5000, seed=7, threads=1)
    >>> len(a), bool((a.positions == b.positions).all())
    (5000, True)
    """
    pts, lat = _seeds(points, box, amplify, amplify_of)
    lo, hi = _box(box)
    if seed is None:
        sample_seed = _native._default_sample_seed(DEFAULT_RNG_SEED)
    else:
        sample_seed = int(seed)
    obs = None
    if observer is not None:
        o = np.asarray(observer, dtype=np.float64)
        if o.shape != (3,):
            raise ValueError(f"observer must be 3 numbers, got shape {o.shape}")
        obs = [float(v) for v in o]
    f = lambda v: None if v is None else float(v)  # noqa: E731
    d = _native._catalog(
        pts, lo, hi, bool(periodic), _amplify(amplify, amplify_of), _threads(threads),
        str(on), f(density), None if galaxies is None else _count(galaxies, "galaxies", 0),
        float(thick), bool(walls), str(survey), obs, f(zmax), float(zoa),
        None if lf is None else str(lf), f(mag_min), f(mag_max), float(abs_min),
        float(abs_max), str(select), None if target is None else _count(target, "target", 1),
        f(lat_bands), f(radio), str(cosmology),
        None if footprint is None else os.fspath(footprint), sample_seed, lattice=lat,
    )
    return Catalog(d)


# ---------------------------------------------------------------------------------------------
# Correlation functions


def bin_edges(rmin: float, rmax: float, nbins: int, *, log: bool = False) -> np.ndarray:
    """Separation bin edges (``nbins + 1``), linear or logarithmic: the command line's
    ``--rmin --rmax --nbins [--log]`` bits.

    >>> import vorocosm as vc
    >>> vc.bin_edges(1.0, 100.0, 2, log=True).tolist()
    [1.0, 10.0, 100.0]
    """
    return _native._bin_edges(float(rmin), float(rmax), _count(nbins, "nbins", 1), bool(log))


def _edges(bins: Any) -> list:
    e = np.asarray(bins, dtype=np.float64)
    if e.ndim != 1:
        raise ValueError(
            f"bins must be a 1-D array of edges (see bin_edges), got shape {e.shape}"
        )
    return [float(v) for v in e]


def _weights(w: Any, n: int, what: str) -> Optional[np.ndarray]:
    if w is None:
        return None
    a = np.ascontiguousarray(w, dtype=np.float64)
    if a.shape != (n,):
        raise ValueError(f"{what} must have shape ({n},), got {a.shape}")
    return a


def _corr_box(box: BoxLike, periodic: bool) -> Optional[Tuple[list, list]]:
    if box is None:
        if periodic:
            raise ValueError("periodic=True needs the box: box=L or box=(lo, hi)")
        return None
    return _box(box)


def pair_counts(
    points: Any,
    bins: Any,
    points2: Any = None,
    *,
    weights: Any = None,
    weights2: Any = None,
    box: BoxLike = None,
    periodic: bool = False,
    ravg: bool = True,
    threads: Optional[int] = None,
) -> Dict[str, np.ndarray]:
    """Exact pair counts in separation bins, Corrfunc's conventions (``Corrfunc.theory.DD``):
    ordered pairs (an auto-count counts every pair twice), bins ``[rmin, rmax)`` compared on
    r², ``ravg`` the mean separation, ``weightavg`` the mean w_i w_j.

    Parameters
    ----------
    points, points2 : array_like (N, 3)
        One catalogue (auto-count DD) or two (cross-count D1D2).
    bins : array_like
        The bin edges (see :func:`bin_edges`).
    weights, weights2 : array_like, optional
        Per-point weights (≥ 0).
    box, periodic
        A periodic box (``box=L`` or ``(lo, hi)``, ``periodic=True``) uses the minimum image
        (r_max ≤ L/2); otherwise distances are Euclidean.
    ravg : bool
        Accumulate the mean separation (one square root per candidate pair).

    Returns
    -------
    dict
        ``rmin``, ``rmax``, ``ravg``, ``npairs`` (uint64), ``weightavg``, ``weighted_npairs``
        (the weighted ordered counts, Σ w_i w_j), ``weighted`` (bool), ``autocorr``.

    Examples
    --------
    >>> import numpy as np, vorocosm as vc
    >>> p = np.array([[0.0, 0, 0], [1, 0, 0], [0, 2, 0]])
    >>> vc.pair_counts(p, [0.5, 1.5, 2.5])["npairs"].tolist()   # |01| = 1; |02| = 2, |12| = 2.24
    [2, 4]
    """
    p1 = _points(points)
    p2 = None if points2 is None else _points(points2)
    return _native._pair_counts(
        p1, p2, _edges(bins), _weights(weights, len(p1), "weights"),
        None if p2 is None else _weights(weights2, len(p2), "weights2"),
        _corr_box(box, periodic), bool(periodic), bool(ravg), _threads(threads),
    )


class Correlation(_Arrays):
    """A two-point correlation function (see :func:`xi`). Per bin: ``rmin``, ``rmax``,
    ``ravg``, ``npairs`` (DD ordered pairs), ``weightavg``, ``r`` (ravg where DD has pairs,
    else the bin centre), ``xi``, ``sigma_xi`` (jackknife or Poisson), ``DD``, ``DR`` (with
    Landy–Szalay), ``RR`` (weighted ordered counts; without randoms the analytic expectation
    N(N-1) V_shell / V). Also ``covariance`` (jackknife), ``estimator``, ``error_kind``,
    ``jackknife``, ``n_data``, ``n_randoms``, ``fit`` (r0, r0_err, gamma, gamma_err, chi2, …
    or None) and ``seconds`` (DD, DR, RR)."""

    _summary = ("estimator", "n_data", "n_randoms", "error_kind")

    def table(self) -> Dict[str, np.ndarray]:
        """The columns of the command line's ``corr --out`` table."""
        cols = ("rmin", "rmax", "ravg", "npairs", "weightavg", "xi", "sigma_xi", "DD", "DR", "RR")
        return {k: self.__dict__[k] for k in cols if k in self.__dict__}


def xi(
    data: Any,
    bins: Any,
    *,
    randoms: Any = None,
    random_factor: Optional[float] = None,
    data2: Any = None,
    weights: Any = None,
    weights2: Any = None,
    random_weights: Any = None,
    box: BoxLike = None,
    periodic: bool = False,
    estimator: Optional[str] = None,
    jackknife: int = 1,
    fit: Optional[Tuple[float, float]] = None,
    seed: int = DEFAULT_RNG_SEED,
    threads: Optional[int] = None,
    sky: bool = False,
) -> Correlation:
    """The two-point correlation function ξ(r) of a Cartesian or sky catalogue (the command
    line's ``vorocosm corr``, through the same library function), from exact pair counts.

    Parameters
    ----------
    data : array_like (N, 3)
        The catalogue.
    bins : array_like
        The bin edges (see :func:`bin_edges`).
    randoms : array_like (M, 3), optional
        A random catalogue; or ``random_factor=K``: K N uniform randoms in ``box`` drawn from
        ``seed`` (the command line's ``--random-factor K --seed S``). Without randoms the box
        must be periodic (analytic RR).
    data2 : array_like, optional
        A second catalogue: the cross-correlation D1D2 (natural estimator).
    weights, weights2, random_weights : array_like, optional
        Per-point weights.
    box, periodic
        The box (``L`` or ``(lo, hi)``); periodic uses the minimum image.
    estimator : {"natural", "ls"}, optional
        Default: Landy–Szalay with randoms, natural otherwise.
    jackknife : int
        Number of jackknife regions (box sub-volumes, as the command line's); 1: Poisson
        errors.
    fit : (rmin, rmax), optional
        Power-law fit ξ = (r/r_G)^-γ over that range (generalised least squares with the
        jackknife covariance).
    sky : bool
        The arrays' columns are right ascension, declination (degrees) and redshift z, at the
        paper's Euclidean distances D = c z / H0 in Mpc/h (the command line's ``--sky``):
        ``random_factor`` then shuffles directions and redshifts of the data, and
        ``jackknife`` makes equal-count sky regions. Not with ``periodic``.

    Returns
    -------
    Correlation

    Examples
    --------
    >>> import vorocosm as vc
    >>> p = vc.poisson(2000, 100.0, seed=5)
    >>> c = vc.xi(p, vc.bin_edges(2.0, 20.0, 4), box=100.0, periodic=True)
    >>> c.estimator, bool(abs(c.xi).max() < 0.2)                 # unclustered: ξ ≈ 0
    ('natural', True)
    """
    d = _points(data)
    d2 = None if data2 is None else _points(data2)
    r = None if randoms is None else _points(randoms)
    if fit is not None:
        lo_hi = tuple(float(v) for v in fit)
        if len(lo_hi) != 2:
            raise ValueError("fit must be (rmin, rmax)")
        fit = (lo_hi[0], lo_hi[1])
    res = _native._xi(
        d, _edges(bins), d2, r, _weights(weights, len(d), "weights"),
        None if d2 is None else _weights(weights2, len(d2), "weights2"),
        None if r is None else _weights(random_weights, len(r), "random_weights"),
        _corr_box(box, periodic), bool(periodic), None if estimator is None else str(estimator),
        None if random_factor is None else float(random_factor), int(seed),
        _count(jackknife, "jackknife", 1), fit, _threads(threads), bool(sky),
    )
    res["n_data"] = len(d)
    return Correlation(res)
