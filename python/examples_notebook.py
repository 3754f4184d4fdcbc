# The worked example of docs/python.md, cell by cell (run: python python/examples_notebook.py).
import numpy as np
import vorocosm as vc

# [1] 10^5 Poisson seeds in a periodic box of side 100 (Mpc/h), the exact cells.
pts = vc.poisson(100_000, 100.0, seed=1)
c = vc.cells(pts, 100.0, periodic=True)
print(c)
print("volume sum", c.volumes.sum(), "(box 1e6); mean faces", c.n_faces.mean())

# [2] The volume distribution against the gamma (Kiang) fit, x = V / <V>.
r = vc.fit(c.volumes, "kiang", normalize="mean")
k = r["models"]["kiang"]
print("Kiang c =", round(k["parameters"]["c"], 3), " KS p =", round(k["ks_p_value"], 3))
x = c.volumes / c.volumes.mean()
hist, edges = np.histogram(x, bins=12, range=(0, 3), density=True)
mid = 0.5 * (edges[1:] + edges[:-1])
model = vc.curve("kiang-pdf", mid, c=k["parameters"]["c"])
for m, h, f in zip(mid, hist, model):
    print(f"x = {m:4.2f}   histogram {h:6.4f}   H(x; c) {f:6.4f}")

# [3] A plane section z = 50: exact polygons (areas, sides), with their vertices.
s = vc.sections(pts, 100.0, periodic=True, planes=[[0, 0, 1, 50.0]], vertices=True)
print(s)
print("section area sum", s.area.sum(), "(1e4); mean sides", s.n_sides.mean())

# [4] The welded mesh of the cells near the centre, opened with pyvista.
m = vc.mesh(pts, 100.0, periodic=True, select=("sphere", [50, 50, 50], 6.0))
print(m)
try:
    import pyvista as pv

    grid = m.to_pyvista()
    print(type(grid).__name__, grid.n_cells, "cells,", grid.n_points, "points")
    print("pyvista volume", round(float(grid.compute_cell_sizes()["Volume"].sum()), 6),
          " exact", round(float(m.cell_volumes.sum()), 6))
except ImportError:
    print("pyvista not installed")

# [5] Mock galaxies on the exact faces of 1000 large cells (mean seed spacing 10), and
#     their correlation function with jackknife errors and a power-law fit.
big = vc.poisson(1000, 100.0, seed=2)
g = vc.catalog(big, 100.0, periodic=True, galaxies=100_000, seed=7)
print(g)
e = vc.bin_edges(0.5, 20.0, 8, log=True)
xi = vc.xi(g.positions, e, box=100.0, periodic=True, jackknife=27, fit=(0.5, 10.0))
for row in zip(xi.rmin, xi.rmax, xi.xi, xi.sigma_xi):
    print("r in [%5.2f, %5.2f)  xi = %8.4f +- %.4f" % row)
print("r_G = %.2f +- %.2f, gamma = %.2f +- %.2f" % (xi.fit["r0"], xi.fit["r0_err"],
                                                   xi.fit["gamma"], xi.fit["gamma_err"]))
