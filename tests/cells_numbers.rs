//! The per-cell numbers of the cells table (`vorocosm cells --out`): the summary fast path's
//! numbers ([`Tessellation::visit_numbers`]), whichever visit hands them out — id order in
//! windows computed in grid order, any selection order, or beside the full cell
//! ([`Tessellation::visit_with_numbers`]) — and in the order asked for.

use vorocosm::cells::stats::CellNumbers;
use vorocosm::prelude::*;

mod common;

fn poisson(n: usize, periodic: bool) -> Tessellation {
    let side = (n as f64).cbrt();
    let d = if periodic {
        Domain::periodic([0.0; 3], [side; 3])
    } else {
        Domain::walls([0.0; 3], [side; 3])
    };
    Tessellation::new(SeedSet::poisson(n, &d.bounds, 11).unwrap(), d).unwrap()
}

fn same(a: &CellNumbers, b: &CellNumbers) -> bool {
    a.volume.to_bits() == b.volume.to_bits()
        && a.area.to_bits() == b.area.to_bits()
        && (a.faces, a.vertices, a.edges, a.touches_wall)
            == (b.faces, b.vertices, b.edges, b.touches_wall)
}

/// The numbers of one cell on its own (`numbers_with`), the reference of every visit.
fn reference(t: &Tessellation) -> Vec<CellNumbers> {
    let mut s = vorocosm::cells::Scratch::default();
    (0..t.len() as u32)
        .map(|i| t.numbers_with(i, &mut s).unwrap())
        .collect()
}

/// A deterministic shuffle, with some ids repeated.
fn shuffled(n: u32) -> Vec<u32> {
    common::shuffled(n, 7, 0x9e37_79b9_7f4a_7c15u64)
}

#[test]
fn id_order_windows_hand_out_the_summary_numbers_in_id_order() {
    for periodic in [false, true] {
        // 20,000 cells: three windows of the smallest size (8,192 cells), and one of the default.
        let t = poisson(20_000, periodic).with_id_window_bytes(1);
        let want = reference(&t);
        for t in [t, poisson(20_000, periodic)] {
            let mut next = 0u32;
            t.visit_seed_numbers(&Selection::All, Order::Id, |id, p, n| {
                assert_eq!(id, next, "id order");
                assert_eq!(*p, t.seed(id));
                assert!(same(n, &want[id as usize]), "cell {id}");
                next += 1;
                Ok(())
            })
            .unwrap();
            assert_eq!(next, 20_000);
            let mut k = 0usize;
            t.visit_numbers(&Selection::All, Order::Id, |n| {
                assert!(same(&n, &want[k]), "cell {k}");
                k += 1;
                Ok(())
            })
            .unwrap();
            assert_eq!(k, 20_000);
        }
    }
}

#[test]
fn shuffled_ids_come_back_in_their_order_across_windows() {
    let t = poisson(20_000, false).with_id_window_bytes(1);
    let want = reference(&t);
    let ids = shuffled(20_000);
    let sel = Selection::Ids(ids.clone());
    let mut got = Vec::new();
    t.visit_seed_numbers(&sel, Order::Id, |id, _, n| {
        assert!(same(n, &want[id as usize]), "cell {id}");
        got.push(id);
        Ok(())
    })
    .unwrap();
    assert_eq!(got, ids);
    // Spatial order: the grid's; the same numbers.
    let spatial = t.selection_ids(&Selection::All, Order::Spatial).unwrap();
    let mut k = 0usize;
    t.visit_seed_numbers(&Selection::All, Order::Spatial, |id, _, n| {
        assert_eq!(id, spatial[k]);
        assert!(same(n, &want[id as usize]), "cell {id}");
        k += 1;
        Ok(())
    })
    .unwrap();
}

#[test]
fn full_cells_come_with_the_summary_numbers_of_the_same_clipping() {
    // Poisson cells (fast numbers) and exact lattices (degenerate: the finished cell's numbers).
    let lattices = [
        Tessellation::lattice(Lattice::Fcc, 4, Domain::periodic([0.0; 3], [1.0; 3])).unwrap(),
        Tessellation::lattice(Lattice::Bcc, 3, Domain::walls([0.0; 3], [1.0; 3])).unwrap(),
    ];
    for t in [poisson(3_000, false), poisson(3_000, true)]
        .into_iter()
        .chain(lattices)
    {
        let want = reference(&t);
        let mut k = 0u32;
        t.visit_with_numbers(
            &Selection::All,
            Order::Id,
            |n, c| (*n, c.clone()),
            |(n, c)| {
                assert_eq!(c.id, k);
                assert!(same(&n, &want[k as usize]), "cell {k}");
                let full = t.cell(k).unwrap();
                assert_eq!(c.volume.to_bits(), full.volume.to_bits());
                assert_eq!(c.vertices, full.vertices);
                assert_eq!(
                    (n.faces, n.vertices, n.edges, n.touches_wall),
                    (
                        c.n_faces() as u32,
                        c.n_vertices() as u32,
                        c.n_edges as u32,
                        c.touches_wall
                    )
                );
                assert!((n.volume - c.volume).abs() <= 1e-13 * c.volume, "cell {k}");
                assert!((n.area - c.area).abs() <= 1e-13 * c.area, "cell {k}");
                k += 1;
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(k as usize, t.len());
    }
}
