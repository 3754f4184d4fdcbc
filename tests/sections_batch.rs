//! The plane sections of a visit by more than three planes clip a batch of cells before sectioning them
//! (`Tessellation::with_section_batch`, default `config::SECTION_BATCH_CELLS`): whatever the
//! batch size, the thread count and the visit order, the records are those of one cell at a
//! time and those of every finished cell, bit for bit (planes, triples, walls, periodic, an
//! amplify guard, lattices through vertices and faces).

use vorocosm::cells::{Order, Selection};
use vorocosm::prelude::*;
use vorocosm::sections::plane::{
    section_cell_into, visit_sections_flat, with_scratch, CellSections,
};
use vorocosm::sections::Plane;

mod section_cases;
use section_cases::plane_sets;

/// The test's tessellations, each built with `batch` cells per batch.
fn tessellations(batch: usize) -> Vec<(&'static str, Tessellation)> {
    let mut v = section_cases::tessellations(31);
    v.push((
        "bcc walls",
        Tessellation::lattice(Lattice::Bcc, 6, Domain::walls([1.0; 3], [4.0; 3])).unwrap(),
    ));
    v.into_iter()
        .map(|(n, t)| (n, t.with_section_batch(batch)))
        .collect()
}

/// Every bit of a record (Debug formatting shows the numbers' bits and the zeros' signs).
fn records(t: &Tessellation, planes: &[Plane], order: Order) -> (Vec<String>, usize) {
    let mut out = Vec::new();
    let mut polys = 0usize;
    visit_sections_flat(t, planes, order, |c| {
        polys += c.meta.len();
        out.push(format!("{c:?}"));
        Ok(())
    })
    .unwrap();
    (out, polys)
}

#[test]
fn batched_sections_equal_one_cell_at_a_time_and_finished_cells() {
    let one = tessellations(1);
    let batched: Vec<Vec<(&str, Tessellation)>> = [16, 3].into_iter().map(tessellations).collect();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for (i, (name, t1)) in one.iter().enumerate() {
        for (k, planes) in plane_sets(t1, true, 7).iter().enumerate() {
            let (want, polys) = records(t1, planes, Order::Id);
            assert!(polys > 0, "{name}, plane set {k}: no polygon");
            // One cell at a time against every finished cell.
            let mut full = Vec::new();
            t1.visit(
                &Selection::All,
                Order::Id,
                |c| {
                    with_scratch(|s| {
                        let mut out = CellSections::default();
                        section_cell_into(t1, c, planes, s, &mut out).unwrap();
                        format!("{out:?}")
                    })
                },
                |r| {
                    full.push(r);
                    Ok(())
                },
            )
            .unwrap();
            assert!(
                want == full,
                "{name}, plane set {k}: unbatched ≠ finished cells"
            );
            let (want_sp, _) = records(t1, planes, Order::Spatial);
            for ts in &batched {
                let t = &ts[i].1;
                for (order, w) in [(Order::Id, &want), (Order::Spatial, &want_sp)] {
                    let (got, _) = records(t, planes, order);
                    assert!(
                        got == *w,
                        "{name}, plane set {k}, {order:?}: batched ≠ one cell at a time"
                    );
                    let (got2, _) = two.install(|| records(t, planes, order));
                    assert!(got2 == *w, "{name}, plane set {k}, {order:?}: two threads");
                }
            }
        }
    }
}
