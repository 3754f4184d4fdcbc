//! Property test of the weld on degenerate inputs: seeds on coarse integer grids (cospherical
//! and coplanar configurations, seeds on walls) give face meshes that are closed and welded
//! (V − E + F − C = 1, every cell a closed oriented surface, Σ volumes = box); periodic ones give
//! closed polyhedra filling the box.

mod mesh_readers;
use mesh_readers::{closed_surface, polyhedron_volume, read_ply, read_vtk};
use proptest::prelude::*;
use std::collections::{HashMap, HashSet};
use vorocosm::io::mesh::{build_mesh, MeshSelection};
use vorocosm::io::{ply, vtk};
use vorocosm::prelude::*;

fn grid_points(bits: u32, max: usize) -> impl Strategy<Value = Vec<[f64; 3]>> {
    let m = 1u32 << bits;
    prop::collection::vec((0..m, 0..m, 0..m), 2..max).prop_map(move |v| {
        let mut p: Vec<[f64; 3]> = v
            .into_iter()
            .map(|(a, b, c)| {
                [
                    a as f64 / m as f64,
                    b as f64 / m as f64,
                    c as f64 / m as f64,
                ]
            })
            .collect();
        p.sort_by(|a, b| a.partial_cmp(b).unwrap());
        p.dedup();
        p
    })
}

fn check_walls(xyz: Vec<[f64; 3]>) -> std::result::Result<(), TestCaseError> {
    prop_assume!(xyz.len() >= 2);
    let t = Tessellation::new(SeedSet::new(xyz), Domain::cube(1.0))
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let m = build_mesh(&t, &MeshSelection::All, true)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let mut buf = Vec::new();
    ply::write_ply(&mut buf, &m, false).unwrap();
    let r = read_ply(&buf);
    let (cell, nb) = (&r.data["cell"], &r.data["neighbor"]);
    let mut of_cell: HashMap<i64, Vec<Vec<usize>>> = HashMap::new();
    let mut edges = HashSet::new();
    for (f, l) in r.faces.iter().enumerate() {
        of_cell.entry(cell[f] as i64).or_default().push(l.clone());
        if nb[f] >= 0.0 {
            let mut rev = l.clone();
            rev.reverse();
            of_cell.entry(nb[f] as i64).or_default().push(rev);
        }
        for k in 0..l.len() {
            let (a, b) = (l[k], l[(k + 1) % l.len()]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    prop_assert_eq!(of_cell.len(), t.len());
    let mut total = 0.0;
    for (id, faces) in &of_cell {
        let (v, e, f) =
            closed_surface(faces).map_err(|e| TestCaseError::fail(format!("cell {id}: {e}")))?;
        prop_assert_eq!(v + f, e + 2, "cell {}", id);
        let refs: Vec<&[usize]> = faces.iter().map(|f| f.as_slice()).collect();
        total += polyhedron_volume(&r.points, &refs);
    }
    prop_assert!((total - 1.0).abs() < 1e-12, "Σ V = {}", total);
    let chi = r.points.len() as i64 - edges.len() as i64 + r.faces.len() as i64 - t.len() as i64;
    prop_assert_eq!(chi, 1);
    prop_assert_eq!(m.max_weld_offset, 0.0);
    Ok(())
}

fn check_periodic(xyz: Vec<[f64; 3]>) -> std::result::Result<(), TestCaseError> {
    prop_assume!(xyz.len() >= 2);
    let t = Tessellation::new(SeedSet::new(xyz), Domain::periodic([0.0; 3], [1.0; 3]))
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let m = match build_mesh(&t, &MeshSelection::All, false) {
        Ok(m) => m,
        // The engine's documented refusal for tiny periodic boxes (never a wrong answer).
        Err(Error::UnresolvedDegeneracy { .. }) => return Ok(()),
        Err(e) => return Err(TestCaseError::fail(e.to_string())),
    };
    let mut s = Vec::new();
    vtk::write_vtk_legacy(&mut s, &m).unwrap();
    let r = read_vtk(std::str::from_utf8(&s).unwrap());
    let mut total = 0.0;
    for (c, faces) in r.cells.iter().enumerate() {
        let loops: Vec<Vec<usize>> = faces.iter().map(|&f| r.faces[f].clone()).collect();
        let (v, e, f) =
            closed_surface(&loops).map_err(|e| TestCaseError::fail(format!("cell {c}: {e}")))?;
        prop_assert_eq!(v + f, e + 2);
        let refs: Vec<&[usize]> = loops.iter().map(|f| f.as_slice()).collect();
        total += polyhedron_volume(&r.points, &refs);
    }
    prop_assert!((total - 1.0).abs() < 1e-12, "Σ V = {}", total);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn grid_seeds_with_walls_give_closed_welded_meshes(p in grid_points(2, 40)) {
        check_walls(p)?;
    }

    #[test]
    fn finer_grid_seeds_with_walls(p in grid_points(3, 80)) {
        check_walls(p)?;
    }

    #[test]
    fn periodic_grid_seeds_give_closed_polyhedra(p in grid_points(2, 40)) {
        check_periodic(p)?;
    }
}
