//! Subsets: box, sphere, plane (exact), ids; in face mode a face towards an unselected cell is
//! written from the selected side, a face between two selected cells once.

use std::collections::HashSet;
use vorocosm::io::mesh::{build_mesh, read_ids, selection_ids, MeshSelection};
use vorocosm::prelude::*;

fn poisson(n: usize, seed: u64) -> Tessellation {
    let d = Domain::cube(1.0);
    Tessellation::new(SeedSet::poisson(n, &d.bounds, seed).unwrap(), d).unwrap()
}

/// The face-mode face count of a subset, from the cells: every face of a selected cell, minus
/// one of each pair between two selected cells.
fn expected_faces(t: &Tessellation, ids: &[u32]) -> usize {
    let set: HashSet<u32> = ids.iter().copied().collect();
    let mut n = 0;
    for &i in ids {
        for f in &t.cell(i).unwrap().faces {
            if f.neighbor < 0 || !set.contains(&(f.neighbor as u32)) || (i as i64) < f.neighbor {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn box_and_sphere_select_seeds() {
    let t = poisson(500, 3);
    let b = Aabb::new([0.2, 0.1, 0.3], [0.6, 0.5, 0.9]);
    let ids = selection_ids(&t, &MeshSelection::Box(b)).unwrap();
    let naive: Vec<u32> = (0..500)
        .filter(|&i| {
            let s = t.seed(i);
            (0..3).all(|k| s[k] >= b.lo[k] && s[k] <= b.hi[k])
        })
        .collect();
    assert_eq!(ids, naive);
    assert!(!ids.is_empty());
    let m = build_mesh(&t, &MeshSelection::Box(b), true).unwrap();
    assert_eq!(m.n_faces(), expected_faces(&t, &ids));
    assert_eq!(m.cells.iter().map(|c| c.id).collect::<Vec<_>>(), ids);
    let sel = MeshSelection::Sphere {
        center: [0.5; 3],
        radius: 0.3,
    };
    let ids = selection_ids(&t, &sel).unwrap();
    let naive: Vec<u32> = (0..500)
        .filter(|&i| {
            let s = t.seed(i);
            (0..3).map(|k| (s[k] - 0.5).powi(2)).sum::<f64>() <= 0.09
        })
        .collect();
    assert_eq!(ids, naive);
    let m = build_mesh(&t, &sel, true).unwrap();
    assert_eq!(m.n_faces(), expected_faces(&t, &ids));
    // Polyhedra mode: all faces of the selected cells.
    let m = build_mesh(&t, &sel, false).unwrap();
    let all: usize = ids.iter().map(|&i| t.cell(i).unwrap().n_faces()).sum();
    assert_eq!(m.n_faces(), all);
}

#[test]
fn plane_through_lattice_faces_selects_the_layer_above() {
    // sc K = 4 (h = 1/4, exact): the plane x = 1/2 contains the faces between layers 1 and 2.
    // With the +ε shift a vertex on the plane is below: layer 1 is not cut, layer 2 is.
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::lattice(Lattice::Sc, 4, &d.bounds).unwrap(), d).unwrap();
    let sel = MeshSelection::Plane {
        normal: [1.0, 0.0, 0.0],
        offset: 0.5,
    };
    let ids = selection_ids(&t, &sel).unwrap();
    assert_eq!(ids.len(), 16);
    for &i in &ids {
        assert_eq!(t.seed(i)[0], 0.625);
    }
    // A generic plane: the cut cells are those with vertices on both sides (no vertex near it).
    let t = poisson(400, 5);
    let (n, off) = ([0.3, -0.5, 0.8], 0.21);
    let ids = selection_ids(
        &t,
        &MeshSelection::Plane {
            normal: n,
            offset: off,
        },
    )
    .unwrap();
    let mut naive = Vec::new();
    for c in t.cells() {
        let c = c.unwrap();
        let s: Vec<f64> = c
            .vertices
            .iter()
            .map(|v| n[0] * v[0] + n[1] * v[1] + n[2] * v[2] - off)
            .collect();
        assert!(
            s.iter().all(|x| x.abs() > 1e-9),
            "test plane too close to a vertex"
        );
        if s.iter().any(|&x| x > 0.0) && s.iter().any(|&x| x < 0.0) {
            naive.push(c.id);
        }
    }
    assert_eq!(ids, naive);
    assert!(ids.len() > 20);
}

#[test]
fn ids_from_file() {
    let t = poisson(50, 1);
    let p = std::env::temp_dir().join(format!("vorocosm_ids_{}.txt", std::process::id()));
    std::fs::write(&p, "id\n7, 3\n# a comment\n12 3  # again\n").unwrap();
    let ids = read_ids(&p).unwrap();
    assert_eq!(ids, vec![7, 3, 12, 3]);
    let m = build_mesh(&t, &MeshSelection::Ids(ids), true).unwrap();
    assert_eq!(
        m.cells.iter().map(|c| c.id).collect::<Vec<_>>(),
        vec![3, 7, 12]
    );
    assert_eq!(m.n_faces(), expected_faces(&t, &[3, 7, 12]));
    std::fs::write(&p, "1\n2\nx3\n").unwrap();
    let e = read_ids(&p).unwrap_err().to_string();
    assert!(e.contains(":3:") && e.contains("x3"), "{e}");
    std::fs::remove_file(&p).unwrap();
    let e = selection_ids(&t, &MeshSelection::Ids(vec![50])).unwrap_err();
    assert!(e.to_string().contains("50"));
    let e = selection_ids(
        &t,
        &MeshSelection::Sphere {
            center: [0.0; 3],
            radius: 0.0,
        },
    );
    assert!(e.is_err());
    let e = selection_ids(
        &t,
        &MeshSelection::Plane {
            normal: [0.0; 3],
            offset: 0.0,
        },
    );
    assert!(e.is_err());
}

#[test]
fn amplify_guard_reports_inner_cells_only() {
    let inner = Aabb::new([0.0; 3], [1.0; 3]);
    let d = Domain::walls([0.0; 3], [1.0; 3])
        .with_amplify(vorocosm::cells::Amplify::side(1.5))
        .unwrap();
    assert_eq!(d.inner_box(), inner);
    let t = Tessellation::new(SeedSet::poisson(800, &d.bounds, 4).unwrap(), d).unwrap();
    let m = build_mesh(&t, &MeshSelection::All, false).unwrap();
    assert!(m.cells.iter().all(|c| inner.contains(&t.seed(c.id))));
    let n_inner = (0..800).filter(|&i| inner.contains(&t.seed(i))).count();
    assert_eq!(m.cells.len(), n_inner);
}
