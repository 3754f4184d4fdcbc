//! Writing meshes: [`write_mesh`] dispatches a [`Mesh`] to the format writers ([`super::vtk`],
//! [`super::ply`], [`super::obj`]) through an atomic output file, and [`read_ids`] reads the
//! seed-id lists of `--select ids:FILE`. The mesh model, the weld and the selections live in
//! [`crate::mesh`] (re-exported here for existing callers).

pub use crate::mesh::{
    build_mesh, cell_cut_by_plane, selection_ids, CellPiece, FaceFilter, Mesh, MeshBuilder,
    MeshCell, MeshSelection,
};

use super::table::Metadata;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Output format of [`write_mesh`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// VTK legacy (`.vtk`, ASCII, version 4.2): unstructured grid of `VTK_POLYHEDRON` cells, or
    /// polydata of polygons in face mode.
    Vtk,
    /// VTK XML unstructured grid (`.vtu`), data appended as raw binary.
    Vtu,
    /// VTK XML unstructured grid, ASCII data arrays.
    VtuAscii,
    /// VTK XML unstructured grid, data appended zlib-compressed.
    VtuZlib,
    /// VTK XML PolyData (`.vtp`: the face polygons, for `--faces-only`), raw binary.
    Vtp,
    /// VTK XML PolyData, ASCII.
    VtpAscii,
    /// VTK XML PolyData, zlib-compressed.
    VtpZlib,
    /// PLY, binary little-endian.
    PlyBinary,
    /// PLY, ASCII.
    PlyAscii,
    /// Wavefront OBJ (groups per cell).
    Obj,
}

/// Writes `mesh` to `path` in `format`, atomically (see [`super::output`]), with the default
/// [`Metadata`] (version and command line; the VTK XML formats store it as FieldData).
///
/// # Errors
/// As [`write_mesh_with`].
pub fn write_mesh(path: &Path, mesh: &Mesh, format: MeshFormat) -> Result<()> {
    write_mesh_with(path, mesh, format, &Metadata::new())
}

/// Writes `mesh` to `path` in `format` through an [`AtomicFile`](super::output::AtomicFile):
/// the file appears complete or not at all. `meta` goes into the VTK XML FieldData, the PLY
/// `comment` lines, the OBJ `#` lines and (as much as its 256 characters hold) the legacy VTK
/// header line.
///
/// # Errors
/// [`Error::Io`] naming `path` (a full disk included); [`Error::param`] if ids exceed the 32-bit
/// signed integers PLY and legacy VTK store.
pub fn write_mesh_with(
    path: &Path,
    mesh: &Mesh,
    format: MeshFormat,
    meta: &Metadata,
) -> Result<()> {
    if mesh.points.len() > i32::MAX as usize
        || mesh.cells.iter().any(|c| c.id > i32::MAX as u32)
        || mesh.face_neighbor.iter().any(|&n| n > i32::MAX as i64)
    {
        return Err(Error::param(
            "mesh",
            "more than 2^31 points or seed ids: not representable in the output formats",
        ));
    }
    use super::vtkxml::{write_vtk_xml, VtkEncoding as E, VtkXmlKind as K};
    super::output::write_atomic(path, |w| {
        match format {
            MeshFormat::Vtk => super::vtk::write_vtk_legacy_with(w, mesh, meta),
            MeshFormat::Vtu => write_vtk_xml(w, mesh, K::UnstructuredGrid, E::Binary, meta),
            MeshFormat::VtuAscii => write_vtk_xml(w, mesh, K::UnstructuredGrid, E::Ascii, meta),
            MeshFormat::VtuZlib => write_vtk_xml(w, mesh, K::UnstructuredGrid, E::Zlib, meta),
            MeshFormat::Vtp => write_vtk_xml(w, mesh, K::PolyData, E::Binary, meta),
            MeshFormat::VtpAscii => write_vtk_xml(w, mesh, K::PolyData, E::Ascii, meta),
            MeshFormat::VtpZlib => write_vtk_xml(w, mesh, K::PolyData, E::Zlib, meta),
            MeshFormat::PlyBinary => super::ply::write_ply_with(w, mesh, false, meta),
            MeshFormat::PlyAscii => super::ply::write_ply_with(w, mesh, true, meta),
            MeshFormat::Obj => super::obj::write_obj_with(w, mesh, meta),
        }
        .map_err(|e| w.io_error(e))
    })
}

/// Reads a list of seed ids: integers separated by whitespace, commas or newlines; `#` starts a
/// comment. (A CSV with a header `id` is also accepted: a first non-numeric token is skipped when
/// it is `id`.)
///
/// # Errors
/// [`Error::Io`] or [`Error::Format`] with the offending line.
pub fn read_ids(path: &Path) -> Result<Vec<u32>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: PathBuf::from(path),
        source,
    })?;
    let mut ids = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        for tok in line.split(|c: char| c.is_whitespace() || c == ',') {
            if tok.is_empty() || (ids.is_empty() && ln == 0 && tok == "id") {
                continue;
            }
            let v: u32 = tok.parse().map_err(|_| Error::Format {
                path: PathBuf::from(path),
                line: ln + 1,
                msg: format!("'{tok}' is not a seed id (a non-negative integer)"),
            })?;
            ids.push(v);
        }
    }
    if ids.is_empty() {
        return Err(Error::Format {
            path: PathBuf::from(path),
            line: 0,
            msg: "no seed ids in the file".into(),
        });
    }
    Ok(ids)
}
