#!/usr/bin/env python3
"""Reference values for the analytic tests, computed with mpmath (30–40 significant digits).

Writes fixtures/analytic/reference.json. The Rust tests read that file and never need Python.
Run from the repository root:  python3 scripts/analytic_reference.py
Requires: mpmath (pip install mpmath); tested with mpmath 1.3.0.
"""
import json
import os
import sys

from mpmath import mp, mpf, meijerg, gamma, loggamma, gammainc, quad, pi, sqrt, exp, log, cosh, sinh, inf, diff, findroot

mp.dps = 30
third = mpf(1) / 3
sixth = mpf(1) / 6


def fl(x):
    return float(x)


def lnabs(x):
    return fl(log(abs(x))) if x != 0 else None


# ----------------------------------------------------------------------------------------------
# Special functions
# ----------------------------------------------------------------------------------------------
special = []
for a in ["0.05", "0.3", "1", "2.5", "5", "5.5", "12.3", "40", "250", "1000"]:
    a = mpf(a)
    for x in ["1e-6", "0.01", "0.3", "1", "2.2", "4.9", "10", "33", "120", "1300"]:
        x = mpf(x) * (a if a > 10 else 1)
        p = gammainc(a, 0, x, regularized=True)
        q = gammainc(a, x, inf, regularized=True)
        special.append({"a": fl(a), "x": fl(x), "ln_p": lnabs(p), "ln_q": lnabs(q)})
lngamma = [{"x": fl(x), "ln_gamma": fl(log(abs(gamma(x))))} for x in
           [mpf(v) for v in ["0.001", "0.25", "0.5", "0.999", "1", "1.5", "2", "2.0001", "3.7", "7.25",
                             "11.99", "12.5", "30.1", "171.3", "1000.5", "-0.5", "-2.3", "-7.9"]]]

# ----------------------------------------------------------------------------------------------
# Meijer G
# ----------------------------------------------------------------------------------------------
class Frac:
    """A rational parameter, converted to mpf at the current working precision."""

    def __init__(self, p, q=1):
        self.p, self.q = p, q

    def __float__(self):
        return self.p / self.q


def F(p, q=1):
    return Frac(p, q)


PAPER_G = {
    "pvt_f": (4, 1, [F(5, 6), F(1, 6), F(1, 2)], [F(7, 3), F(2, 3), F(1, 3), F(0), F(17, 6)]),
    "pvt_df": (4, 2, [F(1), F(7, 6), F(1, 2), F(5, 6)], [F(8, 3), F(1), F(2, 3), F(1, 3), F(19, 6), F(0)]),
    "pvt_sf": (4, 1, [F(7, 6), F(1, 2), F(5, 6)], [F(8, 3), F(2, 3), F(1, 3), F(0), F(19, 6)]),
    "npvt_f": (4, 0, [F(1, 6), F(1, 2)], [F(4, 3), F(2, 3), F(1, 3), F(0)]),
    "npvt_df": (4, 1, [F(1), F(1, 2), F(5, 6)], [F(5, 3), F(1), F(2, 3), F(1, 3), F(0)]),
    "npvt_sf": (4, 0, [F(1, 2), F(5, 6)], [F(5, 3), F(2, 3), F(1, 3), F(0)]),
}
GENERIC_G = {
    "g21_23": (2, 1, ["0.3", "0.8"], ["0.1", "0.45", "-0.2"]),
    "g30_13": (3, 0, ["1.2"], ["0.1", "0.35", "0.7"]),
    "g22_33": (2, 2, ["0.2", "0.6", "1.1"], ["0.3", "0.75", "0.4"]),
    "g12_32": (1, 2, ["0.1", "0.4", "0.9"], ["0.25", "0.6"]),
    "g21_12_interleaved": (2, 1, ["2.7"], ["0.2", "0.5"]),
    "g20_02_double": (2, 0, [], ["0", "1"]),
    "g10_02_slater": (1, 0, [], ["0.5", "0"]),
    "g40_14_generic": (4, 0, ["0.45"], ["0.05", "0.3", "0.6", "0.85"]),
}


