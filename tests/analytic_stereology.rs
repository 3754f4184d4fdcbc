//! Stereology curves: the Meijer-G route against mpmath and against the independent
//! quadrature of the fundamental integral; normalization, DF/SF, moments; the paper's printed
//! values (right ones reproduced, wrong ones shown wrong — see docs/errata.md).

use std::f64::consts::PI;
use std::time::Instant;
use vorocosm::analytic::quad::{integrate_with, QuadTol};
use vorocosm::analytic::stereology::*;
use vorocosm::analytic::*;
use vorocosm::stats::ks_test;

fn fixture() -> serde_json::Value {
    serde_json::from_str(include_str!("../fixtures/analytic/reference.json")).unwrap()
}

fn tol() -> QuadTol {
    QuadTol::new(0.0, 1e-13)
}

fn integral<F: Fn(f64) -> f64>(f: F, a: f64, b: f64) -> f64 {
    let breaks: Vec<f64> = (1..40).map(|i| i as f64 * 0.1).collect();
    integrate_with(f, a, b, &breaks, tol()).unwrap().value
}

fn model_of(s: &str) -> Model {
    if s == "pvt" {
        Model::Pvt
    } else {
        Model::Npvt
    }
}

#[test]
fn meijer_route_matches_mpmath() {
    let fx = fixture();
    let mut n = 0;
    for row in fx["stereology"].as_array().unwrap() {
        let model = model_of(row["model"].as_str().unwrap());
        let r = row["r"].as_f64().unwrap();
        for (key, curve) in [
            ("pdf_ln", Curve::Pdf),
            ("df_ln", Curve::Df),
            ("sf_ln", Curve::Sf),
        ] {
            let Some(e) = row[key].as_f64() else { continue };
            let direct = section_curve_meijer(model, curve, r).unwrap().ln_abs();
            let fast = section_curve_ln(model, curve, r);
            let t = 1e-12 * e.abs().max(1.0);
            assert!(
                (direct - e).abs() < t,
                "{model:?} {curve:?} r={r}: {direct} vs mpmath {e}"
            );
            assert!(
                (fast - e).abs() < 3e-12 * e.abs().max(1.0),
                "{model:?} {curve:?} r={r}: table {fast} vs {e}"
            );
            n += 1;
        }
        // mpmath's own fundamental integral agrees with its Meijer G (the paper's formula).
        if let (Some(a), Some(b)) = (row["pdf_ln"].as_f64(), row["pdf_integral_ln"].as_f64()) {
            assert!(
                (a - b).abs() < 1e-12 * a.abs().max(1.0),
                "mpmath G vs integral at r={r}"
            );
        }
    }
    assert!(n > 100);
}

#[test]
fn meijer_route_matches_quadrature_route() {
    // F = Ferenc–Neda radius (PVT) and Kiang c = 2 (NPVT): both routes agree to 1e-10
    // (required: 1e-8) from r = 1e-3 into the far tail.
    for (model, radius) in [
        (
            Model::Pvt,
            Box::new(FerencNedaRadius::new(1.0).unwrap()) as Box<dyn Distribution1D>,
        ),
        (Model::Npvt, Box::new(KiangRadius::new(2.0, 1.0).unwrap())),
    ] {
        let mut worst: f64 = 0.0;
        for i in 0..60 {
            let r = 1e-3 + 2.5 * (i as f64 / 59.0).powf(1.3);
            let f_mb = section_curve_meijer(model, Curve::Pdf, r).unwrap().ln_abs();
            let f_q = section_pdf_by_quadrature(radius.as_ref(), r).unwrap().ln();
            let s_mb = section_curve_meijer(model, Curve::Sf, r).unwrap().ln_abs();
            let s_q = section_sf_by_quadrature(radius.as_ref(), r).unwrap().1;
            let d_mb = section_curve_meijer(model, Curve::Df, r).unwrap().value();
            let d_q = section_df_by_quadrature(radius.as_ref(), r).unwrap();
            for (a, b) in [(f_mb, f_q), (s_mb, s_q)] {
                let rel = (a - b).abs() / a.abs().max(1.0);
                worst = worst.max(rel);
                assert!(rel < 1e-10, "{model:?} r={r}: MB {a} vs quadrature {b}");
            }
            assert!(
                (d_mb - d_q).abs() < 1e-10 * d_mb,
                "{model:?} r={r}: DF {d_mb} vs {d_q}"
            );
        }
        eprintln!("{model:?}: worst relative difference of the two routes {worst:e}");
    }
}

