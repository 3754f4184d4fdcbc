//! VTK writers for ParaView and VisIt: the legacy format (`.vtk`, ASCII, version 4.2), and
//! [`write_vtu`], the ASCII form of the XML writers in [`super::vtkxml`] (binary, zlib, VTP).
//!
//! * Polyhedra mode: an unstructured grid with one `VTK_POLYHEDRON` (type 42) per Voronoi cell
//!   and the cell data `seed_id` (int), `volume`, `surface_area` (double), `n_faces` (int).
//!   Faces are listed counter-clockwise seen from outside, so their right-hand normals point out.
//! * Face mode: polygons (`.vtk`: `POLYDATA` / `POLYGONS`; `.vtu`: `VTK_POLYGON`, type 7) with
//!   the cell data `cell`, `neighbor` (int; negative = wall −1 … −6) and `area` (double).
//!
//! Legacy cell data are written as one `FIELD` block (VTK's legacy reader loads every array of a
//! `FIELD`, but only the first of several `SCALARS` unless told otherwise).
//!
//! Floats are written with Rust's shortest round-trip formatting (`{:e}`), so reading a file back
//! gives the written `f64` values bit for bit.

use super::mesh::Mesh;
use super::table::Metadata;
use std::io::{Result, Write};

/// VTK cell type of a polyhedron.
pub const VTK_POLYHEDRON: u8 = 42;
/// VTK cell type of a polygon.
pub const VTK_POLYGON: u8 = 7;

fn write_points<W: Write>(w: &mut W, m: &Mesh) -> Result<()> {
    for p in &m.points {
        writeln!(w, "{:e} {:e} {:e}", p[0], p[1], p[2])?;
    }
    Ok(())
}

fn write_lines<W: Write, T: std::fmt::Display>(
    w: &mut W,
    it: impl Iterator<Item = T>,
) -> Result<()> {
    // Nine values a line keeps the files readable and the lines short.
    let mut n = 0;
    for v in it {
        if n > 0 {
            w.write_all(if n % 9 == 0 { b"\n" } else { b" " })?;
        }
        write!(w, "{v}")?;
        n += 1;
    }
    if n > 0 {
        writeln!(w)?;
    }
    Ok(())
}

/// Writes the legacy VTK file (`# vtk DataFile Version 4.2`, ASCII) with the default
/// [`Metadata`].
///
/// # Errors
/// Write failures.
pub fn write_vtk_legacy<W: Write>(w: &mut W, m: &Mesh) -> Result<()> {
    write_vtk_legacy_with(w, m, &Metadata::default())
}

/// The longest header line of a legacy VTK file, in bytes (the format's limit is 256).
pub const VTK_HEADER_MAX: usize = 255;

/// The legacy VTK header line: what the file holds, then as many `key=value` entries of `meta`
/// as fit in [`VTK_HEADER_MAX`] bytes (the format has one title line and no other place
/// for free text; the VTK XML formats carry the whole metadata as FieldData).
pub fn vtk_header_line(m: &Mesh, meta: &Metadata) -> String {
    let mut line = format!(
        "{} exact Voronoi {} ({} cells{})",
        meta.version,
        if m.faces_only { "faces" } else { "cells" },
        m.cells.len(),
        if m.periodic { ", periodic" } else { "" }
    );
    // The command line last: it is the longest and the least needed to read the numbers.
    let mut entries: Vec<(String, String)> = meta
        .entries()
        .into_iter()
        .filter(|(k, _)| k != "version" && k != "command")
        .map(|(k, v)| (k, v.to_text()))
        .collect();
    if let Some(c) = &meta.command {
        entries.push(("command".into(), c.replace(['\n', '\r'], " ")));
    }
    for (k, v) in entries {
        let item = format!("; {k}={v}");
        // Bytes, not characters: VTK reads at most 256 bytes of the line.
        let room = VTK_HEADER_MAX.saturating_sub(line.len());
        if item.len() <= room {
            line.push_str(&item);
        } else if k == "command" && room > 12 {
            let mut cut = room - 3;
            while !item.is_char_boundary(cut) {
                cut -= 1;
            }
            line.push_str(&item[..cut]);
            line.push_str("...");
            break;
        }
    }
    line
}

