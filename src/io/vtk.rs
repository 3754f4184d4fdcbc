//! VTK writers for ParaView and VisIt: the legacy format (`.vtk`, ASCII, version 4.2) and the
//! XML unstructured grid (`.vtu`, ASCII data arrays).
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

/// Distinct points of cell `c`, in order of first use.
fn cell_points(m: &Mesh, c: usize, seen: &mut [u32]) -> Vec<u32> {
    let mut out = Vec::new();
    for f in m.cell_faces(c) {
        for &p in m.face(f) {
            if seen[p as usize] != c as u32 {
                seen[p as usize] = c as u32;
                out.push(p);
            }
        }
    }
    out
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

/// Writes the legacy VTK file (`# vtk DataFile Version 4.2`, ASCII).
///
/// # Errors
/// Write failures.
pub fn write_vtk_legacy<W: Write>(w: &mut W, m: &Mesh) -> Result<()> {
    writeln!(w, "# vtk DataFile Version 4.2")?;
    writeln!(
        w,
        "vorocosm {} exact Voronoi {} ({} cells{})",
        env!("CARGO_PKG_VERSION"),
        if m.faces_only { "faces" } else { "cells" },
        m.cells.len(),
        if m.periodic { ", periodic" } else { "" }
    )?;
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

fn data_array<W: Write, T: std::fmt::Display>(
    w: &mut W,
    ty: &str,
    name: &str,
    it: impl Iterator<Item = T>,
) -> Result<()> {
    writeln!(
        w,
        "        <DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
    )?;
    write_lines(w, it)?;
    writeln!(w, "        </DataArray>")
}

/// Writes the XML unstructured grid (`.vtu`, VTKFile version 1.0, ASCII arrays). Polyhedra use
/// the `faces`/`faceoffsets` arrays (read by VTK ≥ 5.8, ParaView, meshio).
///
/// # Errors
/// Write failures.
pub fn write_vtu<W: Write>(w: &mut W, m: &Mesh) -> Result<()> {
    let nc = if m.faces_only {
        m.n_faces()
    } else {
        m.cells.len()
    };
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(
        w,
        "<!-- vorocosm {} exact Voronoi {}{} -->",
        env!("CARGO_PKG_VERSION"),
        if m.faces_only { "faces" } else { "cells" },
        if m.periodic { ", periodic" } else { "" }
    )?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{nc}\">",
        m.points.len()
    )?;
    writeln!(w, "      <Points>")?;
    data_array(
        w,
        "Float64\" NumberOfComponents=\"3",
        "Points",
        m.points
            .iter()
            .map(|p| format!("{:e} {:e} {:e}", p[0], p[1], p[2])),
    )?;
    writeln!(w, "      </Points>")?;
    writeln!(w, "      <Cells>")?;
    if m.faces_only {
        data_array(w, "Int64", "connectivity", m.face_verts.iter())?;
        data_array(w, "Int64", "offsets", m.face_start[1..].iter())?;
        data_array(w, "UInt8", "types", (0..nc).map(|_| VTK_POLYGON))?;
        writeln!(w, "      </Cells>")?;
        writeln!(w, "      <CellData Scalars=\"cell\">")?;
        data_array(w, "Int64", "cell", m.face_cell.iter())?;
        data_array(w, "Int64", "neighbor", m.face_neighbor.iter())?;
        data_array(
            w,
            "Float64",
            "area",
            m.face_area.iter().map(|a| format!("{a:e}")),
        )?;
    } else {
        // Streamed from the mesh (no copy of the face stream): each array is one pass.
        let mut seen = vec![u32::MAX; m.points.len()];
        data_array(
            w,
            "Int64",
            "connectivity",
            (0..nc).flat_map(|c| cell_points(m, c, &mut seen)),
        )?;
        seen.fill(u32::MAX);
        data_array(
            w,
            "Int64",
            "offsets",
            (0..nc).scan(0usize, |acc, c| {
                *acc += cell_points(m, c, &mut seen).len();
                Some(*acc)
            }),
        )?;
        data_array(w, "UInt8", "types", (0..nc).map(|_| VTK_POLYHEDRON))?;
        data_array(
            w,
            "Int64",
            "faces",
            (0..nc).flat_map(|c| {
                let r = m.cell_faces(c);
                std::iter::once(r.len() as u32).chain(r.flat_map(|f| {
                    let l = m.face(f);
                    std::iter::once(l.len() as u32).chain(l.iter().copied())
                }))
            }),
        )?;
        data_array(
            w,
            "Int64",
            "faceoffsets",
            (0..nc).scan(0usize, |acc, c| {
                *acc += 1 + m.cell_faces(c).map(|f| 1 + m.face(f).len()).sum::<usize>();
                Some(*acc)
            }),
        )?;
        writeln!(w, "      </Cells>")?;
        writeln!(w, "      <CellData Scalars=\"seed_id\">")?;
        data_array(w, "Int64", "seed_id", m.cells.iter().map(|c| c.id))?;
        data_array(
            w,
            "Float64",
            "volume",
            m.cells.iter().map(|c| format!("{:e}", c.volume)),
        )?;
        data_array(
            w,
            "Float64",
            "surface_area",
            m.cells.iter().map(|c| format!("{:e}", c.area)),
        )?;
        data_array(w, "Int64", "n_faces", m.cells.iter().map(|c| c.n_faces))?;
    }
    writeln!(w, "      </CellData>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")
}