def robust(fn, *args):
    """Evaluates fn(*args) at increasing working precision until two consecutive precisions
    agree to 1e-22 relative (mpmath's meijerg silently loses all digits far in the tails of the
    paper's G-functions at 30 digits, e.g. ln G^{4,1}_{3,5}(2000) = -73.01, not -69.82)."""
    saved = mp.dps
    prev = None
    try:
        # Start at the caller's precision (mpmath's diff/findroot raise it and need every digit).
        base = max(saved, 30)
        for dps in (base, base + 30, base + 70, base + 130, base + 220, base + 370):
            mp.dps = dps
            v = fn(*[mpf(a) if isinstance(a, str) else a for a in args])
            if prev is not None and abs(v - prev) <= mpf(10) ** -22 * abs(v):
                return +v
            prev = v
        raise ValueError("no convergence in precision")
    finally:
        mp.dps = saved


def par(x):
    if isinstance(x, Frac):
        return mpf(x.p) / x.q
    return mpf(x)


def g_eval_raw(spec, z):
    m, n, a, b = spec
    a = [par(x) for x in a]
    b = [par(x) for x in b]
    A = [a[:n], a[n:]]
    B = [b[:m], b[m:]]
    return meijerg(A, B, z)


def g_eval(spec, z):
    return robust(lambda zz: g_eval_raw(spec, zz), z)


meijer = []
zs_paper = ["1e-12", "1e-6", "0.001", "0.1", "0.5", "1", "3", "10", "50", "109.66", "400", "2000", "1e4", "5e4", "2e5"]
for name, spec in list(PAPER_G.items()) + list(GENERIC_G.items()):
    zs = zs_paper if name in PAPER_G else ["0.01", "0.2", "1", "2.5", "7", "20"]
    if name == "g10_02_slater":
        zs = ["0.01", "0.2", "1", "2.5", "7"]
    if name == "g22_33":
        zs = ["0.01", "0.2", "0.7", "1.5", "7", "20"]
    for zt in zs:
        z = mpf(zt)
        try:
            v = g_eval(spec, zt)
        except Exception as e:  # noqa: BLE001
            print("skip", name, zt, e, file=sys.stderr)
            continue
        m, n, a, b = spec
        meijer.append({"name": name, "m": m, "n": n, "a": [float(par(x)) for x in a], "b": [float(par(x)) for x in b],
                       "z": fl(z), "ln_abs": lnabs(v), "sign": (1 if v > 0 else -1 if v < 0 else 0)})

# ----------------------------------------------------------------------------------------------
# Stereology curves
# ----------------------------------------------------------------------------------------------
def kiang_radius_moment(j, c, b=1):
    return b ** j * (3 / (4 * pi)) ** (j * third) * gamma(c + j * third) / (gamma(c) * c ** (j * third))


R_PVT = kiang_radius_moment(1, 5)
R_NPVT = kiang_radius_moment(1, 2)
K = 1 / R_PVT
KN = 1 / R_NPVT


def curve(model, kind, r):
    r = mpf(r)
    if model == "pvt":
        z = mpf(100) / 9 * pi ** 2 * r ** 6
        if kind == "pdf":
            return mpf(2) / 3 * K * mpf(3) ** sixth * mpf(10) ** third * pi ** third * r * g_eval(PAPER_G["pvt_f"], z)
        c = K / 90 * mpf(3) ** (5 * sixth) * mpf(10) ** (2 * third) * pi ** (-third)
    else:
        z = mpf(16) / 9 * pi ** 2 * r ** 6
        if kind == "pdf":
            return 2 * KN * mpf(3) ** sixth * pi ** third * mpf(2) ** (2 * third) * r * g_eval(PAPER_G["npvt_f"], z)
        c = KN / 6 * mpf(3) ** (5 * sixth) * mpf(2) ** third * pi ** (-third)
    return c * g_eval(PAPER_G[model + "_" + kind], z)


