//! Readers and writers of file formats (CSV, JSON, FITS, meshes).

pub mod table;
