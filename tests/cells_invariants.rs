//! Tessellation-wide invariants on random, lattice and degenerate inputs.

use vorocosm::cells::validate::validate_tessellation;
use vorocosm::geom::predicates::exact_path_counters;
use vorocosm::prelude::*;

fn check(seeds: SeedSet, domain: Domain) -> vorocosm::cells::validate::ValidationReport {
    let t = Tessellation::new(seeds, domain).expect("valid input");
    let rep = validate_tessellation(&t).expect("invariants hold");
    let rel = (rep.volume_sum - rep.domain_volume).abs() / rep.domain_volume;
    assert!(
        rel < 1e-12,
        "volume sum {} vs {} (rel {rel:e})",
        rep.volume_sum,
        rep.domain_volume
    );
    assert!(
        rep.max_twin_area_rel_diff < 1e-12,
        "twin area diff {}",
        rep.max_twin_area_rel_diff
    );
    rep
}

#[test]
fn poisson_box_walls() {
    let d = Domain::cube(1.0);
    let s = SeedSet::poisson(2000, &d.bounds, 11).unwrap();
    let rep = check(s, d);
    assert_eq!(rep.cells, 2000);
}

#[test]
fn poisson_periodic() {
    let d = Domain::periodic([0.0; 3], [1.0, 2.0, 0.5]);
    let s = SeedSet::poisson(2000, &d.bounds, 12).unwrap();
    let rep = check(s, d);
    assert_eq!(rep.cells, 2000);
}

#[test]
fn no_unresolved_degeneracies() {
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let s = SeedSet::lattice(Lattice::Sc, 4, &d.bounds).unwrap();
    check(s, d);
    assert_eq!(exact_path_counters().2, 0);
}

#[test]
fn vertex_plane_side_is_exact_and_consistent() {
    // Poisson: the exact side agrees with the float position away from the plane.
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let s = SeedSet::poisson(300, &d.bounds, 5).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    let n = [0.3, -0.5, 0.8];
    let off = 0.1;
    let mut checked = 0;
    for c in t.cells() {
        let c = c.unwrap();
        for k in 0..c.n_vertices() {
            let v = c.vertices[k];
            let val = n[0] * v[0] + n[1] * v[1] + n[2] * v[2] - off;
            let s = t.vertex_plane_side(&c, k, &n, off).unwrap();
            if val.abs() > 1e-9 {
                assert_eq!(s, if val > 0.0 { 1 } else { -1 });
                checked += 1;
            }
        }
    }
    assert!(checked > 1000);
    // A cubic lattice cut exactly through vertices: every copy of a vertex on the plane z = 0.25
    // is classified the same way (on the plane counts as below), in every cell.
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let s = SeedSet::lattice(Lattice::Sc, 4, &d.bounds).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    let mut above = 0;
    let mut below_or_on = 0;
    for c in t.cells() {
        let c = c.unwrap();
        for k in 0..c.n_vertices() {
            let z = c.vertices[k][2];
            let s = t.vertex_plane_side(&c, k, &[0.0, 0.0, 1.0], 0.25).unwrap();
            if (z - 0.25).abs() < 1e-12 {
                assert_eq!(s, -1, "vertex on the plane must count as below");
                below_or_on += 1;
            } else {
                assert_eq!(s, if z > 0.25 { 1 } else { -1 });
                above += (s > 0) as usize;
            }
        }
    }
    assert!(above > 0 && below_or_on > 0);
}

#[test]
fn fast_numbers_agree_with_full_cells() {
    use vorocosm::cells::stats::CellNumbers;
    use vorocosm::cells::Scratch;
    for (seeds, d) in [
        (
            SeedSet::poisson(1500, &Domain::cube(1.0).bounds, 8).unwrap(),
            Domain::cube(1.0),
        ),
        (
            SeedSet::poisson(1500, &Domain::cube(1.0).bounds, 9).unwrap(),
            Domain::periodic([0.0; 3], [1.0; 3]),
        ),
        (
            SeedSet::lattice(Lattice::Fcc, 4, &Domain::cube(1.0).bounds).unwrap(),
            Domain::periodic([0.0; 3], [1.0; 3]),
        ),
    ] {
        let t = Tessellation::new(seeds, d).unwrap();
        let mut s = Scratch::default();
        for id in 0..t.len() as u32 {
            let full = CellNumbers::from(&t.cell(id).unwrap());
            let fast = t.numbers_with(id, &mut s).unwrap();
            assert_eq!(
                (fast.faces, fast.vertices, fast.edges),
                (full.faces, full.vertices, full.edges)
            );
            assert_eq!(fast.touches_wall, full.touches_wall);
            assert!(
                (fast.volume - full.volume).abs() <= 1e-12 * full.volume,
                "{} vs {}",
                fast.volume,
                full.volume
            );
            assert!((fast.area - full.area).abs() <= 1e-12 * full.area);
        }
    }
}
