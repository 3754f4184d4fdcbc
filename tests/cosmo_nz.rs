//! N(z) between two fluxes and the photometric maximum: adaptive quadrature against closed
//! forms and mpmath references, analytic against numeric z_pos-max for the three LFs.

use vorocosm::cosmo::lf::{LfShape, LuminosityFunction};
use vorocosm::cosmo::nz::{self, NzParams};
use vorocosm::cosmo::photometry::flux_from_apparent;
use vorocosm::cosmo::Cosmology;

fn reference() -> serde_json::Value {
    serde_json::from_str(include_str!("../fixtures/cosmo/reference.json")).unwrap()
}

fn lf_by_name(name: &str) -> LuminosityFunction {
    match name {
        "schechter_2dfgrs" => LuminosityFunction::schechter_2dfgrs(),
        "ml_2dfgrs" => LuminosityFunction::mass_luminosity_2dfgrs(),
        "gengamma_test" => LuminosityFunction::new(
            LfShape::GeneralizedGamma { c: 2.3, k: 0.6 },
            -20.3,
            0.01,
            5.33,
        )
        .unwrap(),
        other => panic!("unknown LF {other}"),
    }
}

fn three_lfs() -> Vec<LuminosityFunction> {
    vec![
        LuminosityFunction::schechter_2dfgrs(),
        LuminosityFunction::mass_luminosity_2dfgrs(),
        LuminosityFunction::generalized_gamma_2dfgrs(),
        lf_by_name("gengamma_test"),
    ]
}

#[test]
fn quadrature_matches_mpmath_reference_to_1e8() {
    let r = reference();
    let (mut worst_q, mut worst_c, mut compared) = (0.0f64, 0.0f64, 0);
    for h in [0.623, 1.0] {
        let c = Cosmology::euclidean(h).unwrap();
        for e in r["nz"].as_array().unwrap() {
            let lf = lf_by_name(e["lf"].as_str().unwrap());
            let f_min = flux_from_apparent(e["mag_max"].as_f64().unwrap(), 5.33);
            let f_max = flux_from_apparent(e["mag_min"].as_f64().unwrap(), 5.33);
            let z = e["z"].as_f64().unwrap();
            let want = e["n"].as_f64().unwrap();
            let got = nz::n_z(&lf, z, f_min, f_max, &c).unwrap();
            let closed = nz::n_z_closed_form(&lf, z, f_min, f_max, &c).unwrap();
            // Values below 1e-200 are near underflow: compare only meaningful ones.
            if want > 1e-200 {
                compared += 1;
                worst_q = worst_q.max((got / want - 1.0).abs());
                worst_c = worst_c.max((closed / want - 1.0).abs());
                assert!((got / want - 1.0).abs() < 1e-8, "{e}: quad {got} vs {want}");
                assert!(
                    (closed / want - 1.0).abs() < 1e-10,
                    "{e}: closed {closed} vs {want}"
                );
            }
        }
    }
    assert!(compared >= 60, "{compared}");
    println!(
        "N(z) vs mpmath over {compared} cases: quadrature {worst_q:e}, closed form {worst_c:e}"
    );
}

#[test]
fn quadrature_matches_closed_form_over_wide_bands() {
    let c = Cosmology::euclidean(0.623).unwrap();
    for lf in three_lfs() {
        for (m1, m2) in [(14.0, 19.45), (10.0, 12.0), (15.27, 15.65)] {
            let f_min = flux_from_apparent(m2, 5.33);
            let f_max = flux_from_apparent(m1, 5.33);
            for z in [0.001, 0.02, 0.05, 0.1, 0.3] {
                let q = nz::n_z(&lf, z, f_min, f_max, &c).unwrap();
                let e = nz::n_z_closed_form(&lf, z, f_min, f_max, &c).unwrap();
                if e > 1e-200 {
                    assert!(
                        (q / e - 1.0).abs() < 1e-8,
                        "{lf:?} {m1}-{m2} z={z}: {q} vs {e}"
                    );
                }
            }
        }
    }
}

#[test]
fn analytic_and_numeric_maximum_agree_at_fixed_flux() {
    let mut worst = 0.0f64;
    for h in [0.623, 1.0] {
        let c = Cosmology::euclidean(h).unwrap();
        for lf in three_lfs() {
            for m in [13.0, 15.46, 17.585, 19.45] {
                let f = flux_from_apparent(m, lf.msun);
                let za = nz::z_pos_max_analytic(&lf, f, &c).unwrap();
                let zn = nz::z_pos_max_numeric_at_flux(&lf, f, 4.0 * za, 400, &c).unwrap();
                let rel = ((zn - za) / za).abs();
                worst = worst.max(rel);
                assert!(rel < 1e-6, "{lf:?} m={m}: numeric {zn} analytic {za}");
            }
        }
    }
    println!("largest relative difference numeric vs analytic z_pos-max: {worst:e}");
}

#[test]
fn maximum_of_a_narrow_band_converges_to_the_analytic_formula() {
    let c = Cosmology::euclidean(0.623).unwrap();
    for lf in three_lfs() {
        let f = flux_from_apparent(15.46, lf.msun);
        let za = nz::z_pos_max_analytic(&lf, f, &c).unwrap();
        let zn = nz::z_pos_max_numeric(&lf, f * (1.0 - 1e-4), f * (1.0 + 1e-4), 3.0 * za, 300, &c)
            .unwrap();
        assert!(((zn - za) / za).abs() < 1e-6, "{lf:?}: {zn} vs {za}");
    }
}