#[test]
fn normalization_df_sf_and_moments() {
    for model in [Model::Pvt, Model::Npvt] {
        for &b in &[1.0, 2.051, 34.0] {
            let d = if model == Model::Pvt {
                SectionRadius::pvt(b).unwrap()
            } else {
                SectionRadius::npvt(b).unwrap()
            };
            let hi = 4.0 * b;
            let f = |x: f64| d.pdf(x);
            let br: Vec<f64> = (1..40).map(|i| i as f64 * 0.1 * b).collect();
            let int = |a: f64, c: f64, g: &dyn Fn(f64) -> f64| {
                integrate_with(g, a, c, &br, tol()).unwrap().value
            };
            assert!(
                (int(0.0, hi, &f) - 1.0).abs() < 1e-11,
                "{model:?} b={b}: ∫f"
            );
            for &x in &[0.05 * b, 0.3 * b, 0.5 * b, 0.8 * b, 1.2 * b] {
                let c = int(0.0, x, &f);
                let s = int(x, hi, &f);
                assert!(
                    (d.cdf(x) - c).abs() < 1e-11 * c.max(1e-3),
                    "{model:?} DF({x})"
                );
                assert!(
                    (d.sf(x) - s).abs() < 1e-11 * s.max(1e-6),
                    "{model:?} SF({x}) {} vs {s}",
                    d.sf(x)
                );
                assert!((d.cdf(x) + d.sf(x) - 1.0).abs() < 1e-13);
            }
            let m = d.moments();
            let mean = int(0.0, hi, &|x| x * f(x));
            let var = int(0.0, hi, &|x| (x - mean).powi(2) * f(x));
            let mu3 = int(0.0, hi, &|x| (x - mean).powi(3) * f(x));
            let mu4 = int(0.0, hi, &|x| (x - mean).powi(4) * f(x));
            assert!((m.mean - mean).abs() < 1e-11 * mean);
            assert!((m.variance - var).abs() < 1e-10 * var);
            assert!((m.skewness - mu3 / var.powf(1.5)).abs() < 1e-9);
            assert!((m.kurtosis_pearson - mu4 / (var * var)).abs() < 1e-9);
        }
    }
    // Areas.
    let a = SectionArea::pvt();
    let fa = |x: f64| a.pdf(x);
    assert!((integral(fa, 0.0, 6.0) - 1.0).abs() < 1e-11);
    for &x in &[0.1, 0.5, 0.8586, 1.5, 2.5] {
        let c = integral(fa, 0.0, x);
        assert!((a.cdf(x) - c).abs() < 1e-11, "F_A({x})");
        assert!((a.sf(x) - (1.0 - c)).abs() < 1e-11);
    }
    let mean = integral(|x| x * fa(x), 0.0, 6.0);
    let var = integral(|x| (x - mean).powi(2) * fa(x), 0.0, 6.0);
    assert!((a.mean() - mean).abs() < 1e-11);
    assert!((a.variance() - var).abs() < 1e-11);
}

