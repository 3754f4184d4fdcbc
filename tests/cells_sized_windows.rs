//! Id-order visits of measured products ([`Tessellation::visit_sized`],
//! [`Tessellation::visit_with_numbers_sized`]: encoded face rows, mesh pieces) compute windows of
//! cells sized by a byte budget in grid order and hand them out in the visit order: the same
//! products in the same order as [`Tessellation::visit`], whatever the budget. Their faces-only
//! forms ([`Tessellation::visit_faces_sized`], [`Tessellation::visit_faces_with_numbers_sized`])
//! hand out the full cells' faces bit for bit.

use vorocosm::prelude::*;

mod common;

fn poisson(n: usize, periodic: bool) -> Tessellation {
    let side = (n as f64).cbrt();
    let d = if periodic {
        Domain::periodic([0.0; 3], [side; 3])
    } else {
        Domain::walls([0.0; 3], [side; 3])
    };
    Tessellation::new(SeedSet::poisson(n, &d.bounds, 23).unwrap(), d).unwrap()
}

/// What a visitor keeps of a cell: its id and every output bit of its faces and vertices.
fn digest(c: &Cell) -> (u32, Vec<u64>) {
    let mut v: Vec<u64> = c.vertices.iter().flatten().map(|x| x.to_bits()).collect();
    for f in &c.faces {
        v.push(f.neighbor as u64);
        v.push(f.area.to_bits());
        v.extend(f.normal.iter().map(|x| x.to_bits()));
    }
    v.push(c.volume.to_bits());
    (c.id, v)
}

fn bytes(d: &(u32, Vec<u64>)) -> usize {
    d.1.capacity() * 8
}

/// A deterministic shuffle, with some ids repeated.
fn shuffled(n: u32) -> Vec<u32> {
    common::shuffled(n, 5, 0x2545_f491_4f6c_dd1du64)
}

fn collect_plain(t: &Tessellation, sel: &Selection) -> Vec<(u32, Vec<u64>)> {
    let mut out = Vec::new();
    t.visit(sel, Order::Id, digest, |d| {
        out.push(d);
        Ok(())
    })
    .unwrap();
    out
}

fn collect_sized(t: &Tessellation, sel: &Selection) -> Vec<(u32, Vec<u64>)> {
    let mut out = Vec::new();
    t.visit_sized(sel, Order::Id, digest, bytes, |d| {
        out.push(d);
        Ok(())
    })
    .unwrap();
    out
}

#[test]
fn sized_windows_hand_out_the_cells_of_visit_in_its_order() {
    for periodic in [false, true] {
        // 20,000 cells: windows of the smallest size (8,192 cells), the default budget (the
        // first window 8,192 cells, then the rest at once), and one budget in between (windows
        // of ~10,000 cells after the first).
        let want = collect_plain(&poisson(20_000, periodic), &Selection::All);
        assert_eq!(want.len(), 20_000);
        assert!(want.iter().enumerate().all(|(i, d)| d.0 == i as u32));
        for budget in [1usize, 10_000 * 1_600, 64 << 20] {
            let t = poisson(20_000, periodic).with_id_window_bytes(budget);
            assert!(
                collect_sized(&t, &Selection::All) == want,
                "budget {budget}"
            );
        }
    }
}

#[test]
fn sized_windows_keep_a_shuffled_selection_with_repeats() {
    let t = poisson(12_000, false).with_id_window_bytes(9_000 * 1_600);
    let ids = shuffled(12_000);
    let sel = Selection::Ids(ids.clone());
    let got = collect_sized(&t, &sel);
    assert_eq!(got.iter().map(|d| d.0).collect::<Vec<_>>(), ids);
    assert!(got == collect_plain(&t, &sel));
}

#[test]
fn sized_windows_with_numbers_are_visit_with_numbers() {
    let t = poisson(10_000, true).with_id_window_bytes(4_000 * 1_600);
    let key = |n: &vorocosm::cells::stats::CellNumbers, c: &Cell| {
        let (id, mut v) = digest(c);
        v.push(n.volume.to_bits());
        v.push(n.area.to_bits());
        (id, v)
    };
    let mut want = Vec::new();
    t.visit_with_numbers(&Selection::All, Order::Id, key, |d| {
        want.push(d);
        Ok(())
    })
    .unwrap();
    let mut got = Vec::new();
    t.visit_with_numbers_sized(&Selection::All, Order::Id, key, bytes, |d| {
        got.push(d);
        Ok(())
    })
    .unwrap();
    assert_eq!(got.len(), 10_000);
    assert!(got == want);
}

