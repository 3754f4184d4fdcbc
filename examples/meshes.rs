//! Meshes in every format: `cargo run --release --example meshes -- OUTDIR`.
//!
//! Writes the cells of 300 Poisson seeds in [0,2]×[0,1]² as VTU polyhedra (binary, zlib, ASCII)
//! and the faces (each once, with both cell ids) as VTP (binary, zlib) and PLY, with the run's
//! metadata as FieldData. The Python test `tests/python/test_meshes.py` reads them with the
//! `vtk` wheel (what ParaView runs) and plyfile.

use vorocosm::io::mesh::{write_mesh_with, MeshFormat};
use vorocosm::io::table::Metadata;
use vorocosm::mesh::{build_mesh, MeshSelection};
use vorocosm::prelude::*;

fn main() -> vorocosm::Result<()> {
    let Some(out) = std::env::args().nth(1).map(std::path::PathBuf::from) else {
        eprintln!("usage: meshes OUTDIR");
        std::process::exit(2);
    };
    std::fs::create_dir_all(&out).map_err(|e| Error::Io {
        path: out.clone(),
        source: e,
    })?;
    let d = Domain::walls([0.0; 3], [2.0, 1.0, 1.0]);
    let t = Tessellation::new(SeedSet::poisson(300, &d.bounds, 5)?, d)?;
    let meta = Metadata::new().domain(&d).rng_seed(5).length_unit("Mpc/h");
    let cells = build_mesh(&t, &MeshSelection::All, false)?;
    let faces = build_mesh(&t, &MeshSelection::All, true)?;
    for (m, name, f) in [
        (&cells, "cells.vtu", MeshFormat::Vtu),
        (&cells, "cells_zlib.vtu", MeshFormat::VtuZlib),
        (&cells, "cells_ascii.vtu", MeshFormat::VtuAscii),
        (&faces, "faces.vtp", MeshFormat::Vtp),
        (&faces, "faces_zlib.vtp", MeshFormat::VtpZlib),
        (&faces, "faces.ply", MeshFormat::PlyBinary),
        (&cells, "cells.ply", MeshFormat::PlyBinary),
    ] {
        write_mesh_with(&out.join(name), m, f, &meta)?;
    }
    Ok(())
}