#[test]
fn moments_match_mpmath_tables() {
    let fx = fixture();
    let t = &fx["tables"];
    let check = |m: Moments, key: &str| {
        let e = &t[key];
        for (name, v) in [
            ("mean", m.mean),
            ("variance", m.variance),
            ("skewness", m.skewness),
            ("kurtosis_excess", m.kurtosis_excess),
            ("kurtosis_pearson", m.kurtosis_pearson),
        ] {
            let r = e[name].as_f64().unwrap();
            assert!(
                (v - r).abs() < 1e-11 * r.abs().max(1.0),
                "{key}.{name}: {v} vs {r}"
            );
        }
    };
    check(section_radius_moments(Model::Pvt), "pvt_radius");
    check(section_area_moments(Model::Pvt), "pvt_area");
    check(section_radius_moments(Model::Npvt), "npvt_radius");
    let g = |k: &str| t[k].as_f64().unwrap();
    assert!((pvt_mean_radius() - g("pvt_mean_radius")).abs() < 1e-15);
    assert!((pvt_k() - g("K")).abs() < 1e-14);
    assert!((npvt_mean_radius() - g("npvt_mean_radius")).abs() < 1e-15);
    assert!((SectionRadius::pvt(1.0).unwrap().mode() - g("pvt_mode")).abs() < 1e-7);
    assert!((SectionRadius::npvt(1.0).unwrap().mode() - g("npvt_mode")).abs() < 1e-7);
    assert!((SectionArea::pvt().mode() - g("pvt_area_mode")).abs() < 1e-7);
    assert!((Model::Pvt.pdf_slope_at_zero() - g("pvt_f_slope_0")).abs() < 1e-13);
    assert!((SectionArea::pvt().pdf_at_zero() - g("pvt_fA_0")).abs() < 1e-14);
}

/// Rounds to `d` decimals.
fn round(x: f64, d: i32) -> f64 {
    let p = 10f64.powi(d);
    (x * p).round() / p
}

/// Truncates to `d` decimals (the paper often truncates).
fn trunc(x: f64, d: i32) -> f64 {
    let p = 10f64.powi(d);
    (x * p).trunc() / p
}

#[test]
fn paper_table_parameters_pvt() {
    // Table table_parameters: mean 0.4874, variance 0.02475, mode 0.553, skewness −.5229,
    // kurtosis −.1115 (excess). Ours: 0.487461, 0.0247589, 0.553038, −0.522827, −0.111415.
    let m = section_radius_moments(Model::Pvt);
    assert_eq!(trunc(m.mean, 4), 0.4874);
    assert_eq!(trunc(m.variance, 5), 0.02475);
    assert_eq!(round(SectionRadius::pvt(1.0).unwrap().mode(), 3), 0.553);
    assert_eq!(round(m.skewness, 4), -0.5228); // printed −.5229: off by 1 in the last digit
    assert!((m.skewness + 0.5229).abs() < 1.5e-4);
    assert_eq!(round(m.kurtosis_excess, 4), -0.1114); // printed −.1115 (excess kurtosis)
    assert!((m.kurtosis_excess + 0.1115).abs() < 1.5e-4);
    // Near 0: f(r) ~ 2.7855 r.
    assert_eq!(round(Model::Pvt.pdf_slope_at_zero(), 4), 2.7855);
    // Table table_parameters_twob: b = 2.051 → mean 1., variance 0.104, mode 1.134;
    // b = 34 → 16.57, 28.62, 18.80.
    let d = SectionRadius::pvt(2.051).unwrap();
    assert_eq!(round(d.mean(), 3), 1.0);
    assert_eq!(round(d.variance(), 3), 0.104);
    assert_eq!(round(d.mode(), 3), 1.134);
    let d = SectionRadius::pvt(34.0).unwrap();
    assert_eq!(round(d.mean(), 2), 16.57);
    assert_eq!(round(d.variance(), 2), 28.62);
    assert_eq!(round(d.mode(), 2), 18.80);
    // b = 2.0514 is the unit-mean scale (Table tablechisquare).
    assert_eq!(round(SectionRadius::unit_mean_b(Model::Pvt), 4), 2.0514);
}

#[test]
fn paper_table_parameters_area() {
    // Table table_parameters_area: 0.824, 0.204, 0.858, 0.278, −0.337; f_A(0) = 0.443.
    let m = section_area_moments(Model::Pvt);
    assert_eq!(round(m.mean, 3), 0.824);
    assert_eq!(round(m.variance, 3), 0.204);
    assert_eq!(trunc(SectionArea::pvt().mode(), 3), 0.858); // 0.85858 (truncated)
    assert_eq!(trunc(m.skewness, 3), 0.278); // 0.27858
    assert!((m.kurtosis_excess + 0.337).abs() < 1.5e-3); // −0.33620 (printed −0.337)
    assert_eq!(round(SectionArea::pvt().pdf_at_zero(), 3), 0.443);
}

