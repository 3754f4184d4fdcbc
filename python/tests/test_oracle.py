"""An independent oracle: scipy.spatial (Qhull) Voronoi cells of the interior seeds — cells that
touch no wall are the unbounded-space Voronoi cells — their ConvexHull volumes, areas and
neighbour sets."""

from __future__ import annotations

import numpy as np
import pytest

import vorocosm as vc

spatial = pytest.importorskip("scipy.spatial")


@pytest.mark.parametrize("n,seed", [(2000, 1), (3000, 2)])
def test_interior_cells_agree_with_qhull(n, seed):
    pts = vc.poisson(n, seed=seed)
    c = vc.cells(pts)
    vor = spatial.Voronoi(pts)
    # Neighbours per seed from Qhull's ridges (each ridge = one face).
    nbrs = [set() for _ in range(n)]
    for a, b in vor.ridge_points:
        nbrs[a].add(int(b))
        nbrs[b].add(int(a))
    checked = 0
    worst = 0.0
    for i in np.flatnonzero(~c.touches_wall):
        region = vor.regions[vor.point_region[c.ids[i]]]
        assert -1 not in region  # an interior cell is bounded in free space
        hull = spatial.ConvexHull(vor.vertices[region])
        rel = abs(hull.volume - c.volumes[i]) / c.volumes[i]
        worst = max(worst, rel)
        assert rel <= 1e-12, (i, hull.volume, c.volumes[i])
        assert abs(hull.area - c.areas[i]) <= 1e-12 * c.areas[i]
        got = set(c.neighbors(i).tolist())
        assert got == nbrs[c.ids[i]], i
        checked += 1
    assert checked > n // 2
    print(f"{checked} interior cells, max relative volume difference {worst:.2e}")
