//! The paper's distributions: normalization, DF/SF against the integral of the PDF, moments
//! against numerical integration and the paper's printed formulas, variates against their own
//! DF (KS), far tails (Eridanus).

use std::f64::consts::PI;
use vorocosm::analytic::quad::{integrate_with, QuadTol};
use vorocosm::analytic::special::ln_gamma;
use vorocosm::analytic::*;
use vorocosm::stats::ks_test;

fn tol() -> QuadTol {
    QuadTol::new(0.0, 1e-13)
}

/// ∫_a^b f over the distribution's bulk, with breakpoints at its quantiles.
fn integral<D: Distribution1D, F: Fn(f64) -> f64>(d: &D, f: F, a: f64, b: f64) -> f64 {
    let qs: Vec<f64> = [1e-6, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0 - 1e-6]
        .iter()
        .map(|&p| d.quantile(p))
        .collect();
    integrate_with(f, a, b, &qs, tol()).unwrap().value
}

/// Upper end beyond which the density is negligible (SF < 1e-40).
fn top<D: Distribution1D>(d: &D) -> f64 {
    d.quantile_sf(1e-40)
}

fn check_distribution<D: Distribution1D>(name: &str, d: &D) {
    let (lo, _) = d.support();
    let hi = top(d);
    // Normalization.
    let total = integral(d, |x| d.pdf(x), lo, hi);
    assert!((total - 1.0).abs() < 1e-10, "{name}: ∫pdf = {total}");
    // DF and SF against the integral of the PDF, at quantiles 0.001 … 0.999.
    for &p in &[1e-3, 0.05, 0.2, 0.5, 0.8, 0.95, 0.999] {
        let x = d.quantile(p);
        let cdf_num = integral(d, |t| d.pdf(t), lo, x);
        let sf_num = integral(d, |t| d.pdf(t), x, hi);
        assert!(
            (d.cdf(x) - cdf_num).abs() < 1e-10 * cdf_num.max(1e-3),
            "{name}: cdf({x}) = {} vs ∫ = {cdf_num}",
            d.cdf(x)
        );
        assert!(
            (d.sf(x) - sf_num).abs() < 1e-10 * sf_num.max(1e-3),
            "{name}: sf({x}) = {} vs ∫ = {sf_num}",
            d.sf(x)
        );
        assert!(
            (d.cdf(x) + d.sf(x) - 1.0).abs() < 1e-14,
            "{name}: cdf + sf ≠ 1 at {x}"
        );
        assert!(
            (d.cdf(x) - p).abs() < 1e-12 * p.max(1e-3),
            "{name}: quantile round trip at p = {p}"
        );
        assert!((d.ln_sf(x) - d.sf(x).ln()).abs() < 1e-12, "{name}: ln_sf");
    }
    // Upper-tail quantile and SF in the far tail (no cancellation).
    for &q in &[1e-8, 1e-20, 1e-100] {
        let x = d.quantile_sf(q);
        assert!(
            (d.sf(x) / q - 1.0).abs() < 1e-10,
            "{name}: sf(quantile_sf({q})) = {}",
            d.sf(x)
        );
    }
    // Moments against numerical integration.
    let mean = integral(d, |x| x * d.pdf(x), lo, hi);
    let var = integral(d, |x| (x - mean) * (x - mean) * d.pdf(x), lo, hi);
    assert!(
        (d.mean() - mean).abs() < 1e-10 * mean.abs().max(1e-3),
        "{name}: mean {} vs {mean}",
        d.mean()
    );
    assert!(
        (d.variance() - var).abs() < 1e-10 * var,
        "{name}: variance {} vs {var}",
        d.variance()
    );
    let m = d.moments();
    let mu3 = integral(d, |x| (x - mean).powi(3) * d.pdf(x), lo, hi);
    let mu4 = integral(d, |x| (x - mean).powi(4) * d.pdf(x), lo, hi);
    assert!(
        (m.skewness - mu3 / var.powf(1.5)).abs() < 1e-9,
        "{name}: skewness"
    );
    assert!(
        (m.kurtosis_pearson - mu4 / (var * var)).abs() < 1e-9,
        "{name}: kurtosis"
    );
    assert!((m.kurtosis_pearson - m.kurtosis_excess - 3.0).abs() < 1e-15);
    // Mode: maximum of the density.
    let mo = d.mode();
    let h = 1e-4 * d.variance().sqrt();
    assert!(
        d.pdf(mo) >= d.pdf(mo + h) && d.pdf(mo) >= d.pdf((mo - h).max(lo)),
        "{name}: mode"
    );
    // Variates: KS against the own DF (fixed seed: deterministic).
    let xs = d.sample_n(4000, 20_260_213);
    let ks = ks_test(&xs, d).unwrap();
    assert!(
        ks.p_value > 0.01,
        "{name}: KS d_max = {}, p = {}",
        ks.d_max,
        ks.p_value
    );
    assert!(
        ks.d_max < 1.63 / (4000f64).sqrt(),
        "{name}: KS d_max = {}",
        ks.d_max
    );
    // Reproducible.
    assert_eq!(xs, d.sample_n(4000, 20_260_213));
}

