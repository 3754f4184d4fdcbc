//! Readers and writers of file formats (CSV, JSON, FITS, meshes). Nothing else lives here.

pub mod csv;
pub mod fits;
pub mod mesh;
pub mod obj;
pub mod ply;
pub mod table;
pub mod vtk;
