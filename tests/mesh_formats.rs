//! Every format read back by an independent reader: counts of points, faces and cells, the
//! per-cell data against the divergence-theorem volume and the polygon areas of the file, and
//! agreement between formats.

mod mesh_readers;
use mesh_readers::{
    closed_surface, polyhedron_volume, read_obj, read_ply, read_vtk, read_vtu, ReadMesh,
};
use vorocosm::io::mesh::{build_mesh, write_mesh, Mesh, MeshFormat, MeshSelection};
use vorocosm::io::{obj, ply, vtk};
use vorocosm::prelude::*;

fn poisson(n: usize, d: Domain, seed: u64) -> Tessellation {
    Tessellation::new(SeedSet::poisson(n, &d.bounds, seed).unwrap(), d).unwrap()
}

fn bytes(f: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>) -> Vec<u8> {
    let mut b = Vec::new();
    f(&mut b).unwrap();
    b
}

fn text(f: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>) -> String {
    String::from_utf8(bytes(f)).unwrap()
}

fn newell_area(points: &[[f64; 3]], f: &[usize]) -> f64 {
    let o = points[f[0]];
    let mut a = [0.0; 3];
    for k in 1..f.len() - 1 {
        let u: Vec<f64> = (0..3).map(|i| points[f[k]][i] - o[i]).collect();
        let w: Vec<f64> = (0..3).map(|i| points[f[k + 1]][i] - o[i]).collect();
        a[0] += u[1] * w[2] - u[2] * w[1];
        a[1] += u[2] * w[0] - u[0] * w[2];
        a[2] += u[0] * w[1] - u[1] * w[0];
    }
    0.5 * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Checks a polyhedra file against the tessellation: one closed polyhedron per cell, data right.
fn check_polyhedra(r: &ReadMesh, t: &Tessellation, ids: &[u32]) {
    assert_eq!(r.cells.len(), ids.len());
    let seed_id = &r.data["seed_id"];
    let volume = &r.data["volume"];
    let area = &r.data["surface_area"];
    let nf = &r.data["n_faces"];
    let mut total = 0.0;
    for (c, faces) in r.cells.iter().enumerate() {
        let cell = t.cell(ids[c]).unwrap();
        assert_eq!(seed_id[c], ids[c] as f64);
        assert_eq!(nf[c] as usize, faces.len());
        assert_eq!(faces.len(), cell.n_faces());
        let loops: Vec<Vec<usize>> = faces.iter().map(|&f| r.faces[f].clone()).collect();
        let (v, e, fc) = closed_surface(&loops).unwrap_or_else(|e| panic!("cell {c}: {e}"));
        assert_eq!(v + fc, e + 2);
        assert_eq!(v, cell.n_vertices());
        let refs: Vec<&[usize]> = loops.iter().map(|f| f.as_slice()).collect();
        let vol = polyhedron_volume(&r.points, &refs);
        assert!(
            ((vol - volume[c]) / volume[c]).abs() < 1e-12,
            "cell {c}: {vol} vs {}",
            volume[c]
        );
        // The cells table's number (`cells --out`), written exactly.
        let n = t
            .numbers_with(ids[c], &mut vorocosm::cells::Scratch::default())
            .unwrap();
        assert_eq!(volume[c], n.volume, "volume written exactly");
        assert_eq!(area[c], n.area, "area written exactly");
        let a: f64 = loops.iter().map(|f| newell_area(&r.points, f)).sum();
        assert!(((a - area[c]) / area[c]).abs() < 1e-12);
        total += vol;
    }
    if ids.len() == t.len() {
        let bv = t.domain().volume();
        assert!(
            ((total - bv) / bv).abs() < 1e-12,
            "Σ volumes {total} vs {bv}"
        );
    }
}

#[test]
fn vtk_and_vtu_polyhedra_read_back() {
    let t = poisson(300, Domain::cube(2.0), 4);
    let m = build_mesh(&t, &MeshSelection::All, false).unwrap();
    let ids: Vec<u32> = (0..300).collect();
    let a = read_vtk(&text(|w| vtk::write_vtk_legacy(w, &m)));
    check_polyhedra(&a, &t, &ids);
    let b = read_vtu(&text(|w| vtk::write_vtu(w, &m)));
    check_polyhedra(&b, &t, &ids);
    assert_eq!(a.points, b.points);
    assert_eq!(a.faces, b.faces);
    assert_eq!(a.cells, b.cells);
    assert_eq!(a.data, b.data);
    // Points are the welded distinct vertices: each point of the file is used, and the total
    // number of cell-vertex incidences exceeds it (vertices shared by up to four cells).
    let incid: usize = t.cells().map(|c| c.unwrap().n_vertices()).sum();
    assert!(a.points.len() < incid);
}

#[test]
fn vtk_and_vtu_face_mode_read_back() {
    let t = poisson(200, Domain::walls([-1.0; 3], [1.0, 2.0, 0.5]), 9);
    let m = build_mesh(&t, &MeshSelection::All, true).unwrap();
    let a = read_vtk(&text(|w| vtk::write_vtk_legacy(w, &m)));
    let b = read_vtu(&text(|w| vtk::write_vtu(w, &m)));
    assert_eq!(a.points, b.points);
    assert_eq!(a.faces, b.faces);
    assert_eq!(a.data, b.data);
    assert!(a.cells.is_empty());
    assert_eq!(a.faces.len(), m.n_faces());
    for (f, l) in a.faces.iter().enumerate() {
        let ar = a.data["area"][f];
        assert!((newell_area(&a.points, l) - ar).abs() <= 1e-12 * ar.max(1e-300));
        assert!(a.data["cell"][f] >= 0.0);
        assert!(a.data["neighbor"][f] >= -6.0);
    }
}

#[test]
fn ply_ascii_and_binary_agree_and_obj_groups_cells() {
    let t = poisson(150, Domain::cube(1.0), 21);
    for faces_only in [false, true] {
        let m = build_mesh(&t, &MeshSelection::All, faces_only).unwrap();
        let bin = read_ply(&bytes(|w| ply::write_ply(w, &m, false)));
        let asc = read_ply(&bytes(|w| ply::write_ply(w, &m, true)));
        assert_eq!(bin, asc, "ASCII and binary PLY give the same numbers");
        assert_eq!(bin.faces.len(), m.n_faces());
        assert_eq!(bin.points.len(), m.points.len());
        let o = read_obj(&text(|w| obj::write_obj(w, &m)));
        assert_eq!(o.points, bin.points);
        assert_eq!(o.faces, bin.faces);
        // One group per cell (face mode: per cell that writes at least one face), named by id,
        // holding exactly the faces whose `cell` property is that id.
        for (name, fs) in &o.groups {
            let id: f64 = name.strip_prefix("cell_").unwrap().parse().unwrap();
            for &f in fs {
                assert_eq!(bin.data["cell"][f], id);
            }
        }
        let grouped: usize = o.groups.iter().map(|g| g.1.len()).sum();
        assert_eq!(grouped, o.faces.len());
        if !faces_only {
            assert_eq!(o.groups.len(), 150);
            let total: usize = t.cells().map(|c| c.unwrap().n_faces()).sum();
            assert_eq!(bin.faces.len(), total);
        }
    }
}

#[test]
fn write_mesh_files_and_formats_agree() {
    let t = poisson(60, Domain::cube(1.0), 2);
    let m = build_mesh(&t, &MeshSelection::All, true).unwrap();
    let dir = std::env::temp_dir().join(format!("vorocosm_mesh_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut faces = Vec::new();
    for (f, name) in [
        (MeshFormat::Vtk, "m.vtk"),
        (MeshFormat::Vtu, "m.vtu"),
        (MeshFormat::PlyBinary, "m.ply"),
        (MeshFormat::PlyAscii, "ma.ply"),
        (MeshFormat::Obj, "m.obj"),
    ] {
        let p = dir.join(name);
        write_mesh(&p, &m, f).unwrap();
        let b = std::fs::read(&p).unwrap();
        let r = match f {
            MeshFormat::Vtk => read_vtk(std::str::from_utf8(&b).unwrap()),
            MeshFormat::Vtu => read_vtu(&mesh_readers::vtk_xml_to_ascii(&b)),
            MeshFormat::Obj => read_obj(std::str::from_utf8(&b).unwrap()),
            _ => read_ply(&b),
        };
        assert_eq!(r.points, m.points);
        faces.push(r.faces);
    }
    assert!(faces.windows(2).all(|w| w[0] == w[1]));
    std::fs::remove_dir_all(&dir).unwrap();
    let bad = write_mesh(
        std::path::Path::new("/nonexistent/dir/m.vtk"),
        &m,
        MeshFormat::Vtk,
    );
    assert!(matches!(bad, Err(Error::Io { .. })));
}

#[test]
fn output_is_identical_for_any_thread_count() {
    let run = |threads: usize| -> Vec<u8> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let t = poisson(3000, Domain::cube(1.0), 8);
            let m: Mesh = build_mesh(&t, &MeshSelection::All, true).unwrap();
            bytes(|w| ply::write_ply(w, &m, false))
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn periodic_polyhedra_are_closed_and_fill_the_box() {
    let d = Domain::periodic([0.0; 3], [1.0, 2.0, 1.5]);
    let t = poisson(250, d, 6);
    let m = build_mesh(&t, &MeshSelection::All, false).unwrap();
    let r = read_vtk(&text(|w| vtk::write_vtk_legacy(w, &m)));
    let ids: Vec<u32> = (0..250).collect();
    check_polyhedra(&r, &t, &ids);
    // Faces only: each face once, written from the lower id (self-images: once).
    let mf = build_mesh(&t, &MeshSelection::All, true).unwrap();
    let total: usize = t.cells().map(|c| c.unwrap().n_faces()).sum();
    assert_eq!(2 * mf.n_faces(), total);
    assert!(mf.face_neighbor.iter().all(|&n| n >= 0));
    for f in 0..mf.n_faces() {
        assert!(mf.face_cell[f] as i64 <= mf.face_neighbor[f]);
    }
}

#[test]
fn periodic_cubic_lattice_points_are_per_image() {
    // Cells are cubes [i h, (i+1) h]³ inside the box; each is written around its seed, so the
    // corners on opposite box faces are different images: (K+1)³ points, each cube closed.
    for k in [2usize, 4] {
        let d = Domain::periodic([0.0; 3], [1.0; 3]);
        let t = Tessellation::new(SeedSet::lattice(Lattice::Sc, k, &d.bounds).unwrap(), d).unwrap();
        let m = build_mesh(&t, &MeshSelection::All, false).unwrap();
        assert_eq!(m.points.len(), (k + 1).pow(3));
        let r = read_vtu(&text(|w| vtk::write_vtu(w, &m)));
        let ids: Vec<u32> = (0..k.pow(3) as u32).collect();
        check_polyhedra(&r, &t, &ids);
        let mf = build_mesh(&t, &MeshSelection::All, true).unwrap();
        assert_eq!(mf.n_faces(), 3 * k.pow(3));
    }
}

#[test]
fn periodic_degenerate_fcc_polyhedra_are_closed() {
    // Rhombic dodecahedra: the 4-valent vertices carry several keys, united across cells.
    let d = Domain::periodic([0.0; 3], [2.0; 3]);
    let t = Tessellation::new(SeedSet::lattice(Lattice::Fcc, 2, &d.bounds).unwrap(), d).unwrap();
    let m = build_mesh(&t, &MeshSelection::All, false).unwrap();
    assert!(m.n_keys > m.points.len());
    let r = read_vtk(&text(|w| vtk::write_vtk_legacy(w, &m)));
    let ids: Vec<u32> = (0..32).collect();
    check_polyhedra(&r, &t, &ids);
    for faces in &r.cells {
        assert_eq!(faces.len(), 12);
    }
}

#[test]
fn periodic_cell_touching_its_own_image_at_a_degenerate_vertex() {
    // Three seeds on a 1/4 grid of the unit periodic box: cells touch their own images, and
    // degenerate vertices carry keys in which the cell's own seed appears twice (two images), so
    // the image of those keys is chosen among candidates a whole period apart. A wrong choice
    // would weld vertices one period apart: the cells would not close or not fill the box.
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let s = SeedSet::new(vec![[0.0, 0.0, 0.25], [0.5, 0.5, 0.0], [0.75, 0.5, 0.25]]);
    let t = Tessellation::new(s, d).unwrap();
    let m = build_mesh(&t, &MeshSelection::All, false).unwrap();
    assert!(m.n_keys > m.points.len(), "degenerate vertices present");
    let r = read_vtk(&text(|w| vtk::write_vtk_legacy(w, &m)));
    check_polyhedra(&r, &t, &[0, 1, 2]);
}