#[test]
fn kiang() {
    for &c in &[0.7, 2.0, 4.0, 5.0, 6.0, 2.07, 5.8] {
        let d = Kiang::new(c).unwrap();
        check_distribution(&format!("kiang c={c}"), &d);
        assert!((d.mean() - 1.0).abs() < 1e-14);
        assert!((d.variance() - 1.0 / c).abs() < 1e-14);
        // The paper's formula H(x;c) = c/Γ(c) (cx)^{c−1} e^{−cx}.
        for &x in &[0.1, 0.9, 2.5] {
            let paper = c / ln_gamma(c).exp() * (c * x).powf(c - 1.0) * (-c * x).exp();
            assert!((d.pdf(x) - paper).abs() < 1e-13 * paper);
        }
    }
    // H(x; d) with c = 2d.
    let a = Kiang::from_dimension(2.75).unwrap();
    assert_eq!(a.c, 5.5);
    assert!(Kiang::new(0.0).is_err() && Kiang::new(-1.0).is_err() && Kiang::new(f64::NAN).is_err());
    assert!(Kiang::from_dimension(0.0).is_err());
}

#[test]
fn generalized_gamma() {
    for &(a, b, c) in &[
        (2.0f64, 1.5f64, 1.0f64),
        (3.5, 0.7, 2.2),
        (0.8, 2.0, 0.6),
        (10.0, 3.0, 3.0),
    ] {
        let d = GenGamma::new(a, b, c).unwrap();
        check_distribution(&format!("gengamma {a} {b} {c}"), &d);
        assert!((d.mean() - d.paper_mean()).abs() < 1e-13 * d.mean());
        assert!((d.variance() - d.paper_variance()).abs() < 1e-12 * d.variance());
        // The paper's density c b^{a/c}/Γ(a/c) x^{a−1} e^{−b x^c}.
        for &x in &[0.3f64, 1.0, 1.7] {
            let paper = c * b.powf(a / c) / ln_gamma(a / c).exp()
                * x.powf(a - 1.0)
                * (-b * x.powf(c)).exp();
            assert!((d.pdf(x) - paper).abs() < 1e-13 * paper);
        }
    }
    assert!(GenGamma::new(1.0, 0.0, 1.0).is_err());
}

