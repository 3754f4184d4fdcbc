//! Meijer G: elementary special cases (1e-13), mpmath reference values (the paper's six
//! G-functions and generic ones, including p > q, interleaved poles, double poles and the
//! Slater fallback), Slater series against Mellin–Barnes, and errors.

use std::f64::consts::PI;
use vorocosm::analytic::meijer::{meijer_g, meijer_g_slater, Method};
use vorocosm::analytic::special::gamma;
use vorocosm::analytic::MeijerG;

fn close(v: f64, e: f64, rel: f64) -> bool {
    (v - e).abs() <= rel * e.abs()
}

#[test]
fn elementary_exp() {
    // G^{1,0}_{0,1}(z | −; b) = z^b e^{−z}.
    for &b in &[0.0, 0.25, 1.0, 2.5, -0.4] {
        for &z in &[1e-6, 0.01, 0.3, 1.0, 2.0, 7.5, 30.0, 60.0] {
            let v = meijer_g(1, 0, &[], &[b], z).unwrap();
            let e = z.powf(b) * (-z).exp();
            assert!(
                close(v, e, 1e-13),
                "b={b} z={z}: {v} vs {e} ({:e})",
                (v - e) / e
            );
        }
        // Further out the value is e^{−z}: compare logarithms. The relative error stays
        // ≲ 1e-13 up to |ln G| ≈ 100 and grows like 5e-16·|ln G| beyond (the saddle of the
        // contour moves to σ ≈ −z, where ln Γ and σ ln z are each ≈ z ln z).
        for &z in &[100.0f64, 400.0, 2000.0] {
            let v = MeijerG::new(1, 0, &[], &[b])
                .unwrap()
                .eval_scaled(z)
                .unwrap();
            let e = b * z.ln() - z;
            assert!(
                (v.ln_abs() - e).abs() < 1e-13f64.max(5e-16 * e.abs()),
                "b={b} z={z}"
            );
        }
    }
}

#[test]
fn elementary_algebraic() {
    // G^{1,1}_{1,1}(z | a; b) = Γ(1 − a + b) z^b (1 + z)^{a − b − 1}, also with a − 1 > b
    // (interleaved poles, residue corrections).
    for &(a, b) in &[(0.3, 0.1), (0.5, 0.0), (0.9, 0.7), (2.5, 0.3), (1.7, 0.2)] {
        for &z in &[0.01, 0.5, 1.0, 3.0, 50.0] {
            let v = meijer_g(1, 1, &[a], &[b], z).unwrap();
            let e = gamma(1.0 - a + b) * z.powf(b) * (1.0 + z).powf(a - b - 1.0);
            assert!(
                close(v, e, 1e-13),
                "a={a} b={b} z={z}: {v} vs {e} ({:e})",
                (v - e) / e
            );
        }
    }
}

#[test]
fn elementary_log() {
    // G^{1,2}_{2,2}(z | 1, 1; 1, 0) = ln(1 + z) (double pole structure, p = q).
    for &z in &[0.001, 0.2, 0.9, 1.0, 4.0, 100.0] {
        let v = meijer_g(1, 2, &[1.0, 1.0], &[1.0, 0.0], z).unwrap();
        let e = z.ln_1p();
        assert!(close(v, e, 1e-13), "z={z}: {v} vs {e} ({:e})", (v - e) / e);
    }
}

#[test]
fn elementary_bessel_k_half() {
    // G^{2,0}_{0,2}(z | −; 1/2, 0) = √π e^{−2√z} (2 z^{1/4} K_{1/2}(2√z)).
    for &z in &[1e-4, 0.1, 1.0, 5.0, 40.0, 400.0] {
        let v = meijer_g(2, 0, &[], &[0.5, 0.0], z).unwrap();
        let e = PI.sqrt() * (-2.0 * z.sqrt()).exp();
        assert!(close(v, e, 1e-13), "z={z}: {v} vs {e} ({:e})", (v - e) / e);
    }
}

#[test]
fn elementary_slater_fallback() {
    // G^{1,0}_{0,2}(z | −; 1/2, 0) = sin(2√z)/√π: c* = 0, evaluated by Slater's series.
    let g = MeijerG::new(1, 0, &[], &[0.5, 0.0]).unwrap();
    assert_eq!(g.method(), Method::Slater);
    for &z in &[1e-4, 0.1, 1.0, 2.0, 5.0] {
        let v = g.eval(z).unwrap();
        let e = (2.0 * z.sqrt()).sin() / PI.sqrt();
        assert!(
            (v - e).abs() < 1e-13 * e.abs().max(1e-2),
            "z={z}: {v} vs {e}"
        );
    }
}

#[test]
fn paper_g_functions_use_mellin_barnes() {
    let t = 1.0 / 3.0;
    let s = 1.0 / 6.0;
    let g = MeijerG::new(
        4,
        1,
        &[5.0 * s, s, 0.5],
        &[7.0 * t, 2.0 * t, t, 0.0, 17.0 * s],
    )
    .unwrap();
    assert_eq!(g.method(), Method::MellinBarnes);
    assert_eq!(g.c_star(), 1.0);
    // The b's differ by integers (7/3 − 1/3 = 2): Slater's series is degenerate there.
    assert!(meijer_g_slater(
        4,
        1,
        &[5.0 * s, s, 0.5],
        &[7.0 * t, 2.0 * t, t, 0.0, 17.0 * s],
        1.0
    )
    .is_err());
}