/// Writes the legacy VTK file (`# vtk DataFile Version 4.2`, ASCII) with `meta` in its header
/// line ([`vtk_header_line`]).
///
/// # Errors
/// Write failures.
pub fn write_vtk_legacy_with<W: Write>(w: &mut W, m: &Mesh, meta: &Metadata) -> Result<()> {
    writeln!(w, "# vtk DataFile Version 4.2")?;
    writeln!(w, "{}", vtk_header_line(m, meta))?;
    writeln!(w, "ASCII")?;
    if m.faces_only {
        writeln!(w, "DATASET POLYDATA")?;
        writeln!(w, "POINTS {} double", m.points.len())?;
        write_points(w, m)?;
        let nf = m.n_faces();
        writeln!(w, "POLYGONS {} {}", nf, nf + m.face_verts.len())?;
        for f in 0..nf {
            let l = m.face(f);
            write!(w, "{}", l.len())?;
            for p in l {
                write!(w, " {p}")?;
            }
            writeln!(w)?;
        }
        writeln!(w, "CELL_DATA {nf}")?;
        writeln!(w, "FIELD FieldData 3")?;
        writeln!(w, "cell 1 {nf} int")?;
        write_lines(w, m.face_cell.iter())?;
        writeln!(w, "neighbor 1 {nf} int")?;
        write_lines(w, m.face_neighbor.iter())?;
        writeln!(w, "area 1 {nf} double")?;
        write_lines(w, m.face_area.iter().map(|a| format!("{a:e}")))?;
        return Ok(());
    }
    writeln!(w, "DATASET UNSTRUCTURED_GRID")?;
    writeln!(w, "POINTS {} double", m.points.len())?;
    write_points(w, m)?;
    let nc = m.cells.len();
    // Each polyhedron: n, then nFaces, then per face: nPts and the ids; n counts what follows.
    let size: usize = (0..nc)
        .map(|c| 2 + m.cell_faces(c).map(|f| 1 + m.face(f).len()).sum::<usize>())
        .sum();
    writeln!(w, "CELLS {nc} {size}")?;
    for c in 0..nc {
        let r = m.cell_faces(c);
        let n: usize = 1 + r.clone().map(|f| 1 + m.face(f).len()).sum::<usize>();
        write!(w, "{n} {}", r.len())?;
        for f in r {
            let l = m.face(f);
            write!(w, " {}", l.len())?;
            for p in l {
                write!(w, " {p}")?;
            }
        }
        writeln!(w)?;
    }
    writeln!(w, "CELL_TYPES {nc}")?;
    write_lines(w, (0..nc).map(|_| VTK_POLYHEDRON))?;
    writeln!(w, "CELL_DATA {nc}")?;
    writeln!(w, "FIELD FieldData 4")?;
    writeln!(w, "seed_id 1 {nc} int")?;
    write_lines(w, m.cells.iter().map(|c| c.id))?;
    writeln!(w, "volume 1 {nc} double")?;
    write_lines(w, m.cells.iter().map(|c| format!("{:e}", c.volume)))?;
    writeln!(w, "surface_area 1 {nc} double")?;
    write_lines(w, m.cells.iter().map(|c| format!("{:e}", c.area)))?;
    writeln!(w, "n_faces 1 {nc} int")?;
    write_lines(w, m.cells.iter().map(|c| c.n_faces))?;
    Ok(())
}

/// Writes the XML unstructured grid (`.vtu`) with ASCII arrays: [`super::vtkxml::write_vtk_xml`]
/// with [`VtkEncoding::Ascii`](super::vtkxml::VtkEncoding) and the default metadata.
/// Polyhedra use the `faces`/`faceoffsets` arrays (read by VTK ≥ 5.8, ParaView, meshio).
///
/// # Errors
/// Write failures.
pub fn write_vtu<W: Write>(w: &mut W, m: &Mesh) -> Result<()> {
    use super::vtkxml::{write_vtk_xml, VtkEncoding, VtkXmlKind};
    write_vtk_xml(
        w,
        m,
        VtkXmlKind::UnstructuredGrid,
        VtkEncoding::Ascii,
        &super::table::Metadata::default(),
    )
}
