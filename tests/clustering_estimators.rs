//! Estimators on catalogues of known correlation: a Poisson box (ξ = 0), survey-shaped
//! randoms against randoms (Landy–Szalay ξ = 0), a Thomas process (analytic ξ) and a
//! Soneira–Peebles hierarchy (power law of known slope γ = 3 − ln η / ln λ).
//!
//! Thresholds: χ² over the bins against the 99.9 % point of χ²(ν) (fixed seeds, so the tests
//! are deterministic; a correct estimator fails one of them with probability ~1e-3 per seed).

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use vorocosm::clustering::randoms::{
    box_regions, random_box, random_survey, Footprint, SkyRegions,
};
use vorocosm::clustering::{correlate, fit_power_law, Analysis, Bins, Boundary, Estimator, Points};

/// 99.9 % points of χ²(ν), ν = 1..=12 (standard tables).
const CHI2_999: [f64; 12] = [
    10.83, 13.82, 16.27, 18.47, 20.52, 22.46, 24.32, 26.12, 27.88, 29.59, 31.26, 32.91,
];

fn chi2_diag(xi: &[f64], model: &[f64], sigma: &[f64]) -> f64 {
    xi.iter()
        .zip(model)
        .zip(sigma)
        .map(|((x, m), s)| ((x - m) / s).powi(2))
        .sum()
}

#[test]
fn poisson_box_is_consistent_with_zero() {
    let side = 100.0;
    let p = random_box(30_000, [0.0; 3], [side; 3], 5).unwrap();
    let bins = Bins::log(1.0, 25.0, 10).unwrap();
    let mut a = Analysis {
        bins,
        estimator: Estimator::Natural,
        boundary: Boundary::periodic_cube(side),
        jackknife: 1,
        fit: None,
        refine: 3,
    };
    // Analytic RR, Poisson errors (in a periodic box with fixed N, pairs sharing a point are
    // uncorrelated, so the pair counts are Poisson to O(p)).
    let r = correlate(&p, None, None, &a).unwrap();
    let c2 = chi2_diag(&r.xi.xi, &[0.0; 10], &r.xi.sigma);
    assert!(c2 < CHI2_999[9], "Poisson box: χ² = {c2} over 10 bins");
    // Jackknife (27 sub-volumes). In a periodic Poisson box the pair count is a degenerate
    // U-statistic (its first-order projection vanishes by translation invariance), for which
    // the delete-a-region jackknife is biased high (√2 in σ to leading order; measured here:
    // 1.2–3.5, growing with r — see docs/clustering.md). The jackknife χ² is then
    // conservative; we check that it is acceptable and that σ_JK is not below Poisson.
    let labels = box_regions(&p, [0.0; 3], [side; 3], [3, 3, 3]);
    let pj = p.clone().with_regions(labels).unwrap();
    a.jackknife = 27;
    let rj = correlate(&pj, None, None, &a).unwrap();
    assert_eq!(rj.xi.xi, r.xi.xi);
    for b in 0..10 {
        let ratio = rj.xi.sigma[b] / r.xi.sigma[b];
        assert!(ratio > 0.8, "bin {b}: jackknife/Poisson σ = {ratio}");
    }
    let c2 = chi2_diag(&rj.xi.xi, &[0.0; 10], &rj.xi.sigma);
    assert!(c2 < CHI2_999[9], "Poisson box, jackknife: χ² = {c2}");
    // With box randoms (natural and Landy–Szalay) too.
    let rand = random_box(60_000, [0.0; 3], [side; 3], 6).unwrap();
    for est in [Estimator::Natural, Estimator::LandySzalay] {
        a.estimator = est;
        a.jackknife = 1;
        let rr = correlate(&p, None, Some(&rand), &a).unwrap();
        // The randoms add their own noise: σ² ≈ σ²_DD (1 + N_D²/N_R² ·…); use the DD Poisson
        // error scaled by √(1 + (N_D/N_R)), a conservative bound for these sizes.
        let s: Vec<f64> =
            r.xi.sigma
                .iter()
                .map(|v| v * (1.0f64 + 0.5).sqrt())
                .collect();
        let c2 = chi2_diag(&rr.xi.xi, &[0.0; 10], &s);
        assert!(c2 < CHI2_999[9], "{est:?} with randoms: χ² = {c2}");
    }
}