def radius_pdf(model, R):
    c = 5 if model == "pvt" else 2
    v = mpf(4) / 3 * c * pi * R ** 3
    return 4 * c * v ** (c - 1) * exp(-v) * pi * R ** 2 / gamma(c)


def u_breaks(model, r):
    """Breakpoints in u (R = r cosh u): the peak of F and the Gaussian width of the tail."""
    c = 5 if model == "pvt" else 2
    alpha = mpf(4) / 3 * c * pi
    mode = ((3 * c - 1) / (3 * alpha)) ** third
    pts = {mpf(0)}
    if mode > r:
        up = mp.acosh(mode / r)
        pts |= {up * k for k in (0.25, 0.5, 0.75, 1, 1.1, 1.25, 1.5)}
    w = 1 / mp.sqrt(3 * alpha * max(r, mode) ** 3)
    pts |= {w * k for k in (0.25, 0.5, 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48)}
    pts |= {mpf(k) for k in (0.5, 1, 2, 4, 8, 16, 30)}
    return sorted(p for p in pts if p <= 30)


def f_integral_raw(model, r):
    """The fundamental integral, independent of the Meijer G forms."""
    Rm = kiang_radius_moment(1, 5 if model == "pvt" else 2)
    return r / Rm * quad(lambda u: radius_pdf(model, r * cosh(u)), u_breaks(model, r))


def sf_integral_raw(model, r):
    Rm = kiang_radius_moment(1, 5 if model == "pvt" else 2)
    return r * r / Rm * quad(lambda u: radius_pdf(model, r * cosh(u)) * sinh(u) ** 2, u_breaks(model, r))


def f_integral(model, r):
    return robust(lambda rr: f_integral_raw(model, rr), r)


def sf_integral(model, r):
    return robust(lambda rr: sf_integral_raw(model, rr), r)


stereo = []
for model in ["pvt", "npvt"]:
    for r in ["0.001", "0.01", "0.05", "0.1", "0.2", "0.3", "0.4", "0.5", "0.553", "0.6", "0.7", "0.8",
              "0.9", "1", "1.1", "1.3", "1.6", "2", "2.5", "3"]:
        row = {"model": model, "r": fl(mpf(r))}
        for kind in ["pdf", "df", "sf"]:
            try:
                row[kind + "_ln"] = lnabs(curve(model, kind, r))
            except Exception as e:  # noqa: BLE001  (mpmath gives up far in the tail)
                print("meijerg failed", model, kind, r, file=sys.stderr)
                row[kind + "_ln"] = None
        row["pdf_integral_ln"] = lnabs(f_integral(model, r))
        row["sf_integral_ln"] = lnabs(sf_integral(model, r))
        stereo.append(row)


def moments_from_raw(m1, m2, m3, m4):
    var = m2 - m1 ** 2
    mu3 = m3 - 3 * m1 * m2 + 2 * m1 ** 3
    mu4 = m4 - 4 * m1 * m3 + 6 * m1 ** 2 * m2 - 3 * m1 ** 4
    return {"mean": fl(m1), "variance": fl(var), "skewness": fl(mu3 / var ** 1.5),
            "kurtosis_pearson": fl(mu4 / var ** 2), "kurtosis_excess": fl(mu4 / var ** 2 - 3)}


def sec_moment(k, c):
    Rm = kiang_radius_moment(1, c)
    return sqrt(pi) * gamma(mpf(k) / 2 + 1) / (2 * gamma(mpf(k) / 2 + mpf(3) / 2)) * kiang_radius_moment(k + 1, c) / Rm


f_pvt = lambda r: curve("pvt", "pdf", r)
f_npvt = lambda r: curve("npvt", "pdf", r)
fA = lambda a: f_pvt(sqrt(a / pi)) / (2 * sqrt(pi * a))
mode_pvt = findroot(lambda r: diff(f_pvt, r), mpf("0.553"))
mode_npvt = findroot(lambda r: diff(f_npvt, r), mpf("0.517"))
mode_area = findroot(lambda a: diff(fA, a), mpf("0.858"))
ms01 = [quad(lambda r: r ** k * f_npvt(r), [0, 0.25, 0.5, 0.75, 1]) for k in range(5)]