#[test]
fn a_failing_sink_stops_a_sized_visit() {
    let t = poisson(20_000, false);
    let mut seen = 0u32;
    let r = t.visit_sized(&Selection::All, Order::Id, digest, bytes, |d| {
        assert_eq!(d.0, seen);
        seen += 1;
        if seen == 15_000 {
            return Err(vorocosm::Error::Internal("stop".into()));
        }
        Ok(())
    });
    assert!(r.is_err());
    assert_eq!(seen, 15_000);
}

/// What a visitor of the faces keeps of a cell: every bit of its faces, their loops, its
/// surface area, edges and wall flag.
fn face_digest(c: &Cell) -> (u32, Vec<u64>) {
    let mut v: Vec<u64> = Vec::new();
    for (i, f) in c.faces.iter().enumerate() {
        v.push(f.neighbor as u64);
        v.extend(f.shift.iter().map(|&s| s as u64));
        v.push(f.area.to_bits());
        v.extend(f.normal.iter().map(|x| x.to_bits()));
        v.extend(c.face_vertices(i).iter().map(|&k| u64::from(k)));
    }
    v.push(c.area.to_bits());
    v.push(c.n_edges as u64);
    v.push(u64::from(c.touches_wall));
    (c.id, v)
}

/// Poisson walls and periodic, an FCC lattice (every cell merged from perturbation splits) and
/// amplified seeds (an analysis box: the frame and the reported subset).
fn face_cases() -> Vec<Tessellation> {
    let d = Domain::walls([0.0; 3], [9.0; 3]);
    let amplified = Tessellation::new(SeedSet::poisson(900, &d.bounds, 5).unwrap(), d)
        .unwrap()
        .with_inner(Aabb {
            lo: [1.5; 3],
            hi: [7.5; 3],
        })
        .unwrap();
    vec![
        poisson(6_000, false).with_id_window_bytes(2_000 * 1_600),
        poisson(6_000, true),
        Tessellation::lattice(Lattice::Fcc, 5, Domain::periodic([0.0; 3], [1.0; 3])).unwrap(),
        Tessellation::lattice(Lattice::Bcc, 4, Domain::walls([0.0; 3], [2.0; 3])).unwrap(),
        amplified,
    ]
}

#[test]
fn faces_only_visits_hand_out_the_full_cells_faces() {
    for t in face_cases() {
        let mut want = Vec::new();
        t.visit(&Selection::All, Order::Id, face_digest, |d| {
            want.push(d);
            Ok(())
        })
        .unwrap();
        let mut got = Vec::new();
        t.visit_faces_sized(&Selection::All, Order::Id, face_digest, bytes, |d| {
            got.push(d);
            Ok(())
        })
        .unwrap();
        assert!(!want.is_empty());
        assert!(got == want);
        // The faces-only cell says what it does not hold.
        t.visit_faces_sized(
            &Selection::All,
            Order::Id,
            |c| c.vertices.is_empty() && c.vkeys.is_empty() && c.volume.is_nan(),
            |_| 0,
            |empty| {
                assert!(empty);
                Ok(())
            },
        )
        .unwrap();
        let key = |n: &vorocosm::cells::stats::CellNumbers, c: &Cell| {
            let (id, mut v) = face_digest(c);
            v.extend([n.volume, n.area].map(f64::to_bits));
            v.extend([n.faces, n.vertices, n.edges].map(u64::from));
            (id, v)
        };
        let mut want = Vec::new();
        t.visit_with_numbers(&Selection::All, Order::Id, key, |d| {
            want.push(d);
            Ok(())
        })
        .unwrap();
        let mut got = Vec::new();
        t.visit_faces_with_numbers_sized(&Selection::All, Order::Id, key, bytes, |d| {
            got.push(d);
            Ok(())
        })
        .unwrap();
        assert!(got == want);
    }
}
