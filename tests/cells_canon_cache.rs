//! The finish's cache of canonical vertex positions (`finish::CanonCache`) never changes a
//! cell: cells finished with a warm cache (a grid-order visit, where neighbouring cells share
//! most vertices) are bit for bit the cells finished from scratch, and a thread that finishes
//! cells of several tessellations in turn never hands one tessellation's positions to another.

use vorocosm::cells::Scratch;
use vorocosm::prelude::*;

/// Every field of the cell, bits included (`{:?}` of an `f64` is its shortest round-trip form,
/// with the sign of zero).
fn bits(c: &Cell) -> String {
    format!("{c:?}")
}

/// The cell of `id` finished from a fresh scratch (an empty cache).
fn fresh(t: &Tessellation, id: u32) -> Cell {
    t.cell_with(id, &mut Scratch::default()).unwrap()
}

fn tessellations() -> Vec<(&'static str, Tessellation)> {
    let unit = Domain::cube(1.0);
    let periodic = Domain::periodic([0.0; 3], [1.0; 3]);
    let b = unit.bounds;
    vec![
        (
            "poisson walls",
            Tessellation::new(SeedSet::poisson(3000, &b, 11).unwrap(), unit).unwrap(),
        ),
        (
            "poisson periodic",
            Tessellation::new(SeedSet::poisson(3000, &b, 12).unwrap(), periodic).unwrap(),
        ),
        (
            "clustered periodic",
            Tessellation::new(
                SeedSet::clustered(3000, 30, 1e-3, &b, 13).unwrap(),
                periodic,
            )
            .unwrap(),
        ),
        (
            "fcc periodic (merged vertices)",
            Tessellation::new(SeedSet::lattice(Lattice::Fcc, 5, &b).unwrap(), periodic).unwrap(),
        ),
        (
            "bcc lattice frame",
            Tessellation::lattice(Lattice::Bcc, 5, Domain::cube(2.0)).unwrap(),
        ),
    ]
}

#[test]
fn grid_order_visit_is_the_cells_from_scratch() {
    for (name, t) in tessellations() {
        let mut got: Vec<(u32, String)> = Vec::new();
        t.visit(
            &Selection::All,
            Order::Spatial,
            |c| (c.id, bits(c)),
            |x| {
                got.push(x);
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(got.len(), t.len(), "{name}");
        for (id, b) in got {
            assert_eq!(b, bits(&fresh(&t, id)), "{name}: cell {id}");
        }
    }
}

#[test]
fn one_scratch_over_two_tessellations_keeps_them_apart() {
    // Two tessellations with the same topology almost everywhere (the second's seeds moved by
    // a tiny amount): the same vertex keys, other positions. One scratch finishes a cell of
    // each in turn (and `Tessellation::cell` this thread's scratch), so a stale cache would
    // hand the first's positions to the second.
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let a = SeedSet::poisson(2000, &d.bounds, 21).unwrap();
    let moved: Vec<[f64; 3]> = a
        .xyz
        .iter()
        .map(|p| p.map(|x| (x + 1e-9).min(1.0 - 1e-9)))
        .collect();
    let ta = Tessellation::from_points(&a.xyz, d).unwrap();
    let tb = Tessellation::from_points(&moved, d).unwrap();
    let mut s = Scratch::default();
    for id in 0..ta.len() as u32 {
        let ca = ta.cell_with(id, &mut s).unwrap();
        let cb = tb.cell_with(id, &mut s).unwrap();
        assert_eq!(bits(&ca), bits(&fresh(&ta, id)), "first, cell {id}");
        assert_eq!(bits(&cb), bits(&fresh(&tb, id)), "second, cell {id}");
        assert_eq!(bits(&ta.cell(id).unwrap()), bits(&ca), "first, cell {id}");
        assert_eq!(bits(&tb.cell(id).unwrap()), bits(&cb), "second, cell {id}");
    }
}