tables = {
    "pvt_mean_radius": fl(R_PVT), "K": fl(K), "npvt_mean_radius": fl(R_NPVT),
    "K_over_90": fl(K / 90), "K_over_3": fl(K / 3), "npvt_f_coef": fl(2 * KN), "npvt_sf_coef": fl(KN / 6),
    "fn_radius_variance": fl(kiang_radius_moment(2, 5) - R_PVT ** 2),
    "pvt_radius": moments_from_raw(*[sec_moment(k, 5) for k in (1, 2, 3, 4)]),
    "pvt_area": moments_from_raw(*[pi ** k * sec_moment(2 * k, 5) for k in (1, 2, 3, 4)]),
    "npvt_radius": moments_from_raw(*[sec_moment(k, 2) for k in (1, 2, 3, 4)]),
    "npvt_radius_on_0_1_renormalized": moments_from_raw(*[m / ms01[0] for m in ms01[1:]]),
    "npvt_mass_on_0_1": fl(ms01[0]),
    "pvt_mode": fl(mode_pvt), "npvt_mode": fl(mode_npvt), "pvt_area_mode": fl(mode_area),
    "pvt_f_slope_0": fl(K * quad(lambda R: radius_pdf("pvt", R) / R, [0, 0.5, 1, 2, inf])),
    "pvt_fA_0": fl(K * quad(lambda R: radius_pdf("pvt", R) / R, [0, 0.5, 1, 2, inf]) / (2 * pi)),
    "pvt_f_at_1": fl(f_pvt(1)), "pvt_f_prime_at_1": fl(diff(f_pvt, 1)), "pvt_f_second_half_at_1": fl(diff(f_pvt, 1, 2) / 2),
    "fk_31_33_1_768": moments_from_raw(*[kiang_radius_moment(k, mpf("1.768"), mpf("31.33")) for k in (1, 2, 3, 4)]),
}

# ----------------------------------------------------------------------------------------------
# Eridanus
# ----------------------------------------------------------------------------------------------
def kiang_pdf(x, c):
    return c / gamma(c) * (c * x) ** (c - 1) * exp(-c * x)


def kiang_sf(x, c):
    return gammainc(c, c * x, inf, regularized=True)


xd = mpf(300) / 27
V = xd ** 3
eridanus = {
    "fn3_pdf_3": fl(kiang_pdf(3, 5)), "fn3_sf_3": fl(kiang_sf(3, 5)),
    "kiang_d2_75_pdf_3": fl(kiang_pdf(3, mpf("5.5"))), "kiang_d2_75_sf_3": fl(kiang_sf(3, mpf("5.5"))),
    "fn3_pdf_11_11": fl(kiang_pdf(xd, 5)), "fn3_sf_11_11": fl(kiang_sf(xd, 5)),
    "kiang_d2_75_pdf_11_11": fl(kiang_pdf(xd, mpf("5.5"))), "kiang_d2_75_sf_11_11": fl(kiang_sf(xd, mpf("5.5"))),
    "volume_ratio": fl(V),
    "fn3_ln_sf_V": fl(log(kiang_sf(V, 5))), "kiang_d2_75_ln_sf_V": fl(log(kiang_sf(V, mpf("5.5")))),
    "fn3_ln_pdf_V": fl(log(kiang_pdf(V, 5))),
}

out = {"generator": "scripts/analytic_reference.py", "mpmath": mp.__class__.__module__, "dps": mp.dps,
       "special": special, "ln_gamma": lngamma, "meijer": meijer, "stereology": stereo,
       "tables": tables, "eridanus": eridanus}
path = os.path.join("fixtures", "analytic", "reference.json")
with open(path, "w") as fh:
    json.dump(out, fh, indent=1)
print("wrote", path, len(meijer), "G values,", len(stereo), "curve rows")
