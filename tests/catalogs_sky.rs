//! Observer, sky coordinates, redshifts and the galactic rotation.

use vorocosm::catalogs::sky::*;

/// The Hipparcos ICRS → galactic matrix as printed (ESA 1997, The Hipparcos and Tycho
/// Catalogues, vol. 1, §1.5.3, eq. 1.5.11; rows: galactic x, y, z axes in ICRS), 10 decimals.
const HIPPARCOS_AG: [[f64; 3]; 3] = [
    [-0.054_875_560_4, -0.873_437_090_2, -0.483_835_015_5],
    [0.494_109_427_9, -0.444_829_630_0, 0.746_982_244_5],
    [-0.867_666_149_0, -0.198_076_373_4, 0.455_983_776_2],
];

#[test]
fn rotation_matches_the_published_matrix() {
    let r = icrs_to_galactic_matrix();
    let m = r.matrix();
    for i in 0..3 {
        for j in 0..3 {
            // Printed to 10 decimals: agreement to 6e-11 (rounding) < 1e-9 rad.
            assert!(
                (m[(i, j)] - HIPPARCOS_AG[i][j]).abs() < 6e-11,
                "({i},{j}): {}",
                m[(i, j)]
            );
        }
    }
}

#[test]
fn known_directions() {
    // North galactic pole (Hipparcos definition): b = 90°.
    let (_, b) = galactic_from_icrs(NGP_RA_DEG, NGP_DEC_DEG);
    assert!((b - 90.0).to_radians().abs() < 1e-9);
    // North celestial pole: l = 122.93192°, b = δ_NGP.
    let (l, b) = galactic_from_icrs(0.0, 90.0);
    assert!((l - NCP_L_DEG).to_radians().abs() < 1e-9, "l = {l}");
    assert!((b - NGP_DEC_DEG).to_radians().abs() < 1e-9, "b = {b}");
    // Galactic centre: (266.40499°, −28.93617°) in Hipparcos (printed to 1e-5°, i.e. 1.7e-7 rad).
    let (l, b) = galactic_from_icrs(266.40499, -28.93617);
    let l = if l > 180.0 { l - 360.0 } else { l };
    assert!(
        l.to_radians().abs() < 2e-7 && b.to_radians().abs() < 2e-7,
        "{l} {b}"
    );
    // Round trip.
    for &(ra, dec) in &[(10.0, -20.0), (200.0, 60.0), (359.9, 0.1), (123.0, -89.0)] {
        let (l, b) = galactic_from_icrs(ra, dec);
        let (r2, d2) = icrs_from_galactic(l, b);
        assert!((r2 - ra).abs() < 1e-11 && (d2 - dec).abs() < 1e-11);
    }
}

fn golden() -> serde_json::Value {
    let s = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/catalogs_astropy.json"
    ))
    .unwrap();
    serde_json::from_str(&s).unwrap()
}

/// astropy's Galactic frame is defined from FK5 J2000 (astropy docs), which differs from the
/// Hipparcos ICRS definition by the FK5 frame bias (tens of mas): agreement to 5e-7 rad.
#[test]
fn galactic_agrees_with_astropy_to_the_frame_bias() {
    for p in golden()["galactic"].as_array().unwrap() {
        let (ra, dec) = (p["ra"].as_f64().unwrap(), p["dec"].as_f64().unwrap());
        let (l, b) = galactic_from_icrs(ra, dec);
        let a = unit_vector(l, b);
        let e = unit_vector(p["l"].as_f64().unwrap(), p["b"].as_f64().unwrap());
        let ang = (0..3).map(|k| (a[k] - e[k]).powi(2)).sum::<f64>().sqrt();
        assert!(ang < 5e-7, "({ra}, {dec}): {ang} rad");
    }
}

