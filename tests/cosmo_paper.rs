//! The paper's printed photometric numbers: those that are right are confirmed here, those that
//! are not are pinned to the correct value (listed in docs/cosmo.md).

use vorocosm::cosmo::counts::solid_angle_ra_dec_box;
use vorocosm::cosmo::lf::LuminosityFunction;
use vorocosm::cosmo::malmquist::{redshift_of_limit, z_complete};
use vorocosm::cosmo::nz::{self, NzParams};
use vorocosm::cosmo::photometry::{apparent_from_flux, flux_from_apparent};
use vorocosm::cosmo::Cosmology;

fn reference() -> serde_json::Value {
    serde_json::from_str(include_str!("../fixtures/cosmo/reference.json")).unwrap()
}

#[test]
fn magnitude_flux_round_trips_and_mpmath_values() {
    let r = reference();
    for m in [
        "15.02", "15.27", "15.31", "15.65", "16.77", "18.40", "19.61",
    ] {
        let mv: f64 = m.parse().unwrap();
        let f = flux_from_apparent(mv, 5.33);
        let want = r["flux"][m].as_f64().unwrap();
        assert!((f / want - 1.0).abs() < 1e-13, "{m}: {f} vs {want}");
        assert!((apparent_from_flux(f, 5.33) - mv).abs() < 1e-12);
    }
    for msun in [3.0, 4.64, 5.33, 6.5] {
        for f in [1e-3, 1.0, 4677.0, 83868.0, 1e9] {
            let m = apparent_from_flux(f, msun);
            assert!((flux_from_apparent(m, msun) / f - 1.0).abs() < 1e-13);
        }
    }
}

#[test]
fn printed_flux_limits_are_not_the_conversions_of_the_printed_bands() {
    // (band magnitude, printed flux): none is the conversion f(m) = 1e10/(4π) 10^{0.4(5.33−m)}.
    // Relative offsets: 15.27 → 84,098.9 (printed 83,868: −0.27 %), 15.65 → 59,263.9
    // (59,253: −0.018 %), 16.77 → 21,124.7 (21,087: −0.18 %), 18.40 → 4,707.5 (4,677: −0.65 %),
    // 15.02 → 105,874.2 (61,063: −42 %), 15.31 → 81,056.9 (46,767: −42 %).
    let cases = [
        (15.27, 83_868.0, 2.0e-3),
        (15.65, 59_253.0, 1.0e-4),
        (16.77, 21_087.0, 1.0e-3),
        (18.40, 4_677.0, 5.0e-3),
        (15.02, 61_063.0, 0.3),
        (15.31, 46_767.0, 0.3),
    ];
    for (m, printed, at_least) in cases {
        let f = flux_from_apparent(m, 5.33);
        let rel = (printed - f).abs() / f;
        assert!(rel > at_least, "{m}: {f} vs printed {printed}");
    }
    // The printed fluxes of the 15.02–15.31 band are those of m = 15.618 … 15.907.
    assert!((apparent_from_flux(61_063.0, 5.33) - 15.6175).abs() < 1e-3);
    assert!((apparent_from_flux(46_767.0, 5.33) - 15.9071).abs() < 1e-3);
}

#[test]
fn printed_theoretical_maximum_z_0_029_of_the_15_02_15_31_band() {
    // Fig. voro2dfconessel: "the maximum in the frequencies of theoretical galaxies is at
    // z = 0.029" (Schechter 2dFGRS, M_sun = 5.33, h = 0.623, 15.02 ≤ bJ ≤ 15.31).
    let p = NzParams {
        lf: LuminosityFunction::schechter_2dfgrs(),
        cosmo: Cosmology::euclidean(0.623).unwrap(),
        mag_min: 15.02,
        mag_max: 15.31,
        z_max: 0.3,
        points: 300,
    };
    let r = nz::compute_nz(&p).unwrap();
    assert!(
        (r.z_pos_max_numeric - 0.029).abs() < 5e-4,
        "{}",
        r.z_pos_max_numeric
    );
    assert!(
        (r.z_pos_max_analytic - 0.029).abs() < 5e-4,
        "{}",
        r.z_pos_max_analytic
    );
    // With the printed fluxes (46,767 … 61,063) instead, the maximum would be at z ≈ 0.039.
    let c = p.cosmo;
    let zb = nz::z_pos_max_numeric(&p.lf, 46_767.0, 61_063.0, 0.3, 300, &c).unwrap();
    assert!((zb - 0.029).abs() > 0.008, "{zb}");
}

#[test]
fn printed_completeness_redshifts() {
    let c = Cosmology::euclidean(1.0).unwrap();
    // 2dFGRS, m_L = 19.61: "complete for z ≤ 0.0442" ⇔ M_max − 5 log10 h = −16.00.
    let z = z_complete(19.61, -16.0, &c).unwrap();
    let want = reference()["z_complete_2dfgrs_mmax_minus16"]
        .as_f64()
        .unwrap();
    assert!((z / want - 1.0).abs() < 1e-13);
    assert!((z - 0.0442).abs() < 5e-5);
    // 2MRS, m_L = 11.19: "complete for z ≤ 0.00016" needs M_max − 5 log10 h = −12.21, a limit
    // the paper does not state (with the 2dFGRS M_max = −16 the 2MRS would be complete to
    // z = 0.00092).
    let m_needed = reference()["mmax_for_2mrs_z_0.00016"].as_f64().unwrap();
    assert!((redshift_of_limit(11.19, m_needed, &c).unwrap() - 0.00016).abs() < 1e-12);
    let z2 = z_complete(11.19, -16.0, &c).unwrap();
    assert!((z2 - 0.000_915).abs() < 2e-6, "{z2}");
}

#[test]
fn printed_area_of_the_2dfgrs_slices() {
    // Two slices 75° × 3°: 1414/π deg² (= 450.1 deg²) and "0.13 sr"; on the sphere (strips
    // centred on the equator) the area is 0.1371 sr, i.e. 0.14 sr to two digits.
    let w = 2.0 * solid_angle_ra_dec_box(75.0, -1.5, 1.5);
    let flat = 2.0 * 75.0 * 3.0 * (std::f64::consts::PI / 180.0).powi(2);
    assert!((1414.0 / std::f64::consts::PI - 450.0).abs() < 0.1);
    assert!((w - 0.137_06).abs() < 1e-4, "{w}");
    assert!((flat - 0.137_08).abs() < 1e-4, "{flat}");
}
