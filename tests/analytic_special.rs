//! Special functions against mpmath: ln Γ, the regularized incomplete gamma P and Q (as
//! logarithms, so the far tails are checked too), and the inverse.

use vorocosm::analytic::special::*;

fn fixture() -> serde_json::Value {
    serde_json::from_str(include_str!("../fixtures/analytic/reference.json")).unwrap()
}

#[test]
fn ln_gamma_matches_mpmath() {
    for e in fixture()["ln_gamma"].as_array().unwrap() {
        let x = e["x"].as_f64().unwrap();
        let r = e["ln_gamma"].as_f64().unwrap();
        let v = ln_gamma(x);
        // The exponential Γ(x) is accurate to 4e-15 relative: |Δ ln Γ| ≤ 4e-15·max(1, |ln Γ|).
        assert!(
            (v - r).abs() <= 4e-15 * r.abs().max(1.0),
            "x={x}: {v} vs {r}"
        );
    }
}

#[test]
fn incomplete_gamma_matches_mpmath() {
    let mut worst: f64 = 0.0;
    for e in fixture()["special"].as_array().unwrap() {
        let a = e["a"].as_f64().unwrap();
        let x = e["x"].as_f64().unwrap();
        let (lp, lq) = ln_gamma_pq(a, x);
        for (v, key) in [(lp, "ln_p"), (lq, "ln_q")] {
            let Some(r) = e[key].as_f64() else { continue };
            // Relative error of P or Q = error of its logarithm (values: P, Q ≥ 1e-300 and
            // far below, e.g. ln Q(1000, 1.3e6)).
            let err = (v - r).abs() / r.abs().max(1.0);
            let tol = if a >= 100.0 { 3e-13 } else { 2e-14 };
            assert!(err < tol, "a={a} x={x} {key}: {v} vs {r}");
            worst = worst.max(err);
        }
        if lq > -700.0 {
            assert!((gamma_q(a, x) - lq.exp()).abs() <= 1e-15 * lq.exp());
        }
    }
    eprintln!("incomplete gamma: worst relative error {worst:e}");
}

#[test]
fn inverse_incomplete_gamma() {
    for &a in &[0.05, 0.3, 1.0, 2.5, 5.0, 40.0, 1000.0] {
        for &ln_t in &[-1e-9, -0.01, -0.7, -5.0, -50.0, -700.0, -5000.0] {
            for upper in [false, true] {
                if !upper && (ln_t + ln_gamma(a + 1.0)) / a < -700.0 {
                    continue; // y = (p Γ(a+1))^{1/a} underflows
                }
                let y = gamma_tail_inv(a, ln_t, upper);
                let (lp, lq) = ln_gamma_pq(a, y);
                let got = if upper { lq } else { lp };
                assert!(
                    (got - ln_t).abs() < 1e-10 * ln_t.abs().max(1e-3),
                    "a={a} ln_t={ln_t} upper={upper}: y={y}, got {got}"
                );
            }
        }
    }
}

/// Large shapes (1e4 … 1e300) against an independent 50-digit quadrature
/// (`scripts/analytic_large_shape.py`): the transition region x ≈ a (Temme's expansion; the
/// series and the continued fraction returned wrong values there from a ≈ 4e8), a ulp or seven
/// from a (far tails at a = 1e50, 1e300), and λ = x/a from 0.3 to 4 (the series and the
/// continued fraction, whose cost must not grow with a).
#[test]
fn incomplete_gamma_large_shapes_match_quadrature() {
    let f: serde_json::Value =
        serde_json::from_str(include_str!("../fixtures/analytic/large_shape.json")).unwrap();
    let mut worst: f64 = 0.0;
    let start = std::time::Instant::now();
    let pts = f["points"].as_array().unwrap();
    assert!(pts.len() > 100);
    for e in pts {
        let a = e["a"].as_f64().unwrap();
        let x = e["x"].as_f64().unwrap();
        let (lp, lq) = ln_gamma_pq(a, x);
        for (v, key) in [(lp, "ln_p"), (lq, "ln_q")] {
            let r = e[key].as_f64().unwrap();
            // Relative error of the tail (= absolute error of its logarithm when |ln| ≤ 1),
            // relative error of the logarithm for far tails.
            let err = (v - r).abs() / r.abs().max(1.0);
            assert!(err < 1e-13, "a={a} x={x} {key}: {v} vs {r}");
            worst = worst.max(err);
        }
        let (p, q) = (gamma_p(a, x), gamma_q(a, x));
        assert!(
            (p - lp.exp()).abs() <= 1e-14 * lp.exp().max(1e-300),
            "P a={a} x={x}"
        );
        assert!(
            (q - lq.exp()).abs() <= 1e-14 * lq.exp().max(1e-300),
            "Q a={a} x={x}"
        );
    }
    // Not a timing test: a guard against the series running all its terms again (200,000
    // terms per call took ~1 ms; 144 points in well under that each is seconds to spare).
    assert!(start.elapsed().as_secs_f64() < 5.0);
    eprintln!("large shapes: worst relative error {worst:e}");
}

/// Quantiles at large shapes: the inverse returns the y whose tail is the target.
#[test]
fn inverse_incomplete_gamma_large_shapes() {
    for &a in &[1e4, 1e7, 1e10, 1e16] {
        for &ln_t in &[-1e-9, -0.7, -5.0, -700.0] {
            for upper in [false, true] {
                let y = gamma_tail_inv(a, ln_t, upper);
                let (lp, lq) = ln_gamma_pq(a, y);
                let got = if upper { lq } else { lp };
                // The inverse stops within 4 ulps of y; at a = 1e16 one ulp of y (2) moves the
                // tail's logarithm by ~1.6e-8, so the tolerance adds 8 ulps of y times the
                // slope d ln T / dy = density / T.
                let slope = (ln_gamma_density(a, y) - got).exp();
                let ulp = f64::from_bits(y.to_bits() + 1) - y;
                let tol = 1e-10 * ln_t.abs().max(1e-3) + 8.0 * ulp * slope;
                assert!(
                    (got - ln_t).abs() <= tol,
                    "a={a} ln_t={ln_t} upper={upper}: y={y}, got {got} (tol {tol:e})"
                );
            }
        }
    }
}
