//! Lattice section areas converge to the exact areas as `pixels` grows, with the fitted order
//! of a boundary-discrepancy error (≈ 1.5: the pixel count of a polygon is off by about
//! √(perimeter/δ) pixels, i.e. δ^{3/2} in area).
//!
//! Fixed configuration: 400 Poisson seeds (RNG seed 2026) in the unit cube, 6 planes (three
//! axis planes and three oblique ones), pixels 50, 100, 200, 400, 800. The band [1.3, 1.8] for
//! the order of the mean absolute error over the mean area was chosen around the theoretical
//! 1.5; the measured value is printed.

use vorocosm::lattice::compare::{compare_cuts, exact_sections, fit_power, lattice_cuts};
use vorocosm::lattice::{Labeller, LatticeSpec, PixelGrid};
use vorocosm::prelude::*;
use vorocosm::sections::plane::Plane;

#[test]
fn plane_cut_areas_converge_with_order_about_three_halves() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(400, &d.bounds, 2026).unwrap(), d).unwrap();
    let l = Labeller::from_tessellation(&t).unwrap();
    let planes = vec![
        Plane::axis(0, 0.31).unwrap(),
        Plane::axis(1, 0.52).unwrap(),
        Plane::axis(2, 0.77).unwrap(),
        Plane::new([1.0, 1.0, 1.0], 1.4).unwrap(),
        Plane::new([0.2, -0.7, 0.4], -0.1).unwrap(),
        Plane::new([-0.6, 0.3, 0.9], 0.25).unwrap(),
    ];
    let ex = exact_sections(&t, &planes).unwrap();
    let mut pts = Vec::new();
    let mut med = Vec::new();
    for p in [50, 100, 200, 400, 800] {
        let spec = LatticeSpec::new(d.bounds, p, PixelGrid::Nodes).unwrap();
        let c = compare_cuts(&t, &spec, &ex, &lattice_cuts(&l, &spec, &planes).unwrap()).unwrap();
        assert!(c.errors.n > 100);
        eprintln!(
            "pixels {p}: mean|ΔA|/<A> {:.3e}, median |rel| {:.3e}, missed {}",
            c.errors.mean_abs_over_mean, c.errors.median_abs_rel, c.distribution.missed
        );
        pts.push((p as f64, c.errors.mean_abs_over_mean));
        med.push((p as f64, c.errors.median_abs_rel));
    }
    let (slope, _) = fit_power(&pts).unwrap();
    let (mslope, _) = fit_power(&med).unwrap();
    eprintln!(
        "fitted orders: mean abs {:.3}, median {:.3}",
        -slope, -mslope
    );
    assert!((1.3..=1.8).contains(&-slope), "order {}", -slope);
    assert!((1.2..=1.9).contains(&-mslope), "median order {}", -mslope);
    // Errors at 800 pixels are small for a typical cell.
    assert!(pts[4].1 < 2e-3, "{pts:?}");
}
