#!/usr/bin/env python3
"""Golden values for tests/catalogs_sky.rs, computed with astropy (independent of vorocosm).

Run:  python3 -m venv /tmp/v && /tmp/v/bin/pip install astropy
      /tmp/v/bin/python scripts/catalogs_astropy_golden.py > tests/data/catalogs_astropy.json
"""
import json
import astropy
import astropy.units as u
from astropy.coordinates import SkyCoord
from astropy.cosmology import FlatLambdaCDM

zs = [0.001, 0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 3.0, 5.0]
out = {"astropy_version": astropy.__version__, "lcdm": []}
for om in (0.3, 0.25, 1.0):
    c = FlatLambdaCDM(H0=100.0, Om0=om, Tcmb0=0.0)
    out["lcdm"].append({
        "omega_m": om,
        "h": 1.0,
        "z": zs,
        "comoving_mpc": [float(c.comoving_distance(z).to_value(u.Mpc)) for z in zs],
        "luminosity_mpc": [float(c.luminosity_distance(z).to_value(u.Mpc)) for z in zs],
    })
# ICRS -> Galactic (astropy defines Galactic from FK5 J2000, so it differs from the Hipparcos
# ICRS definition by the FK5 frame bias, ~1e-7 rad).
pts = [(0.0, 0.0), (83.6331, 22.0145), (266.40499, -28.93617), (192.85948, 27.12825),
       (10.6847, 41.2690), (201.365, -43.019), (300.0, -60.0), (45.0, 89.0)]
gal = []
for ra, dec in pts:
    g = SkyCoord(ra=ra * u.deg, dec=dec * u.deg, frame="icrs").galactic
    gal.append({"ra": ra, "dec": dec, "l": float(g.l.deg), "b": float(g.b.deg)})
out["galactic"] = gal
print(json.dumps(out, indent=1))
