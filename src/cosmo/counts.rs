//! Counting galaxies in flux intervals, slices and latitude bands.
//!
//! * [`count_in_flux_interval`]: ∫_{z1}^{z2} N(z) dz, galaxies per steradian with
//!   f_min ≤ f ≤ f_max and z1 ≤ z ≤ z2.
//! * [`n_sc`]: the paper's N_SC = N_C · (counts in the flux interval)/(counts in the catalog's
//!   flux interval), both integrated over the same redshift range (the paper's formula writes
//!   the integrands only; the counts of a slice are integrated over z).
//! * Solid angles: a latitude band b1 ≤ b ≤ b2 covers ΔΩ = 2π (sin b2 − sin b1). The paper's
//!   eq. (solid), ΔΩ = 2π (cos b − cos(b + Δb)), is the same band when b is the *polar angle*
//!   (colatitude) θ = 90° − latitude; [`solid_angle_paper`] keeps it for comparison.
//! * [`band_counts_estimate`]: N_i = M ΔΩ_i with M = max(F_i)/max(ΔΩ_i) (eq. nteorico).

use super::lf::LuminosityFunction;
use super::nz::{n_z_closed_form, z_pos_max_analytic};
use super::photometry::Cosmology;
use crate::analytic::quad::integrate_rel_abs as integrate;
use crate::analytic::special::gamma;
use crate::error::{Error, Result};
use std::f64::consts::PI;

/// Galaxies per steradian with flux in [f_min, f_max] and redshift in [z1, z2] (Euclidean
/// model of the paper), by adaptive quadrature over z of the closed-form N(z), the range split
/// around the photometric maximum. `z2 = f64::INFINITY` integrates to where N(z) vanishes.
///
/// # Errors
/// [`Error::InvalidParameter`] for bad fluxes or redshifts; [`Error::Numerical`] on quadrature
/// failure.
pub fn count_in_flux_interval(
    lf: &LuminosityFunction,
    f_min: f64,
    f_max: f64,
    z1: f64,
    z2: f64,
    cosmo: &Cosmology,
) -> Result<f64> {
    if !(z1 >= 0.0 && z2 > z1) {
        return Err(Error::param(
            "z range",
            format!("need 0 ≤ z1 < z2, got [{z1}, {z2}]"),
        ));
    }
    // Breakpoints around the maxima at the two fluxes (z_pos-max exists for every shape whose
    // LF has p > −2; otherwise fall back to z_crit at f_min).
    let zp_hi = z_pos_max_analytic(lf, f_min, cosmo)
        .unwrap_or_else(|_| super::nz::z_crit(lf, f_min, cosmo));
    let zp_lo = z_pos_max_analytic(lf, f_max, cosmo)
        .unwrap_or_else(|_| super::nz::z_crit(lf, f_max, cosmo));
    // Beyond 128 z_pos-max(f_min), x ≥ 128² (p+2)/k: N(z) is below e^{-16000}.
    let z_end = z2.min(zp_hi * 128.0);
    if z_end <= z1 {
        return Ok(0.0);
    }
    let mut cuts = vec![z1];
    for b in [1.0 / 16.0, 0.125, 0.25, 0.5, 1.0]
        .iter()
        .map(|s| s * zp_lo)
        .chain(
            [1.0, 1.5, 2.0, 3.0, 4.0, 8.0, 16.0, 32.0, 64.0]
                .iter()
                .map(|s| s * zp_hi),
        )
    {
        if b > z1 && b < z_end {
            cuts.push(b);
        }
    }
    cuts.push(z_end);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut total = 0.0;
    for w in cuts.windows(2) {
        total += integrate(
            |z| n_z_closed_form(lf, z, f_min, f_max, cosmo).unwrap_or(f64::NAN),
            w[0],
            w[1],
            1e-11,
            2000,
        )?;
    }
    Ok(total)
}

