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
