//! The face mesh of a full tessellation in a box is closed and exactly welded: read back from
//! the written PLY with an independent reader, every cell's faces form a closed oriented surface,
//! interior faces are written once and shared by exactly two cells, every edge lies in at least
//! three faces (except the box's own edges, in exactly two wall faces), V − E + F − C = 1, the
//! divergence-theorem volumes sum to the box volume, and the number of welded points equals the
//! number of distinct Voronoi vertices.

mod mesh_readers;
use mesh_readers::{closed_surface, polyhedron_volume, read_ply, ReadMesh};
use std::collections::{HashMap, HashSet};
use vorocosm::io::mesh::{build_mesh, Mesh, MeshSelection};
use vorocosm::io::ply::write_ply;
use vorocosm::prelude::*;

fn tess(seeds: SeedSet, d: Domain) -> Tessellation {
    Tessellation::new(seeds, d).unwrap()
}

fn ply_roundtrip(m: &Mesh) -> ReadMesh {
    let mut buf = Vec::new();
    write_ply(&mut buf, m, false).unwrap();
    read_ply(&buf)
}

/// Distinct vertex positions over all cells (bit patterns): an independent count of the Voronoi
/// vertices in a box with walls, where a vertex has the same bits in every cell.
fn distinct_positions(t: &Tessellation) -> usize {
    let mut s = HashSet::new();
    for c in t.cells() {
        for v in c.unwrap().vertices {
            s.insert(v.map(f64::to_bits));
        }
    }
    s.len()
}

struct Report {
    read: ReadMesh,
    points: usize,
    faces: usize,
    volume: f64,
}