/// Euclidean counts over all redshifts in closed form:
/// N(f_min ≤ f ≤ f_max) = (1/3)(4π)^{−3/2} (f_min^{−3/2} − f_max^{−3/2}) ∫ Φ L^{3/2} dL, with
/// ∫ Φ L^{3/2} dL = norm L*^{3/2} (A/k) Γ((p + 5/2)/k). Galaxies per steradian.
pub fn count_all_redshifts_euclidean(
    lf: &LuminosityFunction,
    f_min: f64,
    f_max: f64,
    cosmo: &Cosmology,
) -> f64 {
    let (a, p, k) = lf.unified();
    let ls = lf.lstar(cosmo);
    let moment = lf.norm_physical(cosmo) * ls.powf(1.5) * a / k * gamma((p + 2.5) / k);
    (4.0 * PI).powf(-1.5) / 3.0 * (f_min.powf(-1.5) - f_max.powf(-1.5)) * moment
}

/// The paper's N_SC: the expected number of catalog galaxies with flux in `flux` given that the
/// catalog holds `n_c` galaxies with flux in `flux_catalog`, both over redshifts `z_range`.
///
/// # Errors
/// As [`count_in_flux_interval`].
///
/// # Examples
/// ```
/// use vorocosm::cosmo::{counts::n_sc, lf::LuminosityFunction, photometry::flux_from_apparent, Cosmology};
/// let lf = LuminosityFunction::schechter_2dfgrs();
/// let c = Cosmology::euclidean(0.623).unwrap();
/// let f = |m| flux_from_apparent(m, 5.33);
/// let n = n_sc(62559.0, &lf, (f(15.31), f(15.02)), (f(19.45), f(14.0)), (0.001, 0.3), &c).unwrap();
/// assert!(n > 0.0 && n < 62559.0);
/// ```
pub fn n_sc(
    n_c: f64,
    lf: &LuminosityFunction,
    flux: (f64, f64),
    flux_catalog: (f64, f64),
    z_range: (f64, f64),
    cosmo: &Cosmology,
) -> Result<f64> {
    let num = count_in_flux_interval(lf, flux.0, flux.1, z_range.0, z_range.1, cosmo)?;
    let den = count_in_flux_interval(
        lf,
        flux_catalog.0,
        flux_catalog.1,
        z_range.0,
        z_range.1,
        cosmo,
    )?;
    Ok(n_c * num / den)
}

/// Solid angle (sr) of the latitude band b1 ≤ b ≤ b2 (degrees, −90 ≤ b1 < b2 ≤ 90) over 360° of
/// longitude: 2π (sin b2 − sin b1).
///
/// # Examples
/// ```
/// use vorocosm::cosmo::counts::solid_angle_latitude_band;
/// let w = solid_angle_latitude_band(-90.0, 90.0);
/// assert!((w - 4.0 * std::f64::consts::PI).abs() < 1e-14);
/// ```
pub fn solid_angle_latitude_band(b1_deg: f64, b2_deg: f64) -> f64 {
    2.0 * PI * (b2_deg.to_radians().sin() - b1_deg.to_radians().sin())
}

/// The paper's eq. (solid): 2π ((cos 90° − cos(b + Δb)) − (cos 90° − cos b)) = 2π (cos b − cos(b + Δb)),
/// correct when b is the polar angle (colatitude), not the latitude.
pub fn solid_angle_paper(b_deg: f64, db_deg: f64) -> f64 {
    let c90 = 90f64.to_radians().cos();
    2.0 * PI * ((c90 - (b_deg + db_deg).to_radians().cos()) - (c90 - b_deg.to_radians().cos()))
}

/// Solid angle (sr) of a box of `ra_width_deg` in right ascension and dec1 ≤ δ ≤ dec2 (degrees).
pub fn solid_angle_ra_dec_box(ra_width_deg: f64, dec1_deg: f64, dec2_deg: f64) -> f64 {
    ra_width_deg.to_radians() * (dec2_deg.to_radians().sin() - dec1_deg.to_radians().sin())
}

