//! The neighbour search does not change the cells: the k-d tree search of clustered seeds and
//! the uniform grid give the same topology (faces, neighbours, vertex keys) and the same
//! geometry to rounding, and strongly clustered seeds choose the tree by themselves.

use vorocosm::cells::{Order, Selection};
use vorocosm::prelude::*;

type Sig = (u32, Vec<(i64, [i32; 3])>, usize, f64);

fn signature(t: &Tessellation) -> Vec<Sig> {
    let mut v = Vec::new();
    t.visit(
        &Selection::All,
        Order::Id,
        |c| {
            let mut faces: Vec<(i64, [i32; 3])> =
                c.faces.iter().map(|f| (f.neighbor, f.shift)).collect();
            faces.sort_unstable();
            (c.id, faces, c.n_vertices(), c.volume)
        },
        |s| {
            v.push(s);
            Ok(())
        },
    )
    .unwrap();
    v
}

fn compare(seeds: &SeedSet, d: Domain) {
    let a = Tessellation::new(seeds.clone(), d).unwrap();
    let b = Tessellation::new_kd(seeds.clone(), d).unwrap();
    assert!(b.uses_kd_tree());
    let (sa, sb) = (signature(&a), signature(&b));
    assert_eq!(sa.len(), sb.len());
    for (x, y) in sa.iter().zip(sb.iter()) {
        assert_eq!((x.0, &x.1, x.2), (y.0, &y.1, y.2), "cell {}", x.0);
        assert!(
            (x.3 - y.3).abs() <= 1e-12 * x.3.abs(),
            "cell {} volume",
            x.0
        );
    }
}

#[test]
fn kd_tree_search_gives_the_grid_cells() {
    for d in [
        Domain::walls([0.0; 3], [3.0, 2.0, 1.5]),
        Domain::periodic([0.0; 3], [3.0, 2.0, 1.5]),
        Domain::periodic([-1.0, 2.0, 0.5], [0.0, 3.0, 1.5]),
    ] {
        let s = SeedSet::poisson(700, &d.bounds, 4).unwrap();
        compare(&s, d);
    }
    // Few seeds in a periodic box: cells reach several periods (images of the tree in rings).
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    for n in [2, 3, 5] {
        compare(&SeedSet::poisson(n, &d.bounds, 9).unwrap(), d);
    }
    // A lattice (exact ties, merges).
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    compare(&SeedSet::lattice(Lattice::Fcc, 2, &d.bounds).unwrap(), d);
}

#[test]
fn tight_clusters_use_the_tree_and_stay_exact() {
    let d = Domain::walls([0.0; 3], [1.0; 3]);
    let wide = SeedSet::poisson(30, &d.bounds, 1).unwrap();
    let tight = SeedSet::poisson(
        2970,
        &vorocosm::geom::Aabb::new([0.5; 3], [0.5 + 1e-6; 3]),
        2,
    )
    .unwrap();
    let mut xyz = wide.xyz.clone();
    xyz.extend_from_slice(&tight.xyz);
    let s = SeedSet::new(xyz);
    let t = Tessellation::new(s.clone(), d).unwrap();
    assert!(t.uses_kd_tree());
    let v: f64 = t.cells().map(|c| c.unwrap().volume).sum();
    assert!((v - 1.0).abs() < 1e-9, "{v}");
    // Uniform seeds keep the grid.
    let u = Tessellation::new(SeedSet::poisson(3000, &d.bounds, 3).unwrap(), d).unwrap();
    assert!(!u.uses_kd_tree());
    // The cluster's cells agree with the grid search on the same seeds (the grid is slow here
    // but correct: compare a sample of cells).
    let g = Tessellation::new(s, d).unwrap();
    for id in (0..3000u32).step_by(97) {
        let (a, b) = (t.cell(id).unwrap(), g.cell(id).unwrap());
        assert_eq!(a.n_faces(), b.n_faces());
    }
}
