//! The numbers-only records of plane sections (`visit_section_numbers`: what `section --summary`
//! and `section --out` without `--polygons` run) are the numbers of the full records
//! (`visit_sections_flat`), bit for bit, and neither depends on whether the cells are tested
//! against the planes before their clipping (`Tessellation::with_pre_clip_test`): walls,
//! periodic, an amplify guard, lattice seeds with exact ties, exact lattices; one plane, four,
//! 41 triples; id and spatial order; one and two threads.

use vorocosm::cells::Order;
use vorocosm::prelude::*;
use vorocosm::sections::plane::{
    analysis_box, random_triples, visit_section_numbers, visit_sections_flat,
};
use vorocosm::sections::Plane;

fn tessellations() -> Vec<(&'static str, Tessellation)> {
    let mut v = Vec::new();
    let walls = Domain::walls([0.0; 3], [6.0; 3]);
    let per = Domain::periodic([0.0; 3], [6.0; 3]);
    for (name, d) in [("walls", walls), ("periodic", per)] {
        let s = SeedSet::poisson(1000, &d.bounds, 41).unwrap();
        v.push((name, Tessellation::new(s, d).unwrap()));
    }
    let g = Domain::walls([0.0; 3], [5.0; 3])
        .with_amplify(vorocosm::cells::Amplify::volume(1.2))
        .unwrap();
    let s = SeedSet::poisson(800, &g.bounds, 42).unwrap();
    v.push(("amplify", Tessellation::new(s, g).unwrap()));
    let d = Domain::walls([0.0; 3], [4.0; 3]);
    let s = SeedSet::lattice(Lattice::Bcc, 5, &d.bounds).unwrap();
    v.push(("bcc seeds", Tessellation::new(s, d).unwrap()));
    v.push((
        "fcc periodic",
        Tessellation::lattice(Lattice::Fcc, 5, Domain::periodic([0.0; 3], [3.0; 3])).unwrap(),
    ));
    v
}

fn plane_sets(t: &Tessellation) -> Vec<Vec<Plane>> {
    let b = t.domain().bounds;
    let at = |k: usize, f: f64| b.lo[k] + f * (b.hi[k] - b.lo[k]);
    let n = [0.3, -0.5, 0.8];
    let c: [f64; 3] = std::array::from_fn(|k| at(k, 0.45));
    let oblique = Plane::new(n, n[0] * c[0] + n[1] * c[1] + n[2] * c[2]).unwrap();
    let axis = Plane::axis(2, at(2, 0.5)).unwrap();
    vec![
        vec![oblique],
        vec![
            axis,
            Plane::axis(0, at(0, 0.25)).unwrap(),
            oblique,
            Plane::new([-0.6, 0.2, 0.7], 0.1 * c[0] + 0.7 * c[2]).unwrap(),
        ],
        random_triples(41, &analysis_box(t), 9).unwrap(),
    ]
}

/// The numbers of every cell's polygons, by the full records and by the numbers-only ones
/// (Debug formatting shows every bit, the zeros' signs included).
fn numbers(t: &Tessellation, planes: &[Plane], order: Order) -> (Vec<String>, Vec<String>) {
    let mut full = Vec::new();
    visit_sections_flat(t, planes, order, |c| {
        assert_eq!(
            c.vertices.len(),
            c.meta.iter().map(|m| m.n_sides).sum::<usize>()
        );
        full.push(format!("{:?}", c.meta));
        Ok(())
    })
    .unwrap();
    let mut only = Vec::new();
    visit_section_numbers(t, planes, order, |m| {
        only.push(format!("{m:?}"));
        Ok(())
    })
    .unwrap();
    (full, only)
}

#[test]
fn section_numbers_equal_the_full_records_with_or_without_the_pre_clip_test() {
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for (name, t) in tessellations() {
        let forced: Vec<Tessellation> = [Some(true), Some(false)]
            .into_iter()
            .map(|on| {
                let (_, t2) = tessellations()
                    .into_iter()
                    .find(|(n, _)| *n == name)
                    .unwrap();
                t2.with_pre_clip_test(on)
            })
            .collect();
        for (k, planes) in plane_sets(&t).iter().enumerate() {
            for order in [Order::Id, Order::Spatial] {
                let (full, only) = numbers(&t, planes, order);
                assert!(
                    full.iter().any(|r| r != "[]"),
                    "{name}, plane set {k}: no polygon"
                );
                assert!(
                    full == only,
                    "{name}, plane set {k}, {order:?}: numbers ≠ records"
                );
                for (f, tf) in forced.iter().enumerate() {
                    let (full_f, only_f) = numbers(tf, planes, order);
                    assert!(
                        full_f == full,
                        "{name}, set {k}, {order:?}, forced {f}: records"
                    );
                    assert!(
                        only_f == only,
                        "{name}, set {k}, {order:?}, forced {f}: numbers"
                    );
                }
                let (full2, only2) = two.install(|| numbers(&t, planes, order));
                assert!(
                    full2 == full && only2 == only,
                    "{name}, plane set {k}, {order:?}: two threads"
                );
            }
        }
    }
}
