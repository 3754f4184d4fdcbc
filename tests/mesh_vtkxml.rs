//! Binary and compressed VTK XML (VTU polyhedra and faces, VTP faces): decoded by an independent
//! reader written from the VTK file-format spec (`mesh_readers::vtk_xml_to_ascii`), they hold
//! exactly what the ASCII files hold; volumes from the face stream match; FieldData carries the
//! metadata; every mesh format is written atomically and reports a full disk.

mod mesh_readers;
use mesh_readers::{field_strings, polyhedron_volume, read_vtp, read_vtu, vtk_xml_to_ascii};
use vorocosm::io::mesh::{build_mesh, write_mesh_with, MeshFormat, MeshSelection};
use vorocosm::io::table::Metadata;
use vorocosm::io::vtkxml::{write_vtk_xml, VtkEncoding, VtkXmlKind};
use vorocosm::prelude::*;

fn tess(periodic: bool) -> Tessellation {
    let d = if periodic {
        Domain::periodic([0.0; 3], [1.0, 2.0, 1.0])
    } else {
        Domain::walls([0.0; 3], [1.0, 2.0, 1.0])
    };
    Tessellation::new(SeedSet::poisson(150, &d.bounds, 9).unwrap(), d).unwrap()
}

fn xml(m: &vorocosm::io::mesh::Mesh, k: VtkXmlKind, e: VtkEncoding, meta: &Metadata) -> Vec<u8> {
    let mut b = Vec::new();
    write_vtk_xml(&mut b, m, k, e, meta).unwrap();
    b
}

#[test]
fn binary_and_zlib_vtu_equal_ascii_and_fill_the_box() {
    let meta = Metadata::new().rng_seed(9).length_unit("Mpc/h");
    for periodic in [false, true] {
        let t = tess(periodic);
        let m = build_mesh(&t, &MeshSelection::All, false).unwrap();
        let ascii = xml(&m, VtkXmlKind::UnstructuredGrid, VtkEncoding::Ascii, &meta);
        let bin = xml(&m, VtkXmlKind::UnstructuredGrid, VtkEncoding::Binary, &meta);
        let z = xml(&m, VtkXmlKind::UnstructuredGrid, VtkEncoding::Zlib, &meta);
        let ra = read_vtu(std::str::from_utf8(&ascii).unwrap());
        let rb = read_vtu(&vtk_xml_to_ascii(&bin));
        let rz = read_vtu(&vtk_xml_to_ascii(&z));
        assert_eq!(ra, rb);
        assert_eq!(ra, rz);
        assert!(
            bin.len() < ascii.len() && z.len() < bin.len(),
            "{} {} {}",
            ascii.len(),
            bin.len(),
            z.len()
        );
        assert_eq!(rb.cells.len(), 150);
        // Volumes from the face stream (divergence theorem) = the engine's = the cell data.
        let mut sum = 0.0;
        for (c, faces) in rb.cells.iter().enumerate() {
            let f: Vec<&[usize]> = faces.iter().map(|&i| rb.faces[i].as_slice()).collect();
            let v = polyhedron_volume(&rb.points, &f);
            assert!((v - m.cells[c].volume).abs() <= 1e-12 * v, "cell {c}");
            assert_eq!(rb.data["volume"][c].to_bits(), m.cells[c].volume.to_bits());
            sum += v;
        }
        assert!((sum - 2.0).abs() < 1e-12, "{sum}");
        let fs = field_strings(&vtk_xml_to_ascii(&z));
        assert_eq!(fs["length_unit"], "Mpc/h");
        assert!(fs["version"].starts_with("vorocosm "));
    }
}

#[test]
fn vtp_holds_the_faces_with_both_ids() {
    let t = tess(false);
    let m = build_mesh(&t, &MeshSelection::All, true).unwrap();
    let meta = Metadata::default();
    let ra = read_vtp(
        std::str::from_utf8(&xml(&m, VtkXmlKind::PolyData, VtkEncoding::Ascii, &meta)).unwrap(),
    );
    for e in [VtkEncoding::Binary, VtkEncoding::Zlib] {
        let r = read_vtp(&vtk_xml_to_ascii(&xml(&m, VtkXmlKind::PolyData, e, &meta)));
        assert_eq!(r, ra);
    }
    assert_eq!(ra.faces.len(), m.n_faces());
    for f in 0..m.n_faces() {
        assert_eq!(
            ra.faces[f],
            m.face(f).iter().map(|&p| p as usize).collect::<Vec<_>>()
        );
        assert_eq!(ra.data["cell"][f], f64::from(m.face_cell[f]));
        assert_eq!(ra.data["neighbor"][f], m.face_neighbor[f] as f64);
        assert_eq!(ra.data["area"][f].to_bits(), m.face_area[f].to_bits());
    }
    // Face-mode VTU (VTK_POLYGON cells) holds the same polygons.
    let u = read_vtu(&vtk_xml_to_ascii(&xml(
        &m,
        VtkXmlKind::UnstructuredGrid,
        VtkEncoding::Binary,
        &meta,
    )));
    assert_eq!(u.faces, ra.faces);
}

#[test]
fn every_mesh_format_is_atomic_and_reports_a_full_disk() {
    let t = tess(false);
    let m = build_mesh(&t, &MeshSelection::All, false).unwrap();
    let dir = std::env::temp_dir().join(format!("vorocosm-mesh-vtkxml-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let formats = [
        (MeshFormat::Vtk, "vtk"),
        (MeshFormat::Vtu, "vtu"),
        (MeshFormat::VtuAscii, "vtu"),
        (MeshFormat::VtuZlib, "vtu"),
        (MeshFormat::Vtp, "vtp"),
        (MeshFormat::VtpAscii, "vtp"),
        (MeshFormat::VtpZlib, "vtp"),
        (MeshFormat::PlyBinary, "ply"),
        (MeshFormat::PlyAscii, "ply"),
        (MeshFormat::Obj, "obj"),
    ];
    for (i, (f, ext)) in formats.iter().enumerate() {
        let p = dir.join(format!("m{i}.{ext}"));
        write_mesh_with(&p, &m, *f, &Metadata::default()).unwrap();
        assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        if std::path::Path::new("/dev/full").exists() {
            let e = write_mesh_with(
                std::path::Path::new("/dev/full"),
                &m,
                *f,
                &Metadata::default(),
            )
            .unwrap_err()
            .to_string();
            assert!(
                e.starts_with("/dev/full: ") && e.contains("No space left"),
                "{f:?}: {e}"
            );
        }
        let e = write_mesh_with(&dir.join("no/dir.vtu"), &m, *f, &Metadata::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("no/dir.vtu"), "{e}");
    }
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