#[test]
fn series_near_one_has_a_constant_term() {
    // Erratum 7: f(r) ≈ f(1) − 0.006 (r − 1) + 0.136 (r − 1)² with f(1) = 1.168e-4.
    let fx = fixture();
    let t = &fx["tables"];
    let d = SectionRadius::pvt(1.0).unwrap();
    let f1 = d.pdf(1.0);
    assert!((f1 - t["pvt_f_at_1"].as_f64().unwrap()).abs() < 1e-13);
    assert_eq!(round(f1 * 1e4, 2), 1.17);
    let h = 1e-4;
    let d1 = (d.pdf(1.0 + h) - d.pdf(1.0 - h)) / (2.0 * h);
    let d2 = (d.pdf(1.0 + h) - 2.0 * f1 + d.pdf(1.0 - h)) / (h * h) / 2.0;
    assert!((d1 - t["pvt_f_prime_at_1"].as_f64().unwrap()).abs() < 1e-6);
    assert!((d2 - t["pvt_f_second_half_at_1"].as_f64().unwrap()).abs() < 1e-5);
    assert_eq!(round(d1, 3), -0.006);
    assert_eq!(round(d2, 3), 0.136);
}

#[test]
fn printed_constants_errata_1_and_2() {
    let k = pvt_k();
    // K = 1.648566 (printed 1.6485); f_A's 0.549 is K/3; SF(x,b)'s 0.01831 is K/90.
    assert_eq!(round(k, 6), 1.648566);
    assert_eq!(trunc(k, 4), 1.6485);
    assert_eq!(round(k / 3.0, 3), 0.550); // printed 0.549 (truncated 0.54952)
    assert_eq!(trunc(k / 3.0, 3), 0.549);
    assert_eq!(round(k / 90.0, 5), 0.01832); // printed 0.01831 (truncated 0.0183174)
    assert_eq!(trunc(k / 90.0, 5), 0.01831);
    // Erratum 1: with the printed 0.018, F_A(∞) = 0.018·90/K = 0.9827 instead of 1.
    let fa_inf_printed = 0.018 * 90.0 / k;
    assert_eq!(round(fa_inf_printed, 3), 0.983);
    assert!((SectionArea::pvt().cdf(8.0) - 1.0).abs() < 1e-15);
    assert!((SectionArea::pvt().cdf(5.0) + SectionArea::pvt().sf(5.0) - 1.0).abs() < 1e-15);
    // Erratum 2: NPVT coefficients 2/⟨R⟩_K = 3.411583 (printed 3.4148) and
    // 1/(6⟨R⟩_K) = 0.2842986 (printed 0.2845).
    let rk = npvt_mean_radius();
    assert_eq!(round(rk, 7), 0.5862381);
    assert_eq!(round(2.0 / rk, 6), 3.411583);
    assert_eq!(round(1.0 / (6.0 * rk), 7), 0.2842986);
    // 3.4148 normalizes f(r)_NPVTK on [0, 1] instead of [0, ∞).
    let d = SectionRadius::npvt(1.0).unwrap();
    let mass01 = d.cdf(1.0);
    assert!((mass01 - fixture()["tables"]["npvt_mass_on_0_1"].as_f64().unwrap()).abs() < 1e-12);
    assert_eq!(round(2.0 / rk / mass01, 4), 3.4148);
    // With the printed 0.2845 the SF goes negative: SF = 1 − (0.2845/0.2842986)·DF.
    let sf_printed = |x: f64| 1.0 - 0.2845 / (1.0 / (6.0 * rk)) * d.cdf(x);
    assert!(sf_printed(2.0) < 0.0);
    assert_eq!(round(sf_printed(2.0), 5), -0.00071);
    assert!(d.sf(2.0) > 0.0);
}