#[test]
fn landy_szalay_of_survey_randoms_is_zero() {
    let foot = Footprint::rect((120.0, 240.0), (0.0, 50.0));
    let d = random_survey(25_000, &foot, 20.0, 250.0, 11).unwrap();
    let r = random_survey(75_000, &foot, 20.0, 250.0, 12).unwrap();
    let regions = SkyRegions::new(&r, 4, 4, 0.0).unwrap();
    let dp = d
        .to_points(None)
        .unwrap()
        .with_regions(regions.labels(&d))
        .unwrap();
    let rp = r
        .to_points(None)
        .unwrap()
        .with_regions(regions.labels(&r))
        .unwrap();
    let a = Analysis {
        bins: Bins::log(2.0, 40.0, 8).unwrap(),
        estimator: Estimator::LandySzalay,
        boundary: Boundary::Open,
        jackknife: 16,
        fit: None,
        refine: 3,
    };
    let res = correlate(&dp, None, Some(&rp), &a).unwrap();
    let c2 = chi2_diag(&res.xi.xi, &[0.0; 8], &res.xi.sigma);
    assert!(
        c2 < CHI2_999[7],
        "LS of survey randoms: χ² = {c2}, ξ = {:?}",
        res.xi.xi
    );
}

/// A Thomas (Neyman–Scott) process in a periodic box: `np` parents, Poisson(m) children each,
/// Gaussian offsets of width s. Its ξ(r) = exp(−r²/4s²) / (n_p (4π s²)^{3/2}).
fn thomas(np: usize, m: f64, s: f64, side: f64, seed: u64) -> Points {
    let mut rng = Pcg64::seed_from_u64(seed);
    let normal = rand_distr::Normal::new(0.0, s).unwrap();
    let poisson = rand_distr::Poisson::new(m).unwrap();
    let mut p = Vec::new();
    for _ in 0..np {
        let c = [
            rng.random::<f64>() * side,
            rng.random::<f64>() * side,
            rng.random::<f64>() * side,
        ];
        let k: f64 = rand_distr::Distribution::sample(&poisson, &mut rng);
        for _ in 0..k as usize {
            let mut q = [0.0; 3];
            for a in 0..3 {
                let o: f64 = rand_distr::Distribution::sample(&normal, &mut rng);
                q[a] = (c[a] + o).rem_euclid(side);
                if q[a] >= side {
                    q[a] = 0.0;
                }
            }
            p.push(q);
        }
    }
    Points::from_xyz(&p).unwrap()
}

#[test]
fn thomas_process_matches_its_analytic_xi() {
    let (side, np, m, s) = (100.0, 3000, 8.0, 2.0);
    let p = thomas(np, m, s, side, 21);
    let labels = box_regions(&p, [0.0; 3], [side; 3], [3, 3, 3]);
    let p = p.with_regions(labels).unwrap();
    let a = Analysis {
        bins: Bins::log(0.5, 8.0, 8).unwrap(),
        estimator: Estimator::Natural,
        boundary: Boundary::periodic_cube(side),
        jackknife: 27,
        fit: None,
        refine: 3,
    };
    let res = correlate(&p, None, None, &a).unwrap();
    let npd = np as f64 / side.powi(3);
    // The model averaged over each bin's pairs: evaluate at ravg (bins are narrow).
    let model: Vec<f64> = res
        .r
        .iter()
        .map(|&r| {
            (-r * r / (4.0 * s * s)).exp() / (npd * (4.0 * std::f64::consts::PI * s * s).powf(1.5))
        })
        .collect();
    let c2 = chi2_diag(&res.xi.xi, &model, &res.xi.sigma);
    assert!(
        c2 < CHI2_999[7],
        "Thomas: χ² = {c2}\nξ = {:?}\nmodel = {model:?}",
        res.xi.xi
    );
}

