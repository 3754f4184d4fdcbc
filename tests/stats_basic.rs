//! Histograms, χ², Kolmogorov–Smirnov, moments and fits.

use vorocosm::analytic::*;
use vorocosm::stats::fit::{evaluate_model, ALL_MODELS};
use vorocosm::stats::gof::kolmogorov_q;
use vorocosm::stats::*;

#[test]
fn histogram_conventions() {
    let x = [0.0, 0.1, 0.25, 0.5, 0.5, 0.75, 0.99, 1.0];
    let h = Histogram::from_sample(&x, 4).unwrap();
    assert_eq!(h.edges, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    // [0, .25), [.25, .5), [.5, .75), [.75, 1] (last bin closed).
    assert_eq!(h.counts, vec![2, 1, 2, 3]);
    assert_eq!(h.n, 8);
    let dens = h.densities();
    let total: f64 = dens.iter().zip(h.widths()).map(|(d, w)| d * w).sum();
    assert!((total - 1.0).abs() < 1e-15);
    assert_eq!(h.centers()[0], 0.125);
    assert!(Histogram::from_sample(&[], 4).is_err());
    assert!(Histogram::from_sample(&x, 0).is_err());
    assert!(Histogram::from_sample(&[1.0, f64::NAN], 3).is_err());
    // Theoretical frequencies: integral rule sums to n·P(range).
    let e = Exponential::new(1.0).unwrap();
    let t = h.expected(&e, ExpectedRule::Integral);
    let s: f64 = t.iter().sum();
    assert!((s - 8.0 * e.cdf(1.0)).abs() < 1e-13);
    let tm = h.expected(&e, ExpectedRule::Midpoint);
    assert!((tm[0] - 8.0 * 0.25 * e.pdf(0.125)).abs() < 1e-15);
}

#[test]
fn chi_square_definition() {
    // χ² = Σ (T − O)²/T.
    let c = chi_square(&[10.0, 20.0, 0.0], &[12.0, 18.0, 1.0]).unwrap();
    let e = 4.0 / 12.0 + 4.0 / 18.0 + 1.0;
    assert!((c.chi2 - e).abs() < 1e-15);
    assert_eq!(c.bins, 3);
    // A bin with T = 0 and O = 0 is skipped; O > 0 with T = 0 is infinite.
    let c = chi_square(&[0.0, 5.0], &[0.0, 5.0]).unwrap();
    assert_eq!((c.chi2, c.bins), (0.0, 1));
    assert!(chi_square(&[1.0], &[0.0]).unwrap().chi2.is_infinite());
    assert!(chi_square(&[1.0], &[1.0, 2.0]).is_err());
}

#[test]
fn kolmogorov_smirnov() {
    // The Kolmogorov distribution: Q(λ) at known points.
    assert!((kolmogorov_q(1.36) - 0.0494).abs() < 2e-4);
    assert!((kolmogorov_q(1.63) - 0.0098).abs() < 2e-4);
    assert!((kolmogorov_q(0.5) - 0.9639).abs() < 2e-4);
    // Both series agree where they switch.
    assert!((kolmogorov_q(1.18 - 1e-12) - kolmogorov_q(1.18 + 1e-12)).abs() < 1e-10);
    // d_max of a tiny sample by hand: x = {0.5} against U(0,1)-like exponential DF.
    let e = Exponential::new(1.0).unwrap();
    let k = ks_test(&[0.5], &e).unwrap();
    let f = e.cdf(0.5);
    assert!((k.d_max - f.max(1.0 - f)).abs() < 1e-15);
    // Right model: small d_max; wrong model: large.
    let d = Kiang::new(4.0).unwrap();
    let xs = d.sample_n(5000, 1);
    let right = ks_test(&xs, &d).unwrap();
    let wrong = ks_test(&xs, &Exponential::new(1.0).unwrap()).unwrap();
    assert!(right.d_max < 0.02 && right.p_value > 0.01, "{right:?}");
    assert!(wrong.d_max > 0.15 && wrong.p_value < 1e-10, "{wrong:?}");
    assert!(ks_test(&[], &d).is_err());
}

#[test]
fn sample_moments_against_known_values() {
    let x = [1.0, 2.0, 3.0, 4.0, 10.0];
    let m = sample_moments(&x).unwrap();
    let mean = 4.0;
    let mu2 = (9.0 + 4.0 + 1.0 + 0.0 + 36.0) / 5.0;
    let mu3 = (-27.0 - 8.0 - 1.0 + 0.0 + 216.0) / 5.0;
    let mu4 = (81.0 + 16.0 + 1.0 + 0.0 + 1296.0) / 5.0;
    assert_eq!(m.mean, mean);
    assert!((m.variance - mu2).abs() < 1e-14);
    assert!((m.skewness - mu3 / f64::powf(mu2, 1.5)).abs() < 1e-14);
    assert!((m.kurtosis_pearson - mu4 / (mu2 * mu2)).abs() < 1e-14);
    assert!((m.kurtosis_excess - (mu4 / (mu2 * mu2) - 3.0)).abs() < 1e-14);
    // Large offset: no cancellation.
    let y: Vec<f64> = x.iter().map(|v| v + 1e9).collect();
    let my = sample_moments(&y).unwrap();
    assert!((my.variance - mu2).abs() < 1e-6);
    assert!(sample_moments(&[]).is_err());
    // A large sample of Kiang(5) approaches the model moments.
    let d = Kiang::new(5.0).unwrap();
    let m = sample_moments(&d.sample_n(200_000, 3)).unwrap();
    let mm = d.moments();
    assert!((m.mean - 1.0).abs() < 0.005 && (m.variance - 0.2).abs() < 0.005);
    assert!((m.skewness - mm.skewness).abs() < 0.03);
}

#[test]
fn fits_recover_parameters() {
    let opts = FitOptions::default();
    // Kiang c = 5.8 (2000 values): ML within a few standard errors (σ_c ≈ c/√(n/2) ≈ 0.18).
    let xs = Kiang::new(5.8).unwrap().sample_n(2000, 21);
    let r = fit_model(&xs, FitModel::Kiang, &opts).unwrap();
    assert!((r.parameters["c"] - 5.8).abs() < 0.4, "{r:?}");
    assert!((r.parameters["d"] - r.parameters["c"] / 2.0).abs() < 1e-15);
    // ML of the exponential is the sample mean.
    let xs = Exponential::new(2.5).unwrap().sample_n(3000, 22);
    let r = fit_model(&xs, FitModel::Exponential, &opts).unwrap();
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    assert!(
        (r.parameters["b"] - mean).abs() < 1e-8 * mean,
        "{r:?} vs {mean}"
    );
    // FN d = 3.53, and the Kiang ML estimate c solves ln c − ψ(c) = mean ln-mean gap.
    let xs = FerencNeda::new(3.53).unwrap().sample_n(4000, 23);
    let r = fit_model(&xs, FitModel::FerencNeda, &opts).unwrap();
    assert!((r.parameters["d"] - 3.53).abs() < 0.3, "{r:?}");
    // f(x, b): b = 2.0514 on unit-mean radii; all three objectives agree roughly.
    let xs = SectionRadius::pvt(2.0514).unwrap().sample_n(3000, 24);
    for method in [
        FitMethod::MaxLikelihood,
        FitMethod::LeastSquares,
        FitMethod::MinChiSquare,
    ] {
        let o = FitOptions {
            method,
            ..Default::default()
        };
        let r = fit_model(&xs, FitModel::PvtRadius, &o).unwrap();
        assert!(
            (r.parameters["b"] - 2.0514).abs() < 0.05,
            "{method:?}: {r:?}"
        );
        assert_eq!(r.bins, 30);
        assert!(r.chi2 < 80.0, "{method:?}: χ² = {}", r.chi2);
    }
    // The ML optimum is a maximum of the likelihood.
    let r = fit_model(&xs, FitModel::PvtRadius, &opts).unwrap();
    let b = r.parameters["b"];
    for db in [-0.01, 0.01] {
        let other = evaluate_model(&xs, FitModel::PvtRadius, b + db, &opts).unwrap();
        assert!(other.ln_likelihood < r.ln_likelihood);
    }
    // Least squares minimizes Σ(T − O)².
    let o = FitOptions {
        method: FitMethod::LeastSquares,
        ..Default::default()
    };
    let r = fit_model(&xs, FitModel::PvtRadius, &o).unwrap();
    let h = Histogram::from_sample(&xs, 30).unwrap();
    let ss = |b: f64| {
        let d = SectionRadius::pvt(b).unwrap();
        h.expected(&d, ExpectedRule::Integral)
            .iter()
            .zip(h.observed())
            .map(|(t, o)| (t - o) * (t - o))
            .sum::<f64>()
    };
    let b = r.parameters["b"];
    assert!(ss(b) <= ss(b + 0.005) && ss(b) <= ss(b - 0.005));
}

#[test]
fn fit_errors_and_names() {
    for m in ALL_MODELS {
        assert_eq!(FitModel::parse(m.name()).unwrap(), m);
    }
    assert!(FitModel::parse("gauss").is_err());
    assert!(FitMethod::parse("bayes").is_err());
    let opts = FitOptions::default();
    assert!(fit_model(&[], FitModel::Kiang, &opts).is_err());
    assert!(fit_model(&[1.0, -2.0, 3.0], FitModel::Kiang, &opts).is_err());
    assert!(fit_model(&[2.0, 2.0, 2.0], FitModel::Kiang, &opts).is_err());
}
