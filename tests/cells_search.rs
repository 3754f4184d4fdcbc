//! The neighbour search does not change the cells: the k-d tree search of clustered seeds, the
//! adapted grid of unevenly filled boxes (with its far k-d tree) and the uniform grid give the
//! same topology (faces, neighbours, vertex keys), bit-identical vertex positions, face areas
//! and normals (computed in canonical frames and orders), and the same volumes to rounding (the
//! volume's sum follows the order the faces were clipped in); strongly clustered seeds choose
//! the tree by themselves, unevenly filled ones the adapted grid.

use vorocosm::cells::{Cell, Order, Selection, VertexKey};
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
    // The cluster's cells agree with the uniform grid's search on the same seeds (the grid is
    // slow here but correct: compare a sample of cells, bit for bit).
    let g = Tessellation::new_grid(s, d).unwrap();
    assert!(!g.uses_kd_tree());
    for id in (0..3000u32).step_by(97) {
        let (a, b) = (t.cell(id).unwrap(), g.cell(id).unwrap());
        assert_eq!(exact_form(&a), exact_form(&b), "cell {id}");
        assert!((a.volume - b.volume).abs() <= 1e-12 * a.volume, "cell {id}");
    }
}

/// A cell's search-independent form: faces (neighbour, shift, area and normal bits) sorted, and
/// vertices (keys, position bits) sorted.
type ExactForm = (
    u32,
    Vec<(i64, [i32; 3], u64, [u64; 3])>,
    Vec<(Vec<VertexKey>, [u64; 3])>,
);

fn exact_form(c: &Cell) -> ExactForm {
    let mut f: Vec<_> = c
        .faces
        .iter()
        .map(|f| {
            (
                f.neighbor,
                f.shift,
                f.area.to_bits(),
                f.normal.map(f64::to_bits),
            )
        })
        .collect();
    f.sort_unstable();
    let mut v: Vec<_> = (0..c.n_vertices())
        .map(|k| (c.vertex_keys(k).to_vec(), c.vertices[k].map(f64::to_bits)))
        .collect();
    v.sort_unstable();
    (c.id, f, v)
}

/// Every cell of `a` and `b` (same seeds, different searches) in exact form, volumes to
/// rounding, and the summary path's numbers alike.
fn same_cells(a: &Tessellation, b: &Tessellation) {
    assert_eq!(a.len(), b.len());
    let mut sa = vorocosm::cells::Scratch::default();
    let mut sb = vorocosm::cells::Scratch::default();
    for id in 0..a.len() as u32 {
        let (x, y) = (
            a.cell_with(id, &mut sa).unwrap(),
            b.cell_with(id, &mut sb).unwrap(),
        );
        assert_eq!(exact_form(&x), exact_form(&y), "cell {id}");
        assert!(
            (x.volume - y.volume).abs() <= 1e-12 * x.volume,
            "cell {id} volume"
        );
        let (nx, ny) = (
            a.numbers_with(id, &mut sa).unwrap(),
            b.numbers_with(id, &mut sb).unwrap(),
        );
        assert_eq!(
            (nx.faces, nx.vertices, nx.edges),
            (ny.faces, ny.vertices, ny.edges)
        );
        assert!(
            (nx.volume - ny.volume).abs() <= 1e-12 * nx.volume,
            "cell {id} summary volume"
        );
    }
}

/// Seeds filling only part of their box (a survey's footprint in its bounding box): a thick
/// spherical shell's octant, uniform inside, and a few seeds scattered in the empty rest.
fn survey_like(n: usize, seed: u64) -> SeedSet {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut xyz = Vec::with_capacity(n);
    while xyz.len() < n {
        let p: [f64; 3] = std::array::from_fn(|_| rng.random::<f64>());
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        if (0.55..0.8).contains(&r) || rng.random::<f64>() < 0.002 {
            xyz.push(p);
        }
    }
    SeedSet::new(xyz)
}

#[test]
fn unevenly_filled_boxes_adapt_the_grid_and_keep_the_cells() {
    for d in [
        Domain::walls([0.0; 3], [1.0; 3]),
        Domain::periodic([0.0; 3], [1.0; 3]),
    ] {
        let s = survey_like(4000, 5);
        let a = Tessellation::new(s.clone(), d).unwrap();
        assert!(!a.uses_kd_tree());
        assert!(
            a.uses_far_tree(),
            "the survey-like box should adapt the grid"
        );
        same_cells(&a, &Tessellation::new_grid(s.clone(), d).unwrap());
        same_cells(&a, &Tessellation::new_kd(s, d).unwrap());
    }
    // Uniform seeds keep the plain grid (and so their outputs).
    let d = Domain::walls([0.0; 3], [1.0; 3]);
    let u = Tessellation::new(SeedSet::poisson(4000, &d.bounds, 3).unwrap(), d).unwrap();
    assert!(!u.uses_kd_tree() && !u.uses_far_tree());
}

#[test]
fn seeds_filling_a_slab_of_their_box_keep_the_resized_grid() {
    // Uniform seeds in a sixteenth of a cube (a survey padded to a cube): unbalanced blocks at
    // the mean density (`Σ c_b² / n` ≈ 33), balanced ones at the occupied density — the resized
    // grid with its far tree, not the single-block tree; the same cells as both.
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
    let xyz: Vec<[f64; 3]> = (0..4000)
        .map(|_| {
            let p: [f64; 3] = std::array::from_fn(|_| rng.random::<f64>());
            [p[0], p[1], p[2] / 16.0]
        })
        .collect();
    let s = SeedSet::new(xyz);
    for d in [
        Domain::walls([0.0; 3], [1.0; 3]),
        Domain::periodic([0.0; 3], [1.0; 3]),
    ] {
        let a = Tessellation::new(s.clone(), d).unwrap();
        assert!(!a.uses_kd_tree() && a.uses_far_tree());
        same_cells(&a, &Tessellation::new_grid(s.clone(), d).unwrap());
        same_cells(&a, &Tessellation::new_kd(s.clone(), d).unwrap());
    }
}

#[test]
fn clustered_seeds_same_cells_on_every_search() {
    // Thomas-clustered seeds (σ = 0.05 mean spacings: tight clumps) and a tight cluster with a
    // sparse background, walls and periodic: automatic, uniform grid and k-d tree agree.
    for d in [
        Domain::walls([0.0; 3], [2.0, 1.0, 1.5]),
        Domain::periodic([0.0; 3], [2.0, 1.0, 1.5]),
    ] {
        let s =
            SeedSet::clustered(3000, 150, 0.05 * (3.0f64 / 3000.0).cbrt(), &d.bounds, 8).unwrap();
        let a = Tessellation::new(s.clone(), d).unwrap();
        same_cells(&a, &Tessellation::new_grid(s.clone(), d).unwrap());
        same_cells(&a, &Tessellation::new_kd(s, d).unwrap());
    }
    let d = Domain::walls([0.0; 3], [1.0; 3]);
    let wide = SeedSet::poisson(20, &d.bounds, 6).unwrap();
    let tight = SeedSet::poisson(
        780,
        &vorocosm::geom::Aabb::new([0.3; 3], [0.3 + 1e-6; 3]),
        7,
    )
    .unwrap();
    let mut xyz = wide.xyz.clone();
    xyz.extend_from_slice(&tight.xyz);
    let s = SeedSet::new(xyz);
    let a = Tessellation::new(s.clone(), d).unwrap();
    assert!(a.uses_kd_tree());
    same_cells(&a, &Tessellation::new_grid(s, d).unwrap());
}
