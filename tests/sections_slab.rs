//! Sections by few planes in walls clip only the seeds of the planes' slabs (the seeds near a
//! plane, found from the grid's blocks near it; every other cell is skipped without any work of
//! its own). Their records must be identical, bit for bit and cell for cell, to sectioning every
//! finished cell, in id and in spatial order: on planes through the grid's block boundaries,
//! through seeds, next to walls, oblique, under an amplify guard, off-origin boxes, lattice seeds
//! with exact ties (degenerate cells, finished before their sections) and a sparse region.

use vorocosm::cells::Amplify;
use vorocosm::geom::Vec3;
use vorocosm::prelude::*;
use vorocosm::sections::plane::{
    section_cell_into, visit_sections_flat, with_scratch, CellSections,
};
use vorocosm::sections::Plane;
use vorocosm::seeds::grid::Grid;

fn record_bits(c: &CellSections) -> Vec<u64> {
    let mut out = Vec::new();
    for (m, vs, tags) in c.iter() {
        out.extend([
            m.plane as u64,
            m.cell as u64,
            m.n_sides as u64,
            m.boundary as u64,
            m.area.to_bits(),
            m.perimeter.to_bits(),
        ]);
        out.extend(m.shift.iter().map(|&s| s as u64));
        out.extend(vs.iter().flat_map(|v| v.iter().map(|&x| x.to_bits())));
        out.push(tags.len() as u64);
    }
    out
}

/// The records of the streaming visit and of every finished cell, in `order`.
fn both(t: &Tessellation, planes: &[Plane], order: Order) -> (Vec<Vec<u64>>, Vec<Vec<u64>>) {
    let mut fast = Vec::new();
    visit_sections_flat(t, planes, order, |c| {
        fast.push(record_bits(&c));
        Ok(())
    })
    .unwrap();
    let mut full = Vec::new();
    t.visit(
        &Selection::All,
        order,
        |c| {
            with_scratch(|s| {
                let mut out = CellSections::default();
                section_cell_into(t, c, planes, s, &mut out).unwrap();
                record_bits(&out)
            })
        },
        |r| {
            full.push(r);
            Ok(())
        },
    )
    .unwrap();
    (fast, full)
}

struct Case {
    name: &'static str,
    t: Tessellation,
    /// The seeds and box of the grid (to place planes on its block boundaries).
    xyz: Vec<Vec3>,
    bounds: Aabb,
}

fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    let mut push = |name, seeds: SeedSet, d: Domain| {
        let xyz = seeds.xyz.clone();
        let bounds = d.bounds;
        v.push(Case {
            name,
            t: Tessellation::new(seeds, d).unwrap(),
            xyz,
            bounds,
        });
    };
    let d = Domain::walls([0.0; 3], [9.0; 3]);
    push("walls", SeedSet::poisson(1500, &d.bounds, 31).unwrap(), d);
    let d = Domain::walls([-3.0, 1.0, 2.0], [6.0, 10.0, 8.5]);
    push(
        "off-origin",
        SeedSet::poisson(1300, &d.bounds, 32).unwrap(),
        d,
    );
    let d = Domain::walls([0.0; 3], [8.0; 3])
        .with_amplify(Amplify::volume(1.2))
        .unwrap();
    push("amplify", SeedSet::poisson(1400, &d.bounds, 33).unwrap(), d);
    // Lattice seeds (not the lattice frame): exact ties, degenerate cells.
    let d = Domain::walls([0.0; 3], [6.0; 3]);
    push(
        "bcc seeds",
        SeedSet::lattice(Lattice::Bcc, 6, &d.bounds).unwrap(),
        d,
    );
    // A sparse slab: large cells there, lattice points far from seeds.
    let d = Domain::walls([0.0; 3], [9.0; 3]);
    let mut s = SeedSet::poisson(1500, &d.bounds, 34).unwrap();
    s.xyz.retain(|p| !(p[2] > 4.0 && p[2] < 5.5) || p[0] > 6.0);
    push("sparse", s, d);
    v
}

#[test]
fn few_plane_sections_equal_every_finished_cell() {
    for case in cases() {
        let t = &case.t;
        let b = case.bounds;
        let ab = vorocosm::sections::plane::analysis_box(t);
        let g = Grid::new(&case.xyz, b);
        let edge = |k: usize, j: usize| b.lo[k] + j as f64 * g.bw[k];
        let c: Vec3 = std::array::from_fn(|k| 0.5 * (ab.lo[k] + ab.hi[k]));
        let seed = case.xyz[case.xyz.len() / 2];
        let mut sets: Vec<Vec<Plane>> = vec![
            // Through block boundaries, along each axis.
            vec![Plane::axis(2, edge(2, g.nb[2] / 2)).unwrap()],
            vec![
                Plane::axis(0, edge(0, 1)).unwrap(),
                Plane::axis(1, edge(1, g.nb[1] - 2)).unwrap(),
            ],
            // Through a seed; next to a wall of the analysis box.
            vec![Plane::axis(1, seed[1]).unwrap()],
            vec![Plane::axis(0, ab.lo[0] + 1e-3).unwrap()],
            // Oblique, and three at once (two of them crossing).
            vec![Plane::through([0.3, -0.5, 0.8], &c).unwrap()],
            vec![
                Plane::through([1.0, 1.0, 0.0], &c).unwrap(),
                Plane::through([0.0, 1.0, -2.0], &seed).unwrap(),
                Plane::axis(2, c[2] + 0.37).unwrap(),
            ],
        ];
        sets.push(vorocosm::sections::plane::random_triples(1, &ab, 7).unwrap());
        for planes in &sets {
            for order in [Order::Id, Order::Spatial] {
                let (fast, full) = both(t, planes, order);
                assert_eq!(fast.len(), full.len(), "{}", case.name);
                let cut = full.iter().filter(|r| !r.is_empty()).count();
                assert!(cut > 0, "{}: no polygon", case.name);
                assert_eq!(fast, full, "{}: {planes:?} {order:?}", case.name);
            }
        }
    }
}

/// The same on a two-thread pool (the candidates' cells are clipped in parallel, and the skipped
/// ones are interleaved in the visit order by the sink's thread).
#[test]
fn few_plane_sections_equal_on_two_threads() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        for case in cases().into_iter().take(3) {
            let ab = vorocosm::sections::plane::analysis_box(&case.t);
            let c: Vec3 = std::array::from_fn(|k| 0.5 * (ab.lo[k] + ab.hi[k]));
            let planes = vec![
                Plane::through([0.2, 0.9, -0.4], &c).unwrap(),
                Plane::axis(0, c[0] - 1.1).unwrap(),
            ];
            for order in [Order::Id, Order::Spatial] {
                let (fast, full) = both(&case.t, &planes, order);
                assert_eq!(fast, full, "{}", case.name);
            }
        }
    });
}
