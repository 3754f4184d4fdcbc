//! Lattices give the exact polyhedra: cubes, truncated octahedra, rhombic dodecahedra; with tiny
//! perturbations and at any scale every invariant still holds.
//!
//! A lattice is exactly degenerate only when its coordinates are exact binary numbers (spacing
//! dyadic, e.g. side 1 and K a power of two). With K = 3 the rounded FCC coordinates are a
//! slightly perturbed lattice, and the exact engine faithfully reports its tiny real faces; the
//! `non_dyadic_lattice_is_a_perturbed_lattice` test shows that case.

use vorocosm::cells::validate::validate_tessellation;
use vorocosm::geom::predicates::exact_path_counters;
use vorocosm::prelude::*;

fn face_sizes(c: &Cell) -> Vec<usize> {
    let mut v: Vec<usize> = (0..c.n_faces()).map(|f| c.face_vertices(f).len()).collect();
    v.sort_unstable();
    v
}

fn run(kind: Lattice, k: usize, domain: Domain) -> Vec<Cell> {
    let s = SeedSet::lattice(kind, k, &domain.bounds).unwrap();
    let t = Tessellation::new(s, domain).unwrap();
    let rep = validate_tessellation(&t).unwrap();
    let rel = (rep.volume_sum - rep.domain_volume).abs() / rep.domain_volume;
    assert!(rel < 1e-12, "{kind:?} volume sum rel err {rel:e}");
    assert_eq!(
        rep.max_twin_area_rel_diff, 0.0,
        "twin faces must have identical areas"
    );
    t.cells().map(|c| c.unwrap()).collect()
}

#[test]
fn sc_periodic_gives_cubes() {
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    for c in run(Lattice::Sc, 8, d) {
        assert_eq!(
            (c.n_faces(), c.n_vertices(), c.n_edges),
            (6, 8, 12),
            "cell {}",
            c.id
        );
        assert_eq!(face_sizes(&c), vec![4; 6]);
        assert!((c.volume - 1.0 / 512.0).abs() < 1e-15);
    }
}

#[test]
fn sc_walls_gives_cubes() {
    let d = Domain::walls([-1.0, 0.0, 2.0], [1.0, 2.0, 4.0]);
    for c in run(Lattice::Sc, 4, d) {
        assert_eq!(
            (c.n_faces(), c.n_vertices(), c.n_edges),
            (6, 8, 12),
            "cell {}",
            c.id
        );
        assert!((c.volume - 8.0 / 64.0).abs() < 1e-14);
    }
}

#[test]
fn bcc_periodic_gives_truncated_octahedra() {
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    for c in run(Lattice::Bcc, 4, d) {
        assert_eq!(
            (c.n_faces(), c.n_vertices(), c.n_edges),
            (14, 24, 36),
            "cell {}",
            c.id
        );
        let mut want = vec![4; 6];
        want.extend(vec![6; 8]);
        assert_eq!(face_sizes(&c), want);
        assert!((c.volume - 1.0 / 128.0).abs() < 1e-15);
    }
}

#[test]
fn fcc_periodic_gives_rhombic_dodecahedra() {
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    for c in run(Lattice::Fcc, 4, d) {
        assert_eq!(
            (c.n_faces(), c.n_vertices(), c.n_edges),
            (12, 14, 24),
            "cell {}",
            c.id
        );
        assert_eq!(face_sizes(&c), vec![4; 12]);
        assert!((c.volume - 1.0 / 256.0).abs() < 1e-15);
    }
}

#[test]
fn perturbed_lattices_at_all_scales() {
    for &side in &[1e-3, 1.0, 1e3] {
        for &amp in &[1e-14, 1e-10, 1e-6] {
            for kind in [Lattice::Sc, Lattice::Bcc, Lattice::Fcc] {
                for periodic in [false, true] {
                    let b = Aabb::new([0.0; 3], [side; 3]);
                    let k = 3;
                    let s = SeedSet::lattice(kind, k, &b).unwrap();
                    let h = side / k as f64;
                    let s = s.perturbed(amp, [h; 3], &b, 99).unwrap();
                    let d = if periodic {
                        Domain::periodic(b.lo, b.hi)
                    } else {
                        Domain::walls(b.lo, b.hi)
                    };
                    let t = Tessellation::new(s, d).unwrap();
                    let rep = validate_tessellation(&t).unwrap_or_else(|e| {
                        panic!("{kind:?} side {side} amp {amp} periodic {periodic}: {e}")
                    });
                    let rel = (rep.volume_sum - rep.domain_volume).abs() / rep.domain_volume;
                    assert!(rel < 1e-12, "{kind:?} side {side} amp {amp}: {rel:e}");
                }
            }
        }
    }
    assert_eq!(exact_path_counters().2, 0);
}

#[test]
fn non_dyadic_lattice_is_a_perturbed_lattice() {
    // h/4 = 1/12 is not a binary number: the rounded lattice is not degenerate, and the cells
    // carry real faces of area ~1e-33 where the exact lattice would have 4-valent vertices.
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let s = SeedSet::lattice(Lattice::Fcc, 3, &d.bounds).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    validate_tessellation(&t).unwrap();
    let c = t.cell(0).unwrap();
    let tiny = c.faces.iter().filter(|f| f.area < 1e-20).count();
    assert!(tiny > 0 && c.n_faces() > 12);
    assert_eq!(c.faces.iter().filter(|f| f.area >= 1e-20).count(), 12);
    // Volume of the rhombic dodecahedron of the FCC cell with cube side h = 1/3: h³/4.
    assert!((c.volume - 1.0 / 108.0).abs() < 1e-15);
}
