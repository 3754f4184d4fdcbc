#!/usr/bin/env python3
"""Reference values of ln P(a, x) and ln Q(a, x) for large shapes (1e4 <= a <= 1e300), written to
fixtures/analytic/large_shape.json (read by tests/analytic_special.rs).

mpmath's gammainc is slow or loses digits there (a = 1e10, x = 0.999a: minutes), so each value
is an independent quadrature at 50 digits of the smaller tail,

  Q(a, x) = a^a e^-a / Gamma(a) * int_mu^inf exp(a (log1p(s) - s)) / (1 + s) ds,  s = t/a - 1,

(P likewise over (-1, mu)), with the prefactor's logarithm from mpmath's loggamma at enough
digits for a ln a to cancel. For a <= 1e6 each value is also checked against mpmath's gammainc.
Points: lambda = x/a = 1 + y sqrt(2/a) for y in Y (the transition region, where the power
series and continued fraction need ~9 sqrt(a) terms), a few lambda further out, and x one and
seven ulps from a.
Usage: python3 scripts/analytic_large_shape.py  (needs mpmath)
"""
import json
import os
import mpmath as mp

A = ["1e4", "3.7e5", "1e7", "1e10", "2.5e12", "1e16", "1e50", "1e300"]
Y = ["-6", "-1.5", "-0.3", "0", "0.01", "0.3", "1.5", "6", "30"]
LAM = ["0.3", "0.5", "0.9", "1.1", "2.1", "2.5", "4"]
DPS = 50


def phi(s):
    # log1p(s) - s without cancellation for small s
    if abs(s) < mp.mpf("1e-6"):
        return sum((-1) ** (k + 1) * s ** k / k for k in range(2, 40))
    return mp.log1p(s) - s


def ln_prefactor(a):
    with mp.workdps(int(mp.log10(a)) + DPS + 10):
        return a * mp.log(a) - a - mp.loggamma(a)


def tail(a, mu, upper):
    """ln of the smaller tail: Q (upper, mu >= 0) or P (mu < 0)."""
    # width of the integrand's decay from s = mu (Gaussian 1/sqrt(a) or exponential)
    slope = a * abs(mu) / (1 + mu)
    w = 1 / mp.sqrt(a) if slope == 0 else min(1 / mp.sqrt(a), 1 / slope)
    dmax = 200 * w if upper else min(200 * w, 1 + mu)
    sign = 1 if upper else -1

    # integrand at s = mu + d, d = sign v, divided by exp(a phi(mu)):
    # a (phi(mu + d) - phi(mu)) = a (-d mu / (1 + mu) + phi(d / (1 + mu))), no cancellation
    def h(v):
        d = sign * v
        return mp.exp(a * (-d * mu / (1 + mu) + phi(d / (1 + mu)))) / (1 + mu + d)

    # in units of w (mp.quad's tolerance is absolute: the integral itself must be O(1))
    umax = dmax / w
    pts = [k for k in (0, 1, 2, 4, 8, 16, 32, 64, 128) if k < umax] + [umax]
    v = w * mp.quad(lambda u: h(u * w), pts)
    return ln_prefactor(a) + a * phi(mu) + mp.log(v)


def main():
    mp.mp.dps = DPS
    out = []
    for a_s in A:
        a = mp.mpf(float(a_s))  # the double the test passes
        lams = [1 + mp.mpf(y) * mp.sqrt(2 / a) for y in Y] + [mp.mpf(l) for l in LAM]
        xs = [float(a * lam) for lam in lams]  # the doubles the test passes
        # beyond a ~ 1e32 the transition region is narrower than one ulp of a: a few ulps away
        # is already a far tail (a = 1e50, x = a + 1 ulp: y^2 ~ 2e18)
        xs += [float(a) * (1 + k * 2.0**-52) for k in (-7, -1, 1, 7)]
        for x in sorted(set(xs)):
            lam = mp.mpf(x) / a
            mu = (mp.mpf(x) - a) / a
            if mu <= -1:
                continue
            upper = mu >= 0
            ls = tail(a, mu, upper)
            other = mp.log(-mp.expm1(ls))
            lp, lq = (other, ls) if upper else (ls, other)
            if a <= mp.mpf("1e6"):
                if upper:
                    ref = mp.log(mp.gammainc(a, mp.mpf(x), mp.inf, regularized=True))
                else:
                    ref = mp.log(mp.gammainc(a, 0, mp.mpf(x), regularized=True))
                assert abs(ref - ls) <= mp.mpf("1e-30") * max(1, abs(ls)), (a_s, x, ref, ls)
            e = {"a": float(a), "x": x, "ln_p": float(lp), "ln_q": float(lq)}
            out.append(e)
            print(a_s, mp.nstr(lam, 8), e["ln_p"], e["ln_q"], flush=True)
    path = os.path.join(os.path.dirname(__file__), "..", "fixtures", "analytic", "large_shape.json")
    with open(path, "w") as f:
        json.dump({"source": "scripts/analytic_large_shape.py (mpmath quadrature, 50 digits)",
                   "mpmath": mp.__version__, "points": out}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