/// The paper's N_i = M ΔΩ_i with M = max(F_i)/max(ΔΩ_i) (eq. nteorico): the counts expected in
/// each band for an isotropic sky scaled to the richest band.
///
/// # Errors
/// [`Error::InvalidParameter`] if the slices differ in length, are empty, or all ΔΩ_i ≤ 0.
pub fn band_counts_estimate(freqs: &[f64], solid_angles: &[f64]) -> Result<Vec<f64>> {
    if freqs.len() != solid_angles.len() || freqs.is_empty() {
        return Err(Error::param(
            "bands",
            format!(
                "need equal non-empty lists, got {} and {}",
                freqs.len(),
                solid_angles.len()
            ),
        ));
    }
    let fmax = freqs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let wmax = solid_angles
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    if wmax.is_nan() || wmax <= 0.0 {
        return Err(Error::param("solid angles", "the largest must be positive"));
    }
    let m = fmax / wmax;
    Ok(solid_angles.iter().map(|w| m * w).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cosmo::photometry::flux_from_apparent;

    #[test]
    fn latitude_bands_tile_the_sphere_and_match_the_paper_for_colatitude() {
        let mut total = 0.0;
        let mut b = -90.0;
        while b < 90.0 {
            total += solid_angle_latitude_band(b, b + 6.0);
            // Latitude band [b, b+6] = colatitude band [90−b−6, 90−b].
            let p = solid_angle_paper(90.0 - b - 6.0, 6.0);
            assert!((p - solid_angle_latitude_band(b, b + 6.0)).abs() < 1e-14);
            b += 6.0;
        }
        assert!((total - 4.0 * PI).abs() < 1e-12);
        // Read with b as latitude the paper's formula gives a wrong band (polar cap here).
        assert!((solid_angle_paper(84.0, 6.0) - solid_angle_latitude_band(84.0, 90.0)).abs() > 0.5);
        // 4π sr = 129600/π square degrees (paper).
        assert!((4.0 * PI * (180.0 / PI).powi(2) - 129_600.0 / PI).abs() < 1e-8);
    }

    #[test]
    fn band_estimate_scales_to_the_richest_band() {
        let w = [0.1, 0.3, 0.2];
        let n = band_counts_estimate(&[5.0, 12.0, 9.0], &w).unwrap();
        assert_eq!(n, vec![4.0, 12.0, 8.0]);
        assert!(band_counts_estimate(&[1.0], &[1.0, 2.0]).is_err());
    }

    #[test]
    fn euclidean_counts_over_all_z_match_the_closed_form() {
        let c = Cosmology::euclidean(0.623).unwrap();
        let f1 = flux_from_apparent(15.65, 5.33);
        let f2 = flux_from_apparent(15.27, 5.33);
        for lf in [
            LuminosityFunction::schechter_2dfgrs(),
            LuminosityFunction::mass_luminosity_2dfgrs(),
        ] {
            let q = count_in_flux_interval(&lf, f1, f2, 0.0, f64::INFINITY, &c).unwrap();
            let e = count_all_redshifts_euclidean(&lf, f1, f2, &c);
            assert!((q / e - 1.0).abs() < 1e-9, "{q} {e}");
        }
        // Over all z the fraction is LF-independent: (f1^{-3/2} − f2^{-3/2}) ratio.
        let lf = LuminosityFunction::schechter_2dfgrs();
        let (c1, c2) = (
            flux_from_apparent(19.45, 5.33),
            flux_from_apparent(14.0, 5.33),
        );
        let n = n_sc(1000.0, &lf, (f1, f2), (c1, c2), (0.0, f64::INFINITY), &c).unwrap();
        let expect = 1000.0 * (f1.powf(-1.5) - f2.powf(-1.5)) / (c1.powf(-1.5) - c2.powf(-1.5));
        assert!((n / expect - 1.0).abs() < 1e-9);
    }
}