#[test]
fn generalized_gamma_four_parameters() {
    for &(loc, scale, c, k) in &[
        (0.0f64, 1.0f64, 1.3f64, 0.9f64),
        (0.0, 2.5, 0.6, 1.8),
        (1.5, 0.8, 2.0, 1.2),
    ] {
        let d = GenGamma4::new(loc, scale, c, k).unwrap();
        check_distribution(&format!("gengamma4 {loc} {scale} {c} {k}"), &d);
        // Evans' form k((x−a)/b)^{ck−1} e^{−((x−a)/b)^k}/(bΓ(c)).
        for &x in &[loc + 0.2, loc + 1.0, loc + 3.0] {
            let u = (x - loc) / scale;
            let paper = k * u.powf(c * k - 1.0) * (-u.powf(k)).exp() / (scale * ln_gamma(c).exp());
            assert!((d.pdf(x) - paper).abs() < 1e-13 * paper);
        }
        // Mean a + bΓ(c + 1/k)/Γ(c) (eq. lmedio4), mode a + b((ck−1)/k)^{1/k} (eq. mode4).
        let mean = loc + scale * (ln_gamma(c + 1.0 / k) - ln_gamma(c)).exp();
        assert!((d.mean() - mean).abs() < 1e-13 * mean.abs().max(1.0));
        if c * k > 1.0 {
            let mode = loc + scale * ((c * k - 1.0) / k).powf(1.0 / k);
            assert!((d.mode() - mode).abs() < 1e-12 * mode);
        }
    }
    // With a = 0 the LF form is the three-parameter one with a' = ck, b' = b^{−k}, c' = k.
    let d4 = GenGamma4::new(0.0, 2.5, 0.6, 1.8).unwrap();
    let d3 = d4.to_gengamma3().unwrap();
    for &x in &[0.1, 1.0, 4.0] {
        assert!((d4.pdf(x) - d3.pdf(x)).abs() < 1e-13 * d3.pdf(x));
        assert!((d4.sf(x) - d3.sf(x)).abs() < 1e-13 * d3.sf(x));
    }
}

#[test]
fn ferenc_neda() {
    for &d in &[1.0, 2.0, 3.0, 3.53] {
        let f = FerencNeda::new(d).unwrap();
        check_distribution(&format!("fn d={d}"), &f);
        assert!((f.mean() - 1.0).abs() < 1e-14);
        assert!((f.variance() - 2.0 / (3.0 * d + 1.0)).abs() < 1e-14);
        // The paper's constant C and density C x^{(3d−1)/2} e^{−(3d+1)x/2}.
        for &x in &[0.2f64, 1.0, 2.2] {
            let paper = f.paper_constant()
                * x.powf((3.0 * d - 1.0) / 2.0)
                * (-(3.0 * d + 1.0) * x / 2.0).exp();
            assert!((f.pdf(x) - paper).abs() < 1e-13 * paper, "d={d} x={x}");
        }
    }
    // The closed-form SF for d = 3 (eq. survivalfn3) is right.
    let f = FerencNeda::new(3.0).unwrap();
    for &x in &[0.01, 0.5, 1.0, 3.0, 10.0, 60.0] {
        let p = FerencNeda::paper_sf_d3(x);
        assert!((f.sf(x) - p).abs() < 1e-13 * p, "x={x}: {} vs {p}", f.sf(x));
    }
    assert!(FerencNeda::new(0.0).is_err() && FerencNeda::new(-2.0).is_err());
}

#[test]
fn exponential() {
    for &b in &[0.5, 1.0, 7.0] {
        let e = Exponential::new(b).unwrap();
        check_distribution(&format!("exp b={b}"), &e);
        assert!((e.sf(2.0) - (-2.0 / b).exp()).abs() < 1e-15);
        assert!((e.mean() - b).abs() < 1e-14 * b);
    }
}

#[test]
fn kiang_radius() {
    for &(c, rho) in &[(5.0, 1.0), (1.768, 31.33), (2.0, 1.0), (1.3, 31.5)] {
        let d = KiangRadius::new(c, rho).unwrap();
        check_distribution(&format!("kiang radius c={c} rho={rho}"), &d);
        // The paper's formulas of mean, variance, skewness.
        assert!((d.mean() - d.paper_mean()).abs() < 1e-13 * d.mean());
        assert!((d.variance() - d.paper_variance()).abs() < 1e-11 * d.variance());
        assert!((d.moments().skewness - d.paper_skewness()).abs() < 1e-10);
        // The paper's H_R formula, and S_KR = Γ(c, (4/3)cπ(R/ρ)³)/Γ(c).
        for &r in &[0.3 * rho, 0.6 * rho, 0.9 * rho] {
            let u = 4.0 / 3.0 * c * PI * r.powi(3) / rho.powi(3);
            let paper = 4.0 * c * u.powf(c - 1.0) * (-u).exp() * PI * r * r
                / (ln_gamma(c).exp() * rho.powi(3));
            assert!((d.pdf(r) - paper).abs() < 1e-13 * paper);
            let k = Kiang::new(c).unwrap();
            assert!((d.sf(r) - k.sf(4.0 / 3.0 * PI * (r / rho).powi(3))).abs() < 1e-14);
        }
    }
    assert!(KiangRadius::new(2.0, 0.0).is_err());
}