#[test]
fn band_maximum_matches_mpmath_and_lies_between_the_analytic_bounds() {
    let r = reference();
    let c = Cosmology::euclidean(0.623).unwrap();
    for e in r["zmax_band"].as_array().unwrap() {
        let lf = lf_by_name(e["lf"].as_str().unwrap());
        let p = NzParams {
            lf,
            cosmo: c,
            mag_min: e["mag_min"].as_f64().unwrap(),
            mag_max: e["mag_max"].as_f64().unwrap(),
            z_max: 1.0,
            points: 400,
        };
        let res = nz::compute_nz(&p).unwrap();
        let want = e["z_pos_max"].as_f64().unwrap();
        assert!(
            ((res.z_pos_max_numeric - want) / want).abs() < 1e-8,
            "{e}: {}",
            res.z_pos_max_numeric
        );
        assert!(res.z_pos_max_analytic_at_flux_max < res.z_pos_max_numeric);
        assert!(res.z_pos_max_numeric < res.z_pos_max_analytic_at_flux_min);
    }
}

#[test]
fn generalized_gamma_with_k_one_over_a_reproduces_the_ml_curve() {
    let c = Cosmology::euclidean(0.623).unwrap();
    let ml = LuminosityFunction::mass_luminosity_2dfgrs();
    let gg = LuminosityFunction::generalized_gamma_2dfgrs();
    let (f1, f2) = (
        flux_from_apparent(15.65, 5.33),
        flux_from_apparent(15.27, 5.33),
    );
    for z in [0.01, 0.03, 0.06] {
        let a = nz::n_z(&ml, z, f1, f2, &c).unwrap();
        let b = nz::n_z(&gg, z, f1, f2, &c).unwrap();
        assert!((a / b - 1.0).abs() < 1e-9);
    }
    let za = nz::z_pos_max_analytic(&ml, f1, &c).unwrap();
    let zb = nz::z_pos_max_analytic(&gg, f1, &c).unwrap();
    assert!((za / zb - 1.0).abs() < 1e-13);
}

#[test]
fn paper_reexpressed_forms_equal_the_zcrit_forms_except_erratum_6() {
    let c = Cosmology::euclidean(0.623).unwrap();
    let f = flux_from_apparent(15.46, 5.33);
    for lf in [
        LuminosityFunction::schechter_2dfgrs(),
        LuminosityFunction::mass_luminosity_2dfgrs(),
    ] {
        let a = nz::z_pos_max_analytic(&lf, f, &c).unwrap();
        let p = nz::z_pos_max_paper_printed(&lf, f, &c);
        assert!((a / p - 1.0).abs() < 1e-13);
    }
    let gg = lf_by_name("gengamma_test");
    let a = nz::z_pos_max_analytic(&gg, f, &c).unwrap();
    let p = nz::z_pos_max_paper_printed(&gg, f, &c);
    // Printed eq. zmax_gammagene carries an extra factor k = 0.6: off by 40 %.
    assert!((p / a - 0.6).abs() < 1e-13);
    let zn = nz::z_pos_max_numeric_at_flux(&gg, f, 4.0 * a, 400, &c).unwrap();
    assert!(((zn - a) / a).abs() < 1e-6 && ((zn - p) / p).abs() > 0.5);
}

#[test]
fn h_cancels_in_nz_and_the_maximum() {
    let a = Cosmology::euclidean(0.623).unwrap();
    let b = Cosmology::euclidean(1.0).unwrap();
    let (f1, f2) = (
        flux_from_apparent(15.65, 5.33),
        flux_from_apparent(15.27, 5.33),
    );
    for lf in three_lfs() {
        for z in [0.01, 0.034, 0.08] {
            let na = nz::n_z_closed_form(&lf, z, f1, f2, &a).unwrap();
            let nb = nz::n_z_closed_form(&lf, z, f1, f2, &b).unwrap();
            assert!((na / nb - 1.0).abs() < 1e-12);
        }
        let za = nz::z_pos_max_analytic(&lf, f1, &a).unwrap();
        let zb = nz::z_pos_max_analytic(&lf, f1, &b).unwrap();
        assert!((za / zb - 1.0).abs() < 1e-13);
    }
}

#[test]
fn bad_input_is_rejected() {
    let c = Cosmology::euclidean(1.0).unwrap();
    let lf = LuminosityFunction::schechter_2dfgrs();
    let mk = |m1: f64, m2: f64, lf: LuminosityFunction| NzParams {
        lf,
        cosmo: c,
        mag_min: m1,
        mag_max: m2,
        z_max: 0.3,
        points: 100,
    };
    assert!(nz::compute_nz(&mk(15.65, 15.27, lf)).is_err());
    assert!(nz::compute_nz(&mk(15.27, 15.27, lf)).is_err());
    let steep =
        LuminosityFunction::new(LfShape::Schechter { alpha: -2.1 }, -19.79, 0.0159, 5.33).unwrap();
    let e = nz::compute_nz(&mk(15.27, 15.65, steep))
        .unwrap_err()
        .to_string();
    assert!(e.contains("alpha"), "{e}");
    // The maximum beyond the grid is reported, not clipped.
    let mut p = mk(15.27, 15.65, lf);
    p.z_max = 0.02;
    assert!(nz::compute_nz(&p).is_err());
    assert!(nz::n_z(&lf, 0.03, 2.0, 1.0, &c).is_err());
}
