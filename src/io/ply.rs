//! PLY writer (binary little-endian or ASCII) of the face polygons of a [`Mesh`], for MeshLab,
//! Blender, Open3D and the like.
//!
//! ```text
//! element vertex N      property double x, y, z
//! element face F        property list uchar int vertex_indices   (uint when a face has > 255)
//!                       property int cell       (the cell the face is written from)
//!                       property int neighbor   (the other cell; −1 … −6 = wall x0 … z1)
//!                       property double area
//! ```
//! In polyhedra mode every cell's faces are written (a face between two selected cells appears
//! twice, once per cell, each outward); in face mode each face once (see [`super::mesh`]).

use super::mesh::Mesh;
use super::table::Metadata;
use std::io::{Result, Write};

/// Writes the PLY file; `ascii` selects `format ascii 1.0`, otherwise
/// `format binary_little_endian 1.0`. The default [`Metadata`] is in the comments.
///
/// # Errors
/// Write failures.
pub fn write_ply<W: Write>(w: &mut W, m: &Mesh, ascii: bool) -> Result<()> {
    write_ply_with(w, m, ascii, &Metadata::default())
}

/// Writes the PLY file (see [`write_ply`]) with `meta` as `comment key: value` header lines,
/// one per entry (plyfile: `PlyData.comments`).
///
/// # Errors
/// Write failures.
pub fn write_ply_with<W: Write>(w: &mut W, m: &Mesh, ascii: bool, meta: &Metadata) -> Result<()> {
    let wide = m.max_face_len() > 255;
    writeln!(w, "ply")?;
    writeln!(
        w,
        "format {} 1.0",
        if ascii {
            "ascii"
        } else {
            "binary_little_endian"
        }
    )?;
    writeln!(
        w,
        "comment vorocosm {} exact Voronoi {} of {} cells{}",
        env!("CARGO_PKG_VERSION"),
        if m.faces_only {
            "faces (each once)"
        } else {
            "cell surfaces"
        },
        m.cells.len(),
        if m.periodic { ", periodic" } else { "" }
    )?;
    for (k, v) in meta.entries() {
        writeln!(w, "comment {k}: {}", v.to_text())?;
    }
    writeln!(w, "element vertex {}", m.points.len())?;
    for c in ["x", "y", "z"] {
        writeln!(w, "property double {c}")?;
    }
    writeln!(w, "element face {}", m.n_faces())?;
    writeln!(
        w,
        "property list {} int vertex_indices",
        if wide { "uint" } else { "uchar" }
    )?;
    writeln!(w, "property int cell")?;
    writeln!(w, "property int neighbor")?;
    writeln!(w, "property double area")?;
    writeln!(w, "end_header")?;
    if ascii {
        for p in &m.points {
            writeln!(w, "{:e} {:e} {:e}", p[0], p[1], p[2])?;
        }
        for f in 0..m.n_faces() {
            let l = m.face(f);
            write!(w, "{}", l.len())?;
            for p in l {
                write!(w, " {p}")?;
            }
            writeln!(
                w,
                " {} {} {:e}",
                m.face_cell[f], m.face_neighbor[f], m.face_area[f]
            )?;
        }
    } else {
        for p in &m.points {
            for c in p {
                w.write_all(&c.to_le_bytes())?;
            }
        }
        for f in 0..m.n_faces() {
            let l = m.face(f);
            if wide {
                w.write_all(&(l.len() as u32).to_le_bytes())?;
            } else {
                w.write_all(&[l.len() as u8])?;
            }
            for &p in l {
                w.write_all(&(p as i32).to_le_bytes())?;
            }
            w.write_all(&(m.face_cell[f] as i32).to_le_bytes())?;
            w.write_all(&(m.face_neighbor[f] as i32).to_le_bytes())?;
            w.write_all(&m.face_area[f].to_le_bytes())?;
        }
    }
    Ok(())
}