#[test]
fn npvt_moments_full_support_and_the_printed_table() {
    // Erratum 3: the printed 0.488, 0.0323, 0.517, −.114, 2.614 were computed on [0, 1]
    // (Pearson kurtosis). Full support: 0.48867, 0.032685, 0.51704, −0.09292, 2.6622 (Pearson)
    // = −0.3378 excess.
    let fx = fixture();
    let t = &fx["tables"];
    let m = section_radius_moments(Model::Npvt);
    assert_eq!(round(m.mean, 3), 0.489);
    assert_eq!(round(m.variance, 4), 0.0327);
    assert_eq!(round(SectionRadius::npvt(1.0).unwrap().mode(), 3), 0.517);
    assert_eq!(round(m.skewness, 3), -0.093);
    assert_eq!(round(m.kurtosis_pearson, 3), 2.662);
    // On [0, 1], renormalized: 0.48815, 0.032424, −0.11316, 2.6200 (close to the printed values).
    let d = SectionRadius::npvt(1.0).unwrap();
    let mass = d.cdf(1.0);
    let mo: Vec<f64> = (1..=4)
        .map(|k| integral(|x| x.powi(k) * d.pdf(x), 0.0, 1.0) / mass)
        .collect();
    let m01 = Moments::from_raw(mo[0], mo[1], mo[2], mo[3]);
    let r = &t["npvt_radius_on_0_1_renormalized"];
    assert!((m01.mean - r["mean"].as_f64().unwrap()).abs() < 1e-11);
    assert!((m01.variance - r["variance"].as_f64().unwrap()).abs() < 1e-11);
    assert!((m01.skewness - r["skewness"].as_f64().unwrap()).abs() < 1e-9);
    assert!((m01.kurtosis_pearson - r["kurtosis_pearson"].as_f64().unwrap()).abs() < 1e-9);
    assert_eq!(round(m01.mean, 3), 0.488);
    assert!((m01.variance - 0.0323).abs() < 2e-4);
    assert!((m01.skewness + 0.114).abs() < 1e-3);
    assert!((m01.kurtosis_pearson - 2.614).abs() < 0.01);
}

#[test]
fn section_variates_pass_ks() {
    let d = SectionRadius::pvt(1.0).unwrap();
    let xs = d.sample_n(3000, 11);
    let ks = ks_test(&xs, &d).unwrap();
    assert!(ks.p_value > 0.01, "pvt radius KS p = {}", ks.p_value);
    let d = SectionRadius::npvt(2.0).unwrap();
    let xs = d.sample_n(3000, 12);
    let ks = ks_test(&xs, &d).unwrap();
    assert!(ks.p_value > 0.01, "npvt radius KS p = {}", ks.p_value);
    let a = SectionArea::pvt();
    let xs = a.sample_n(3000, 13);
    let ks = ks_test(&xs, &a).unwrap();
    assert!(ks.p_value > 0.01, "area KS p = {}", ks.p_value);
    // The DF of the area is that of π r² with r ~ f(r).
    for &x in &[0.2, 0.8, 1.6] {
        let r = (x / PI).sqrt();
        assert!((a.cdf(x) - SectionRadius::pvt(1.0).unwrap().cdf(r)).abs() < 1e-15);
    }
}

#[test]
fn curve_evaluation_is_fast() {
    let d = SectionRadius::pvt(2.0514).unwrap();
    let a = SectionArea::pvt();
    let _ = (d.pdf(1.0), d.cdf(1.0), d.sf(1.0), a.pdf(1.0), a.cdf(1.0)); // build the tables
    let t = Instant::now();
    let mut s = 0.0;
    for i in 0..100 {
        let x = 0.03 * i as f64;
        s += d.pdf(x) + d.cdf(x) + d.sf(x) + a.pdf(x) + a.cdf(x);
    }
    let dt = t.elapsed();
    assert!(s.is_finite());
    assert!(dt.as_secs_f64() < 0.005, "100 bins × 5 curves took {dt:?}");
}