#[test]
fn ferenc_neda_radius() {
    let d = FerencNedaRadius::new(1.0).unwrap();
    check_distribution("fn radius", &d);
    // Mean 0.6065879 (paper: 0.6 ρ, 0.6065) and variance 0.0085329 (paper: 0.0085, 0.00853).
    assert!((d.mean() - 0.606_587_904_932_684_5).abs() < 1e-14);
    assert!((d.variance() - 0.008_532_875_040_300_836).abs() < 1e-15);
    for &rho in &[1.0, 13.0] {
        let d = FerencNedaRadius::new(rho).unwrap();
        for &r in &[0.2 * rho, 0.6 * rho, 1.0 * rho, 1.6 * rho] {
            // The printed density and the printed closed-form SF (eq. rumenir, survivalfn3r).
            assert!(
                (d.pdf(r) - d.paper_pdf(r)).abs() < 1e-12 * d.pdf(r),
                "pdf r={r}"
            );
            assert!(
                (d.sf(r) - d.paper_sf(r)).abs() < 1e-12 * d.sf(r),
                "sf r={r}"
            );
        }
    }
}

#[test]
fn kiang_radius23_and_the_printed_survival_function() {
    for &(c, rho) in &[(2.25, 13.0), (2.07, 1.0), (4.0, 1.0)] {
        let d = KiangRadius23::new(c, rho).unwrap();
        check_distribution(&format!("kiang radius23 c={c}"), &d);
        assert!((d.mean() - d.paper_mean()).abs() < 1e-13 * d.mean());
        assert!((d.variance() - d.paper_variance()).abs() < 1e-11 * d.variance());
        for &r in &[0.2 * rho, 0.5 * rho, 0.8 * rho] {
            let u = c * PI * r * r / (rho * rho);
            let paper =
                2.0 * c * u.powf(c - 1.0) * (-u).exp() * PI * r / (ln_gamma(c).exp() * rho * rho);
            assert!((d.pdf(r) - paper).abs() < 1e-13 * paper);
            // Erratum 4: the printed SF (argument 2cπR²/ρ²) is not 1 − DF; the corrected one is.
            let printed = d.paper_sf_as_printed(r);
            assert!((printed - d.sf(r)).abs() > 1e-3, "r={r}");
            let sf_num = integrate_with(|t| d.pdf(t), r, 20.0 * rho, &[rho], tol())
                .unwrap()
                .value;
            assert!((d.sf(r) - sf_num).abs() < 1e-11);
        }
    }
}

#[test]
fn exp_radius23() {
    for &rho in &[1.0, 7.0] {
        let d = ExpRadius23::new(rho).unwrap();
        check_distribution(&format!("exp radius23 rho={rho}"), &d);
        // Paper: mean π^{3/2}/(2ρ²(π/ρ²)^{3/2}) = ρ/2, variance ρ²(4 − π)/(4π), S_ER23 = e^{−πR²/ρ²}.
        let paper_mean = PI.powf(1.5) / (2.0 * rho * rho * (PI / (rho * rho)).powf(1.5));
        assert!((d.mean() - paper_mean).abs() < 1e-14 * rho);
        assert!((d.variance() - rho * rho * (4.0 - PI) / (4.0 * PI)).abs() < 1e-13 * rho * rho);
        let r = 0.7 * rho;
        assert!((d.sf(r) - (-PI * r * r / (rho * rho)).exp()).abs() < 1e-15);
        assert!(
            (d.pdf(r) - 2.0 * PI * r * (-PI * r * r / (rho * rho)).exp() / (rho * rho)).abs()
                < 1e-14
        );
    }
}

