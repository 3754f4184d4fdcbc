//! Where the lattice method is exact (cells aligned with the pixels), and the bounds it must
//! satisfy elsewhere (face-pixel displacement ≤ δ with 6 neighbours, solid angles sum to 4π).

use vorocosm::lattice::compare::{compare_planes, compare_spheres};
use vorocosm::lattice::faces::scan_volume;
use vorocosm::lattice::{Labeller, LatticeSpec, Neighbourhood, PixelGrid};
use vorocosm::prelude::*;
use vorocosm::sections::plane::Plane;
use vorocosm::sections::sphere::Sphere;

/// SC seeds of spacing h = m·δ whose faces fall half-way between lattice points.
#[test]
fn sc_cells_aligned_with_the_voxel_centres_are_exact() {
    let (k, m) = (5usize, 4usize);
    let d = Domain::cube(1.0);
    let s = SeedSet::lattice(Lattice::Sc, k, &d.bounds).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    let l = Labeller::from_tessellation(&t).unwrap();
    let spec = LatticeSpec::new(d.bounds, k * m, PixelGrid::Centres).unwrap();
    let planes: Vec<Plane> = [(0, 6), (1, 10), (2, 13)]
        .iter()
        .map(|&(a, i)| Plane::axis(a, spec.coord(a, i)).unwrap())
        .collect();
    let c = compare_planes(&t, &l, &spec, &planes).unwrap();
    // Interior cells (not touching a wall): 3 per axis per plane → 9 × 3.
    assert_eq!(c.pairs.len(), 27);
    for p in &c.pairs {
        assert_eq!(p.pixels as usize, m * m);
        assert!((p.lattice - p.exact).abs() <= 1e-12 * p.exact, "{p:?}");
    }
    assert_eq!(c.distribution.missed, 0);
    assert_eq!(c.distribution.split, 0);
    let v = scan_volume(&t, &l, &spec, Neighbourhood::Six, true, None).unwrap();
    let ve = v.volume_errors.unwrap();
    assert_eq!(ve.n, 27);
    assert!(ve.max_abs_rel < 1e-12, "{ve:?}");
}

/// The paper's node lattice: seeds on lattice points with an odd spacing m, so that the faces
/// lie half-way between lattice points.
#[test]
fn seeds_on_the_node_lattice_with_odd_spacing_are_exact() {
    let (m, k) = (3usize, 6usize);
    let p = m * k + 1;
    let d = Domain::cube(1.0);
    let spec = LatticeSpec::new(d.bounds, p, PixelGrid::Nodes).unwrap();
    let mut xyz = Vec::new();
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                let c = |q: usize| spec.coord(0, m * q + 1);
                xyz.push([c(i), c(j), c(l)]);
            }
        }
    }
    let t = Tessellation::new(SeedSet::new(xyz), d).unwrap();
    let l = Labeller::from_tessellation(&t).unwrap();
    let planes = vec![
        Plane::axis(2, spec.coord(2, 8)).unwrap(),
        Plane::axis(0, spec.coord(0, 10)).unwrap(),
    ];
    let c = compare_planes(&t, &l, &spec, &planes).unwrap();
    assert_eq!(c.pairs.len(), 2 * (k - 2) * (k - 2));
    for pr in &c.pairs {
        assert_eq!(pr.pixels as usize, m * m);
        assert!((pr.lattice - pr.exact).abs() <= 1e-12 * pr.exact, "{pr:?}");
    }
    let v = scan_volume(&t, &l, &spec, Neighbourhood::Six, true, None).unwrap();
    let ve = v.volume_errors.unwrap();
    assert_eq!(ve.n, (k - 2).pow(3));
    assert!(ve.max_abs_rel < 1e-12, "{ve:?}");
}

#[test]
fn face_pixels_lie_within_their_neighbourhood_bound_of_an_exact_face() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(400, &d.bounds, 12).unwrap(), d).unwrap();
    let l = Labeller::from_tessellation(&t).unwrap();
    let spec = LatticeSpec::new(d.bounds, 60, PixelGrid::Nodes).unwrap();
    for nbh in [Neighbourhood::Six, Neighbourhood::TwentySix] {
        let v = scan_volume(&t, &l, &spec, nbh, true, None).unwrap();
        let dsp = v.displacement.unwrap();
        assert!(dsp.n > 10_000);
        assert!(
            dsp.max <= nbh.max_face_distance() + 1e-9,
            "{nbh:?}: {dsp:?}"
        );
        assert!(dsp.mean > 0.2 && dsp.mean < 0.8, "{dsp:?}");
    }
}

#[test]
fn sphere_pixels_tile_the_sphere_and_approach_the_exact_solid_angles() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(300, &d.bounds, 4).unwrap(), d).unwrap();
    let l = Labeller::from_tessellation(&t).unwrap();
    let sp = [Sphere::new([0.5, 0.45, 0.55], 0.3).unwrap()];
    let mut prev = f64::INFINITY;
    for p in [50, 200] {
        let spec = LatticeSpec::new(d.bounds, p, PixelGrid::Nodes).unwrap();
        let c = compare_spheres(&t, &l, &spec, &sp).unwrap();
        assert!(c.total_solid_angle_error.abs() < 1e-9);
        assert!(c.errors.mean_abs_over_mean < prev);
        prev = c.errors.mean_abs_over_mean;
    }
    assert!(prev < 0.02, "{prev}");
}
