# Type stubs of the native extension vorocosm._vorocosm (PyO3). The public, documented API is
# vorocosm/__init__.py; these are its private building blocks.
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

__version__: str
DEFAULT_RNG_SEED: int
STREAM_CHUNK: int

_F64_2D = npt.NDArray[np.float64]
_Vec3 = List[float]

def _cells(
    points: _F64_2D, lo: _Vec3, hi: _Vec3, periodic: bool, amplify: Optional[Tuple[float, str]],
    threads: Optional[int], faces: bool, polygons: bool,
    lattice: Optional[Tuple[str, int]] = None,
) -> Dict[str, Any]: ...
def _plane_sections(
    points: _F64_2D, lo: _Vec3, hi: _Vec3, periodic: bool, amplify: Optional[Tuple[float, str]],
    threads: Optional[int], planes: Optional[_F64_2D], triples: Optional[int],
    plane_seed: int, vertices: bool, lattice: Optional[Tuple[str, int]] = None,
) -> Dict[str, Any]: ...
def _sphere_sections(
    points: _F64_2D, lo: _Vec3, hi: _Vec3, periodic: bool, amplify: Optional[Tuple[float, str]],
    threads: Optional[int], spheres: _F64_2D, arcs: bool,
    lattice: Optional[Tuple[str, int]] = None,
) -> Dict[str, Any]: ...
def _mesh(
    points: _F64_2D, lo: _Vec3, hi: _Vec3, periodic: bool, amplify: Optional[Tuple[float, str]],
    threads: Optional[int], select_kind: str, select_values: List[float],
    select_ids: Optional[npt.NDArray[np.int64]], faces_only: bool,
    lattice: Optional[Tuple[str, int]] = None,
) -> Dict[str, Any]: ...
def _write_mesh(
    path: str, format: Optional[str], points: _F64_2D,
    face_offsets: npt.NDArray[np.int64], face_connectivity: npt.NDArray[np.int64],
    face_cells: npt.NDArray[np.int64], face_neighbors: npt.NDArray[np.int64],
    face_areas: npt.NDArray[np.float64], cell_ids: npt.NDArray[np.int64],
    cell_volumes: npt.NDArray[np.float64], cell_areas: npt.NDArray[np.float64],
    cell_n_faces: npt.NDArray[np.int32], cell_face_offsets: npt.NDArray[np.int64],
    faces_only: bool, lo: _Vec3, hi: _Vec3, periodic: bool, amplify: Optional[Tuple[float, str]],
) -> None: ...
def _poisson(
    n: int, lo: _Vec3, hi: _Vec3, periodic: bool, amplify: Optional[Tuple[float, str]], seed: int,
) -> _F64_2D: ...
def _lattice(
    kind: str, k: int, lo: _Vec3, hi: _Vec3, periodic: bool, amplify: Optional[Tuple[float, str]],
) -> _F64_2D: ...
def _curve(
    name: str, x: npt.NDArray[np.float64], params: Dict[str, float], ln: bool,
) -> Tuple[npt.NDArray[np.float64], Optional[npt.NDArray[np.float64]]]: ...
def _curve_names() -> List[str]: ...
def _meijer_g(
    m: int, n: int, a: List[float], b: List[float], z: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]: ...
def _fit(
    x: npt.NDArray[np.float64], models: List[str], method: str, bins: int,
    normalize: Optional[str],
) -> Dict[str, Any]: ...
def _fit_models() -> List[str]: ...
def _lf_nz(
    lf: str, mag_min: float, mag_max: float, h: float, msun: float, mstar: Optional[float],
    alpha: Optional[float], phistar: Optional[float], c: Optional[float], a: Optional[float],
    k: Optional[float], psistar: Optional[float], zmax: float, points: int,
) -> Dict[str, Any]: ...
def _completeness(
    mag_limit: float, m_min: float, m_max: float, h: float, q0: Optional[float], zmax: float,
    points: int,
) -> Dict[str, Any]: ...
def _catalog(
    points: _F64_2D, lo: _Vec3, hi: _Vec3, periodic: bool, amplify: Optional[Tuple[float, str]],
    threads: Optional[int], on: str, density: Optional[float], galaxies: Optional[int],
    thick: float, walls: bool, survey: str, observer: Optional[_Vec3], zmax: Optional[float],
    zoa: float, lf: Optional[str], mag_min: Optional[float], mag_max: Optional[float],
    abs_min: float, abs_max: float, select: str, target: Optional[int],
    lat_bands: Optional[float], radio: Optional[float], cosmology: str,
    footprint: Optional[str], sample_seed: int, lattice: Optional[Tuple[str, int]] = None,
) -> Dict[str, Any]: ...
def _default_sample_seed(seed: int) -> int: ...
def _bin_edges(rmin: float, rmax: float, nbins: int, log: bool) -> npt.NDArray[np.float64]: ...
def _pair_counts(
    p1: _F64_2D, p2: Optional[_F64_2D], edges: List[float],
    w1: Optional[npt.NDArray[np.float64]], w2: Optional[npt.NDArray[np.float64]],
    bx: Optional[Tuple[_Vec3, _Vec3]], periodic: bool, ravg: bool, threads: Optional[int],
) -> Dict[str, Any]: ...
def _xi(
    data: _F64_2D, edges: List[float], data2: Optional[_F64_2D], randoms: Optional[_F64_2D],
    w: Optional[npt.NDArray[np.float64]], w2: Optional[npt.NDArray[np.float64]],
    wr: Optional[npt.NDArray[np.float64]], bx: Optional[Tuple[_Vec3, _Vec3]], periodic: bool,
    estimator: Optional[str], random_factor: Optional[float], seed: int, jackknife: int,
    fit: Optional[Tuple[float, float]], threads: Optional[int], sky: bool = ...,
) -> Dict[str, Any]: ...