fn check_closed(t: &Tessellation) -> Report {
    let m = build_mesh(t, &MeshSelection::All, true).unwrap();
    let r = ply_roundtrip(&m);
    let cell = &r.data["cell"];
    let nb = &r.data["neighbor"];
    let area = &r.data["area"];
    assert_eq!(r.faces.len(), cell.len());
    assert_eq!(r.faces.len(), area.len());
    // Independent face counts from the cells.
    let (mut half_interior, mut walls, mut n_cells) = (0usize, 0usize, 0usize);
    for c in t.cells() {
        let c = c.unwrap();
        n_cells += 1;
        for f in &c.faces {
            if f.neighbor >= 0 {
                half_interior += 1;
            } else {
                walls += 1;
            }
        }
    }
    assert_eq!(half_interior % 2, 0);
    assert_eq!(r.faces.len(), half_interior / 2 + walls, "each face once");
    // Interior faces: one record per unordered pair of cells, never twice.
    let mut pairs = HashSet::new();
    for f in 0..r.faces.len() {
        let (a, b) = (cell[f] as i64, nb[f] as i64);
        if b >= 0 {
            assert_ne!(a, b);
            assert!(
                pairs.insert((a.min(b), a.max(b))),
                "face {a}|{b} written twice"
            );
        }
    }
    // Per cell: its faces (reversed where it is the neighbour) are a closed oriented surface.
    let mut of_cell: HashMap<i64, Vec<Vec<usize>>> = HashMap::new();
    for (f, loop_) in r.faces.iter().enumerate() {
        of_cell
            .entry(cell[f] as i64)
            .or_default()
            .push(loop_.clone());
        if nb[f] >= 0.0 {
            let mut rev = loop_.clone();
            rev.reverse();
            of_cell.entry(nb[f] as i64).or_default().push(rev);
        }
    }
    assert_eq!(of_cell.len(), n_cells);
    let mut vol = Vec::new();
    for (id, faces) in &of_cell {
        let (v, e, fc) = closed_surface(faces).unwrap_or_else(|e| panic!("cell {id}: {e}"));
        assert_eq!(v + fc, e + 2, "cell {id}: Euler");
        let refs: Vec<&[usize]> = faces.iter().map(|f| f.as_slice()).collect();
        vol.push((*id, polyhedron_volume(&r.points, &refs)));
    }
    vol.sort_by_key(|x| x.0);
    let total: f64 = vol.iter().map(|x| x.1).sum();
    let bv = t.domain().volume();
    assert!(
        ((total - bv) / bv).abs() < 1e-12,
        "Σ divergence volumes {total} vs box {bv}"
    );
    // Edges: ≥ 3 faces, except the box's edges (two wall faces of different walls).
    let mut edge_faces: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (f, l) in r.faces.iter().enumerate() {
        for k in 0..l.len() {
            let (a, b) = (l[k], l[(k + 1) % l.len()]);
            edge_faces.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let mut box_edges = 0;
    for (e, fs) in &edge_faces {
        if fs.len() < 3 {
            assert_eq!(fs.len(), 2, "edge {e:?} in {} face(s)", fs.len());
            let (f0, f1) = (fs[0], fs[1]);
            assert!(
                nb[f0] < 0.0 && nb[f1] < 0.0 && nb[f0] != nb[f1],
                "edge {e:?}"
            );
            assert_eq!(cell[f0], cell[f1]);
            box_edges += 1;
        }
    }
    assert!(
        box_edges >= 12,
        "the 12 box edges are made of Voronoi edges"
    );
    // Euler characteristic of the cell complex of a ball.
    let (v, e, f, c) = (
        r.points.len() as i64,
        edge_faces.len() as i64,
        r.faces.len() as i64,
        n_cells as i64,
    );
    assert_eq!(
        v - e + f - c,
        1,
        "V−E+F−C of the complex (V={v} E={e} F={f} C={c})"
    );
    // Every point is used.
    let used: HashSet<usize> = r.faces.iter().flatten().copied().collect();
    assert_eq!(used.len(), r.points.len());
    assert_eq!(m.max_weld_offset, 0.0);
    Report {
        points: r.points.len(),
        faces: r.faces.len(),
        volume: total,
        read: r,
    }
}

#[test]
fn poisson_box_face_mesh_is_closed_and_welded_exactly() {
    let d = Domain::walls([0.0, -1.0, 2.0], [3.0, 1.5, 2.5]);
    let t = tess(SeedSet::poisson(400, &d.bounds, 11).unwrap(), d);
    let rep = check_closed(&t);
    assert_eq!(rep.points, distinct_positions(&t));
    assert!((rep.volume - 3.75).abs() < 3.75e-12);
}

#[test]
fn cubic_lattice_welds_to_k_plus_one_cubed_points() {
    for k in [2usize, 3, 5] {
        let d = Domain::cube(1.0);
        let t = tess(SeedSet::lattice(Lattice::Sc, k, &d.bounds).unwrap(), d);
        let rep = check_closed(&t);
        assert_eq!(rep.points, (k + 1).pow(3), "K = {k}");
        // 3K²(K−1) interior squares + 6K² wall squares.
        assert_eq!(rep.faces, 3 * k * k * (k - 1) + 6 * k * k, "K = {k}");
    }
}

#[test]
fn degenerate_bcc_fcc_lattices_are_closed() {
    // Side K: spacing 1, every seed and vertex coordinate exact, so the exact tessellation is
    // the degenerate lattice one and coinciding vertices are the same vertex.
    for (lat, k) in [
        (Lattice::Bcc, 2usize),
        (Lattice::Bcc, 3),
        (Lattice::Fcc, 2),
        (Lattice::Fcc, 3),
    ] {
        let d = Domain::cube(k as f64);
        let t = tess(SeedSet::lattice(lat, k, &d.bounds).unwrap(), d);
        let rep = check_closed(&t);
        assert_eq!(rep.points, distinct_positions(&t), "{lat:?} K={k}");
    }
}

#[test]
fn rounded_lattice_has_more_vertices_than_distinct_positions() {
    // Spacing 2/3 is not a binary fraction: the rounded seeds are not a lattice, the exact
    // tessellation has edges ~1e-16 long, and their end points round to the same f64 position.
    // Welding by coordinates would merge them; the combinatorial weld keeps the mesh closed
    // (check_closed: V − E + F − C = 1, every cell a closed surface) with more points.
    // Which rounded lattices have such coinciding end points depends on the last bits of the
    // vertex construction: take the first of a few candidates that has them.
    let mut found = None;
    for (lat, k, side) in [
        (Lattice::Bcc, 3usize, 2.0),
        (Lattice::Fcc, 3, 2.0),
        (Lattice::Bcc, 3, 1.0),
        (Lattice::Fcc, 3, 1.0),
        (Lattice::Bcc, 5, 2.0),
        (Lattice::Fcc, 5, 2.0),
        (Lattice::Bcc, 3, 0.7),
        (Lattice::Fcc, 3, 0.7),
    ] {
        let d = Domain::cube(side);
        let t = tess(SeedSet::lattice(lat, k, &d.bounds).unwrap(), d);
        let rep = check_closed(&t);
        if rep.points > distinct_positions(&t) {
            found = Some(rep);
            break;
        }
    }
    let rep = found.expect("no rounded lattice with coinciding vertex positions");
    // Each group of points with identical coordinates is connected by (tiny) mesh edges: they
    // are distinct vertices of the exact tessellation, not unwelded copies of one vertex.
    let r = &rep.read;
    let mut by_pos: HashMap<[u64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in r.points.iter().enumerate() {
        by_pos.entry(p.map(f64::to_bits)).or_default().push(i);
    }
    let mut edges = HashSet::new();
    for l in &r.faces {
        for k in 0..l.len() {
            let (a, b) = (l[k], l[(k + 1) % l.len()]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let mut groups = 0;
    for g in by_pos.values().filter(|g| g.len() > 1) {
        groups += 1;
        let mut reached = vec![g[0]];
        let mut changed = true;
        while changed {
            changed = false;
            for &q in g {
                if !reached.contains(&q)
                    && reached
                        .iter()
                        .any(|&p| edges.contains(&(p.min(q), p.max(q))))
                {
                    reached.push(q);
                    changed = true;
                }
            }
        }
        assert_eq!(
            reached.len(),
            g.len(),
            "coincident points {g:?} not joined by edges"
        );
    }
    assert!(groups > 0);
}

#[test]
fn perturbed_lattice_and_clustered_seeds_are_closed() {
    let d = Domain::cube(1.0);
    let s = SeedSet::lattice(Lattice::Fcc, 2, &d.bounds)
        .unwrap()
        .perturbed(1e-9, [0.5; 3], &d.bounds, 3)
        .unwrap();
    let t = tess(s, d);
    let rep = check_closed(&t);
    assert_eq!(rep.points, distinct_positions(&t));
    let s = SeedSet::clustered(300, 4, 0.03, &d.bounds, 5).unwrap();
    let t = tess(s, d);
    let rep = check_closed(&t);
    assert_eq!(rep.points, distinct_positions(&t));
}
