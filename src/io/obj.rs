//! Wavefront OBJ writer of the face polygons of a [`Mesh`]: `v x y z` lines, then one group
//! `g cell_<id>` per cell with its faces (`f` lines, 1-based indices, counter-clockwise seen from
//! outside the cell). OBJ carries no per-face data: use PLY or VTK for the cell ids and areas.
//! In face mode a group holds the faces written from that cell (see [`super::mesh`]).

use super::mesh::Mesh;
use super::table::Metadata;
use std::io::{Result, Write};

/// Writes the OBJ file.
///
/// # Errors
/// Write failures.
pub fn write_obj<W: Write>(w: &mut W, m: &Mesh) -> Result<()> {
    write_obj_with(w, m, &Metadata::default())
}

/// Writes the OBJ file (see [`write_obj`]) with `meta` as `# key: value` comment lines, one per
/// entry, after the first line.
///
/// # Errors
/// Write failures.
pub fn write_obj_with<W: Write>(w: &mut W, m: &Mesh, meta: &Metadata) -> Result<()> {
    writeln!(
        w,
        "# vorocosm {} exact Voronoi {} of {} cells{}",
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
        writeln!(w, "# {k}: {}", v.to_text())?;
    }
    writeln!(w, "# {} vertices, {} faces", m.points.len(), m.n_faces())?;
    for p in &m.points {
        writeln!(w, "v {:e} {:e} {:e}", p[0], p[1], p[2])?;
    }
    for (c, cell) in m.cells.iter().enumerate() {
        let r = m.cell_faces(c);
        if r.is_empty() {
            continue;
        }
        writeln!(w, "g cell_{}", cell.id)?;
        for f in r {
            w.write_all(b"f")?;
            for &p in m.face(f) {
                write!(w, " {}", p + 1)?;
            }
            writeln!(w)?;
        }
    }
    Ok(())
}
