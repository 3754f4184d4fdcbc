#!/usr/bin/env python3
"""Maclaurin coefficients of Temme's c_0 ... c_3(eta) for the uniform asymptotic expansion of the
regularized incomplete gamma functions (DLMF 8.12.9-8.12.13), in exact rational arithmetic.

lambda - 1 = mu(eta) is found order by order from mu - ln(1 + mu) = eta^2/2; then
c_0 = 1/mu - 1/eta and c_k = c'_{k-1}/eta + (-1)^k g_k / mu (g: Stirling's coefficients of
Gamma). Prints the first coefficients (checked against DLMF: alpha_3..8, c_0 = -1/3 + eta/12
- 2 eta^2/135 ..., c_1(0) = -1/540, c_2(0) = 25/6048, c_3(0) = 101/155520) and the Rust arrays
of src/analytic/special.rs (`TEMME_C`) with --rust.
"""
import sys
from fractions import Fraction as F
M = 48  # series order kept
def mul(a, b):
    r = [F(0)]*(M+1)
    for i, x in enumerate(a):
        if x == 0: continue
        for j in range(0, M+1-i):
            if b[j]: r[i+j] += x*b[j]
    return r
# mu(eta) = sum alpha_n eta^n
alpha = [F(0)]*(M+1); alpha[1] = F(1)
def g_of(mu):
    # mu - ln(1+mu) = sum_{j>=2} (-1)^j mu^j / j
    r = [F(0)]*(M+1); p = mul(mu, mu); j = 2
    while j <= M:
        s = F((-1)**j, j)
        r = [x + s*y for x, y in zip(r, p)]
        p = mul(p, mu); j += 1
    return r
for n in range(2, M):
    g = g_of(alpha)
    alpha[n] = -g[n+1]
g = g_of(alpha)
assert g[2] == F(1,2) and all(g[k] == 0 for k in range(3, M)), g[:6]
if "--rust" not in sys.argv:
    print("alpha", alpha[:9])
# 1/mu = (1/eta) * 1/(1+beta), beta = sum_{n>=1} alpha_{n+1} eta^n
beta = [F(0)] + alpha[2:] + [F(0)]
inv = [F(0)]*(M+1); inv[0] = F(1); p = [F(1)] + [F(0)]*M
for k in range(1, M+1):
    p = mul(p, beta)
    inv = [x + (-1)**k * y for x, y in zip(inv, p)]
# Laurent: dict power -> coef. 1/mu = sum inv[n] eta^{n-1}
N = M - 2
invmu = {n-1: inv[n] for n in range(0, M)}
c0 = {k: v for k, v in invmu.items() if k >= 0}  # minus 1/eta cancels the eta^-1 term (inv[0]=1)
assert invmu[-1] == 1
gk = [F(1), F(1,12), F(1,288), F(-139,51840), F(-571,2488320)]
cs = [c0]
for k in range(1, 4):
    prev = cs[-1]
    d = {p-2: p*v for p, v in prev.items() if p != 0}  # (1/eta) d/deta
    for p, v in invmu.items():
        d[p] = d.get(p, 0) + (-1)**k * gk[k] * v
    assert d.get(-1, 0) == 0 and min(d) >= -1, (k, d.get(-1))
    d.pop(-1, None)
    top = max(p for p in prev) - 2 - 2  # trust range shrinks
    cs.append({p: v for p, v in d.items() if p <= top})
for k, c in enumerate(cs if "--rust" not in sys.argv else []):
    print(k, [str(c[p]) for p in range(6)], "len", len(c), "max", max(c))
    print("   float mags", ["%.2e" % float(c[p]) for p in (10, 20, 30, 40) if p in c])
if "--rust" in sys.argv:
    for k, n in enumerate([32, 24, 16, 8]):
        print("    &[")
        for p in range(n):
            print("        %r," % float(cs[k][p]))
        print("    ],")
