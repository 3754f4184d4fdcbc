//! Readers and writers of file formats (CSV, ECSV, FITS, JSON metadata, meshes) and atomic
//! output files. Nothing else lives here.
//!
//! * [`output`] — [`output::AtomicFile`] / [`output::Output`]: complete or absent files, `-` as
//!   stdout, the unfinished-file registry for signal handlers, path-conflict checks.
//! * [`table`] — typed columns, [`table::Metadata`], the streaming [`table::TableWriter`]
//!   (CSV / ECSV / FITS BINTABLE), the [`table::Table`] that readers return and
//!   [`table::read_table`].
//! * [`points`] — the one entry point for seed files: [`points::read_points`] (named
//!   coordinate columns, an id column carried to outputs).
//! * [`cell_table`] — the columns of the cells and faces tables of `vorocosm cells`.
//! * [`section_table`] — the columns of the plane/sphere section and polygon tables.
//! * [`csv`], [`ecsv`], [`fits`] — the formats themselves.
//! * [`mesh`] (writing; the mesh model is [`crate::mesh`]), [`vtk`] (legacy and ASCII VTU),
//!   [`vtkxml`] (binary/zlib VTU and VTP with FieldData), [`ply`], [`obj`] — face meshes.

pub mod cell_table;
pub mod csv;
pub mod ecsv;
pub mod fits;
pub mod mesh;
pub mod obj;
pub mod output;
pub mod ply;
pub mod points;
pub mod section_table;
pub mod table;
pub mod vtk;
pub mod vtkxml;

/// Longest excerpt of user input an error message quotes (characters).
pub const MAX_EXCERPT: usize = 200;

/// A bounded, single-line excerpt of user input for error messages: at most [`MAX_EXCERPT`]
/// characters, control characters shown as `\u{..}` escapes, the length noted when cut.
pub fn clip(s: &str) -> String {
    let mut out = String::new();
    for (n, c) in s.chars().enumerate() {
        if n >= MAX_EXCERPT {
            out.push_str(&format!("… ({} bytes in all)", s.len()));
            return out;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// [`clip`] of bytes that may not be UTF-8.
pub fn clip_bytes(b: &[u8]) -> String {
    let cut = &b[..b.len().min(4 * MAX_EXCERPT)];
    let s = clip(&String::from_utf8_lossy(cut));
    if cut.len() < b.len() && !s.ends_with("in all)") {
        format!("{s}… ({} bytes in all)", b.len())
    } else {
        s
    }
}
