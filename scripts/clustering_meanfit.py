"""Weighted least-squares power-law fit of the MEAN xi over realisations (errors: sd/sqrt(n)),
from the JSON that examples/clustering_experiments prints."""
import json, math, sys
import numpy as np
t = open(sys.argv[1]).read()
o = json.loads(t[t.index('\n{') + 1:])
n = o['config']['structures']['realisations']
def fit(r, x, sd, lo, hi):
    r, x, sd = map(np.array, (r, x, sd))
    m = (r >= lo) & (r <= hi) & (x > 0)
    y = np.log10(x[m]); X = np.log10(r[m]); s = sd[m] / np.sqrt(n) / (x[m] * np.log(10))
    A = np.vstack([np.ones_like(X), X]).T; W = np.diag(1 / s**2)
    C = np.linalg.inv(A.T @ W @ A); p = C @ A.T @ W @ y
    a, b = p; g = -b; r0 = 10**(-a / b)
    res = y - A @ p; chi2 = float(res @ W @ res)
    J = np.array([-1 / b, a / b**2]) * r0 * np.log(10)
    return g, math.sqrt(C[1, 1]), r0, math.sqrt(J @ C @ J), chi2, int(m.sum()) - 2
for s in o['structures']:
    for lo, hi in [(1, 16), (5, 16)]:
        g, ge, r0, re, c2, dof = fit(s['r'], s['xi_mean'], s['xi_sd'], lo, hi)
        print(f"{s['structure']:28s} [{lo},{hi}] gamma {g:.3f} ± {ge:.3f}  r_G {r0:.3f} ± {re:.3f}  chi2 {c2:.1f}/{dof}")