#[test]
fn npvt_radius_table_statkiangvarc() {
    // Paper: b = 31.33, c = 1.768: mean 18.23, variance 23.31, std 4.82, skewness 0.072,
    // kurtosis −0.162 (values truncated, not rounded: 23.3158 → 23.31, 4.8287 → 4.82).
    let d = KiangRadius::new(1.768, 31.33).unwrap();
    let m = d.moments();
    assert_eq!((m.mean * 100.0).floor() / 100.0, 18.22); // 18.2299…, printed 18.23 (rounded)
    assert!((m.mean - 18.23).abs() < 0.005);
    assert!((m.variance - 23.31).abs() < 0.01);
    assert!((m.std_dev - 4.82).abs() < 0.01);
    assert!((m.skewness - 0.072).abs() < 0.0005);
    assert!((m.kurtosis_excess - (-0.162)).abs() < 0.001);
}

#[test]
fn truncated_sampling_lower_bound() {
    // The paper draws NPVT radii with R ≥ 10 (c = 1.3, b = 31.5) by inversion.
    let d = KiangRadius::new(1.3, 31.5).unwrap();
    let xs = d.sample_truncated_n(3000, 10.0, f64::INFINITY, 7);
    assert!(xs.iter().all(|&x| x >= 10.0));
    let (s_lo, n) = (d.sf(10.0), xs.len() as f64);
    let ks = vorocosm::stats::gof::ks_test_cdf(&xs, |x| 1.0 - d.sf(x) / s_lo).unwrap();
    assert!(
        ks.p_value > 0.01,
        "truncated KS p = {} (n = {n})",
        ks.p_value
    );
    // Upper-tail truncation works on the survival side.
    let xs = d.sample_truncated_n(2000, 80.0, 120.0, 8);
    assert!(xs.iter().all(|&x| (80.0..=120.0).contains(&x)));
}

#[test]
fn eridanus_tail_probabilities() {
    let fx: serde_json::Value =
        serde_json::from_str(include_str!("../fixtures/analytic/reference.json")).unwrap();
    let e = &fx["eridanus"];
    let g = |k: &str| e[k].as_f64().unwrap();
    let fn3 = FerencNeda::new(3.0).unwrap();
    let k275 = Kiang::from_dimension(2.75).unwrap();
    // The paper's 3.2e-3 and 2.1e-3 at x = 3 are the PDFs...
    assert!((fn3.pdf(3.0) - g("fn3_pdf_3")).abs() < 1e-13 * g("fn3_pdf_3"));
    assert!((fn3.pdf(3.0) - 3.2e-3).abs() < 0.05e-3);
    assert!((k275.pdf(3.0) - 2.1e-3).abs() < 0.06e-3);
    // ...the tail probabilities are 8.57e-4 and 5.26e-4.
    assert!((fn3.sf(3.0) - g("fn3_sf_3")).abs() < 1e-13 * g("fn3_sf_3"));
    assert!((k275.sf(3.0) - g("kiang_d2_75_sf_3")).abs() < 1e-13 * g("kiang_d2_75_sf_3"));
    // 1.47e-18 is the FN PDF at the diameter ratio 300/27 ≈ 11.1.
    let x = 300.0 / 27.0;
    assert!((fn3.pdf(x) - g("fn3_pdf_11_11")).abs() < 1e-12 * g("fn3_pdf_11_11"));
    assert_eq!((fn3.pdf(x) * 1e20).floor() / 100.0, 1.47);
    // At the volume ratio (300/27)³ ≈ 1372 the probabilities underflow: ln SF.
    let v = x.powi(3);
    assert!((v - g("volume_ratio")).abs() < 1e-10 * v);
    assert_eq!(fn3.sf(v), 0.0);
    assert!((fn3.ln_sf(v) - g("fn3_ln_sf_V")).abs() < 1e-12 * g("fn3_ln_sf_V").abs());
    assert!(
        (k275.ln_sf(v) - g("kiang_d2_75_ln_sf_V")).abs() < 1e-12 * g("kiang_d2_75_ln_sf_V").abs()
    );
    assert!((fn3.ln_pdf(v) - g("fn3_ln_pdf_V")).abs() < 1e-12 * g("fn3_ln_pdf_V").abs());
    // log10 P = −2964.7 (FN d = 3) and −3260.8 (Kiang d = 2.75).
    assert!((fn3.ln_sf(v) / 10f64.ln() + 2964.735).abs() < 1e-3);
    assert!((k275.ln_sf(v) / 10f64.ln() + 3260.839).abs() < 1e-3);
}