#[test]
fn mpmath_reference_values() {
    let fx: serde_json::Value =
        serde_json::from_str(include_str!("../fixtures/analytic/reference.json")).unwrap();
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for e in fx["meijer"].as_array().unwrap() {
        let m = e["m"].as_u64().unwrap() as usize;
        let n = e["n"].as_u64().unwrap() as usize;
        let a: Vec<f64> = e["a"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let b: Vec<f64> = e["b"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let z = e["z"].as_f64().unwrap();
        let name = e["name"].as_str().unwrap();
        let g = MeijerG::new(m, n, &a, &b).unwrap();
        let v = g.eval_scaled(z).unwrap();
        let sign = e["sign"].as_i64().unwrap();
        if sign == 0 {
            continue;
        }
        let ln_ref = e["ln_abs"].as_f64().unwrap();
        assert_eq!(v.mantissa.signum() as i64, sign, "{name} z={z}: sign");
        // Relative error of the value = error of its logarithm.
        let err = (v.ln_abs() - ln_ref).abs();
        let tol = 1e-12 * ln_ref.abs().max(1.0);
        assert!(
            err < tol,
            "{name} z={z}: ln|G| = {} vs {ln_ref} (Δ = {err:e})",
            v.ln_abs()
        );
        worst = worst.max(err / ln_ref.abs().max(1.0));
        count += 1;
    }
    assert!(count > 100, "only {count} reference values");
    eprintln!("Meijer G: {count} mpmath values, worst relative error {worst:e}");
}

#[test]
fn slater_matches_mellin_barnes_for_generic_parameters() {
    let cases: [(usize, usize, Vec<f64>, Vec<f64>); 4] = [
        (2, 1, vec![0.3, 0.8], vec![0.1, 0.45, -0.2]),
        (3, 0, vec![1.2], vec![0.1, 0.35, 0.7]),
        (4, 0, vec![0.45], vec![0.05, 0.3, 0.6, 0.85]),
        // A perturbation of the paper's f(r) parameters (b's no longer integer-spaced).
        (
            4,
            1,
            vec![5.0 / 6.0, 1.0 / 6.0, 0.5],
            vec![7.0 / 3.0 + 0.1, 2.0 / 3.0, 1.0 / 3.0, 0.0, 17.0 / 6.0],
        ),
    ];
    for (m, n, a, b) in cases.iter() {
        for &z in &[0.05, 0.4, 1.0, 3.0] {
            let mb = MeijerG::new(*m, *n, a, b).unwrap().eval(z).unwrap();
            let sl = meijer_g_slater(*m, *n, a, b, z).unwrap();
            assert!(
                close(mb, sl, 1e-11),
                "G^{m},{n} z={z}: MB {mb} vs Slater {sl}"
            );
        }
    }
}

#[test]
fn inversion_p_greater_than_q() {
    // G^{m,n}_{p,q}(z|a;b) = G^{n,m}_{q,p}(1/z|1−b;1−a).
    let (a, b) = (vec![0.1, 0.4, 0.9], vec![0.25, 0.6]);
    for &z in &[0.3, 1.0, 4.0] {
        let v = meijer_g(1, 2, &a, &b, z).unwrap();
        let a2: Vec<f64> = b.iter().map(|x| 1.0 - x).collect();
        let b2: Vec<f64> = a.iter().map(|x| 1.0 - x).collect();
        let w = meijer_g(2, 1, &a2, &b2, 1.0 / z).unwrap();
        assert!(close(v, w, 1e-14));
    }
}

#[test]
fn errors() {
    assert!(MeijerG::new(2, 0, &[], &[0.5]).is_err()); // m > q
    assert!(MeijerG::new(0, 1, &[], &[0.5]).is_err()); // n > p
    assert!(MeijerG::new(0, 0, &[1.0], &[0.5]).is_err());
    assert!(MeijerG::new(1, 0, &[], &[f64::NAN]).is_err());
    // a_1 − b_1 = 1: the left pole a_1 − 1 = b_1 meets the right pole: undefined.
    assert!(MeijerG::new(1, 1, &[1.5], &[0.5]).is_err());
    let g = MeijerG::new(1, 0, &[], &[0.5]).unwrap();
    assert!(g.eval(-1.0).is_err());
    assert!(g.eval(f64::NAN).is_err());
    assert_eq!(g.eval(0.0).unwrap(), 0.0);
    assert!(MeijerG::new(1, 0, &[], &[0.0]).unwrap().eval(0.0).is_err());
}

#[test]
fn underflow_is_carried_in_the_scale() {
    // z^b e^{−z} at z = 2000: 10^{−860}.
    let v = MeijerG::new(1, 0, &[], &[1.0])
        .unwrap()
        .eval_scaled(2000.0)
        .unwrap();
    assert_eq!(v.value(), 0.0);
    let e = 2000f64.ln() - 2000.0;
    assert!((v.ln_abs() - e).abs() < 1e-12 * e.abs());
}
