//! The numbers-only records of plane sections (`visit_section_numbers`: what `section --summary`
//! and `section --out` without `--polygons` run) are the numbers of the full records
//! (`visit_sections_flat`), bit for bit, and neither depends on whether the cells are tested
//! against the planes before their clipping (`Tessellation::with_pre_clip_test`): walls,
//! periodic, an amplify guard, lattice seeds with exact ties, exact lattices; one plane, four,
//! 41 triples; id and spatial order; one and two threads.

use vorocosm::cells::Order;
use vorocosm::prelude::*;
use vorocosm::sections::plane::{visit_section_numbers, visit_sections_flat};
use vorocosm::sections::Plane;

mod section_cases;
use section_cases::plane_sets;

/// The shared section cases.
fn tessellations() -> Vec<(&'static str, Tessellation)> {
    section_cases::tessellations(41)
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
        for (k, planes) in plane_sets(&t, false, 9).iter().enumerate() {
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
