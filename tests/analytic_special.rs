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