/// Soneira–Peebles: η points per level in spheres shrinking by λ, L levels.
fn soneira_peebles(
    nclusters: usize,
    eta: usize,
    lambda: f64,
    levels: usize,
    r0: f64,
    side: f64,
    seed: u64,
) -> Points {
    let mut rng = Pcg64::seed_from_u64(seed);
    let in_ball = |rng: &mut Pcg64, r: f64| loop {
        let v = [
            rng.random::<f64>() * 2.0 - 1.0,
            rng.random::<f64>() * 2.0 - 1.0,
            rng.random::<f64>() * 2.0 - 1.0,
        ];
        if v[0] * v[0] + v[1] * v[1] + v[2] * v[2] <= 1.0 {
            return [v[0] * r, v[1] * r, v[2] * r];
        }
    };
    let mut out = Vec::new();
    for _ in 0..nclusters {
        let mut level = vec![[
            rng.random::<f64>() * side,
            rng.random::<f64>() * side,
            rng.random::<f64>() * side,
        ]];
        let mut r = r0;
        for _ in 0..levels {
            let mut next = Vec::with_capacity(level.len() * eta);
            for c in &level {
                for _ in 0..eta {
                    let o = in_ball(&mut rng, r);
                    next.push([c[0] + o[0], c[1] + o[1], c[2] + o[2]]);
                }
            }
            level = next;
            r /= lambda;
        }
        for q in level {
            out.push(
                [
                    q[0].rem_euclid(side),
                    q[1].rem_euclid(side),
                    q[2].rem_euclid(side),
                ]
                .map(|v| if v >= side { 0.0 } else { v }),
            );
        }
    }
    Points::from_xyz(&out).unwrap()
}

#[test]
fn power_law_fit_recovers_soneira_peebles_slope() {
    // γ = 3 − ln η / ln λ = 3 − ln 2 / ln 1.6 = 1.525 between r0/λ^L and r0.
    let (eta, lambda, levels) = (2usize, 1.6f64, 11usize);
    let gamma = 3.0 - (eta as f64).ln() / lambda.ln();
    let side = 200.0;
    let p = soneira_peebles(12, eta, lambda, levels, 25.0, side, 31);
    let labels = box_regions(&p, [0.0; 3], [side; 3], [3, 3, 3]);
    let p = p.with_regions(labels).unwrap();
    let a = Analysis {
        bins: Bins::log(0.3, 6.0, 10).unwrap(),
        estimator: Estimator::Natural,
        boundary: Boundary::periodic_cube(side),
        jackknife: 27,
        fit: Some((0.5, 4.0)),
        refine: 3,
    };
    let res = correlate(&p, None, None, &a).unwrap();
    let f = res.fit.unwrap().unwrap();
    assert!(
        (f.gamma - gamma).abs() < 3.0 * f.gamma_err.max(0.03),
        "SP γ: fitted {} ± {}, expected {gamma}",
        f.gamma,
        f.gamma_err
    );
}

#[test]
fn fit_recovers_power_law_parameters_within_errors() {
    // Noisy realisations of ξ = (r/5)^-1.8 with a known diagonal covariance: the pulls of γ
    // and r_G over 200 realisations have unit scatter and zero mean.
    let r: Vec<f64> = (0..10).map(|i| 0.5 * 1.35f64.powi(i)).collect();
    let truth: Vec<f64> = r.iter().map(|&x| (x / 5.0f64).powf(-1.8)).collect();
    let sigma: Vec<f64> = truth.iter().map(|x| 0.05 * x).collect();
    let mut rng = Pcg64::seed_from_u64(3);
    let normal = rand_distr::Normal::new(0.0, 1.0).unwrap();
    let (mut pg, mut pr) = (Vec::new(), Vec::new());
    for _ in 0..200 {
        let xi: Vec<f64> = truth
            .iter()
            .zip(&sigma)
            .map(|(t, s)| t + s * rand_distr::Distribution::<f64>::sample(&normal, &mut rng))
            .collect();
        let f = fit_power_law(&r, &xi, &sigma, &[], 0, 0.1, 100.0).unwrap();
        pg.push((f.gamma - 1.8) / f.gamma_err);
        pr.push((f.r0 - 5.0) / f.r0_err);
    }
    for (name, p) in [("γ", &pg), ("r_G", &pr)] {
        let m = p.iter().sum::<f64>() / p.len() as f64;
        let v = p.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (p.len() - 1) as f64;
        assert!(
            m.abs() < 0.25 && (0.75..1.3).contains(&v.sqrt()),
            "{name}: pull mean {m}, sd {}",
            v.sqrt()
        );
    }
}