#[test]
fn lcdm_distances() {
    // Closed forms: Ω_m = 1: D_C = 2 D_H (1 − 1/√(1+z)); Ω_m = 0: D_C = D_H z.
    let eds = SkyCosmology::flat_lcdm(1.0, 1.0).unwrap();
    let ds = SkyCosmology::flat_lcdm(0.7, 0.0).unwrap();
    for &z in &[1e-4f64, 0.01, 0.1, 0.37, 1.0, 2.5, 7.0, 19.9] {
        let q = (1.0 + z).sqrt();
        let exact = 2.0 * eds.hubble_distance() * z / (q * (1.0 + q)); // 2(1 − 1/√(1+z)), no cancellation
        assert!(
            (eds.comoving_distance(z) - exact).abs() < 1e-13 * exact,
            "z = {z}"
        );
        assert!(
            (ds.comoving_distance(z) - ds.hubble_distance() * z).abs()
                < 1e-12 * z * ds.hubble_distance()
        );
    }
    // astropy (hypergeometric closed form, Tcmb0 = 0) for Ω_m = 0.3, 0.25, 1.
    for c in golden()["lcdm"].as_array().unwrap() {
        let om = c["omega_m"].as_f64().unwrap();
        let s = SkyCosmology::flat_lcdm(1.0, om).unwrap();
        let zs = c["z"].as_array().unwrap();
        for (i, z) in zs.iter().enumerate() {
            let z = z.as_f64().unwrap();
            let dc = c["comoving_mpc"][i].as_f64().unwrap();
            let dl = c["luminosity_mpc"][i].as_f64().unwrap();
            assert!(
                (s.comoving_distance(z) - dc).abs() < 1e-10 * dc,
                "Ωm={om} z={z}: {} vs {dc}",
                s.comoving_distance(z)
            );
            assert!((s.luminosity_distance(z) - dl).abs() < 1e-10 * dl);
        }
    }
}

#[test]
fn redshift_round_trips() {
    let e = SkyCosmology::euclidean(0.623).unwrap();
    let l = SkyCosmology::flat_lcdm(0.7, 0.3).unwrap();
    for &z in &[1e-6, 1e-3, 0.05, 0.2, 1.0, 3.3, 19.0] {
        for c in [&e, &l] {
            let d = c.comoving_distance(z);
            let z2 = c.redshift(d).unwrap();
            assert!(
                (z2 - z).abs() <= 1e-12 * z,
                "{}: z = {z} → {z2}",
                c.describe()
            );
        }
    }
    assert!(l.redshift(-1.0).is_err());
    assert!(l.redshift(1e9).is_err());
}

#[test]
fn cartesian_sky_round_trips() {
    let obs = [12.5, -3.0, 100.25];
    let mut worst: f64 = 0.0;
    let mut x = 0.123_456_789f64;
    for _ in 0..10_000 {
        // A deterministic spread of points (logistic map), incl. near the poles.
        x = 3.999 * x * (1.0 - x);
        let y = (x * 7919.0).fract();
        let w = (x * 104_729.0).fract();
        let p = [
            obs[0] + 500.0 * (x - 0.5),
            obs[1] + 500.0 * (y - 0.5),
            obs[2] + 500.0 * (w - 0.5),
        ];
        let s = sky_from_cartesian(&p, &obs);
        assert!((0.0..360.0).contains(&s.ra) && (-90.0..=90.0).contains(&s.dec));
        let q = cartesian_from_sky(s.ra, s.dec, s.distance, &obs);
        let r = (0..3).map(|k| (p[k] - obs[k]).powi(2)).sum::<f64>().sqrt();
        let err = (0..3).map(|k| (q[k] - p[k]).powi(2)).sum::<f64>().sqrt() / r;
        worst = worst.max(err);
    }
    assert!(worst < 1e-12, "worst relative round-trip error {worst}");
    // Sky → Cartesian → sky with redshifts.
    let c = SkyCosmology::flat_lcdm(1.0, 0.3).unwrap();
    let pts = cartesian_from_redshifts(&[10.0, 250.0], &[-45.0, 80.0], &[0.05, 0.1], &c, &[0.0; 3])
        .unwrap();
    for (p, (ra, z)) in pts.iter().zip([(10.0, 0.05), (250.0, 0.1)]) {
        let s = sky_from_cartesian(p, &[0.0; 3]);
        assert!((s.ra - ra).abs() < 1e-12);
        assert!((c.redshift(s.distance).unwrap() - z).abs() < 1e-14);
    }
    assert!(cartesian_from_redshifts(&[0.0], &[91.0], &[0.1], &c, &[0.0; 3]).is_err());
    assert!(cartesian_from_redshifts(&[f64::NAN], &[0.0], &[0.1], &c, &[0.0; 3]).is_err());
}
