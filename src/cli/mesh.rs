//! `vorocosm mesh`: exact face meshes for ParaView, MeshLab, Blender (VTK, VTU, PLY, OBJ).

use super::common::{parse_list, SeedDomainArgs};
use anyhow::{bail, Context};
use std::path::PathBuf;
use std::time::Instant;
use vorocosm::geom::Aabb;
use vorocosm::io::mesh::{build_mesh, read_ids, write_mesh, MeshFormat, MeshSelection};

/// Output format names of `--format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormatArg {
    /// VTK legacy unstructured grid (ASCII).
    Vtk,
    /// VTK XML unstructured grid.
    Vtu,
    /// PLY (binary little-endian; `--ascii` for text).
    Ply,
    /// Wavefront OBJ.
    Obj,
}

/// Write exact face meshes of the tessellation.
#[derive(clap::Args, Debug)]
pub struct MeshArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// Output format: vtk (legacy), vtu (XML), ply (binary little-endian; --ascii for text),
    /// obj (required).
    #[arg(long, value_name = "vtk|vtu|ply|obj")]
    pub format: Option<String>,
    /// Each face once with both cell ids (cell, neighbor; neighbor < 0 = wall), instead of one
    /// closed polyhedron per cell.
    #[arg(long)]
    pub faces_only: bool,
    /// Cells to write: box:x0,y0,z0,x1,y1,z1 | sphere:cx,cy,cz,R | plane:nx,ny,nz,d (the cells
    /// cut by n·x = d) | ids:FILE (whitespace/comma separated ids). Default: all cells.
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    pub select: Option<String>,
    /// PLY only: write ASCII instead of binary little-endian.
    #[arg(long)]
    pub ascii: bool,
    /// Output file (required).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Parses a `--select` value.
pub fn parse_select(s: &str) -> anyhow::Result<MeshSelection> {
    let (kind, rest) = s.split_once(':').with_context(|| {
        format!("--select '{s}': expected box:..., sphere:..., plane:... or ids:FILE")
    })?;
    let nums = |n: usize| -> anyhow::Result<Vec<f64>> {
        let v = parse_list(rest).map_err(|e| anyhow::anyhow!("--select {kind}: {e}"))?;
        if v.len() != n {
            bail!("--select {kind} needs {n} numbers, got {}", v.len());
        }
        Ok(v)
    };
    Ok(match kind {
        "box" => {
            let v = nums(6)?;
            for k in 0..3 {
                if v[k] > v[k + 3] {
                    bail!("--select box: lower corner exceeds upper corner on axis {k}");
                }
            }
            MeshSelection::Box(Aabb::new([v[0], v[1], v[2]], [v[3], v[4], v[5]]))
        }
        "sphere" => {
            let v = nums(4)?;
            if v[3] <= 0.0 {
                bail!("--select sphere: radius must be positive, got {}", v[3]);
            }
            MeshSelection::Sphere {
                center: [v[0], v[1], v[2]],
                radius: v[3],
            }
        }
        "plane" => {
            let v = nums(4)?;
            MeshSelection::Plane {
                normal: [v[0], v[1], v[2]],
                offset: v[3],
            }
        }
        "ids" => {
            let p = PathBuf::from(rest);
            MeshSelection::Ids(read_ids(&p).context("reading --select ids")?)
        }
        _ => bail!("--select '{kind}': expected box, sphere, plane or ids"),
    })
}

/// Parses a `--format` value (checked here rather than by clap so that the error is one line).
pub fn parse_format(s: &str) -> anyhow::Result<FormatArg> {
    Ok(match s.to_ascii_lowercase().as_str() {
        "vtk" => FormatArg::Vtk,
        "vtu" => FormatArg::Vtu,
        "ply" => FormatArg::Ply,
        "obj" => FormatArg::Obj,
        _ => bail!("--format '{s}': expected vtk, vtu, ply or obj"),
    })
}

/// Runs the sub-command.
pub fn run(a: MeshArgs) -> anyhow::Result<()> {
    let fmt = parse_format(
        a.format
            .as_deref()
            .context("--format vtk|vtu|ply|obj is required")?,
    )?;
    let out = a.out.clone().context("--out FILE is required")?;
    let sel = match &a.select {
        Some(s) => parse_select(s)?,
        None => MeshSelection::All,
    };
    if a.ascii && fmt != FormatArg::Ply {
        bail!("--ascii only applies to --format ply (VTK, VTU and OBJ are written as text)");
    }
    let format = match fmt {
        FormatArg::Vtk => MeshFormat::Vtk,
        FormatArg::Vtu => MeshFormat::Vtu,
        FormatArg::Ply if a.ascii => MeshFormat::PlyAscii,
        FormatArg::Ply => MeshFormat::PlyBinary,
        FormatArg::Obj => MeshFormat::Obj,
    };
    let pool = a.sd.pool()?;
    let threads = pool.current_num_threads();
    pool.install(|| -> anyhow::Result<()> {
        let t = a.sd.tessellation()?;
        let start = Instant::now();
        let m = build_mesh(&t, &sel, a.faces_only)?;
        if m.cells.is_empty() {
            bail!(
                "--select {}: no cell selected (nothing to write)",
                a.select.as_deref().unwrap_or("all")
            );
        }
        let bytes = m.heap_bytes();
        write_mesh(&out, &m, format)?;
        let seconds = start.elapsed().as_secs_f64();
        let wall_faces = m.face_neighbor.iter().filter(|&&n| n < 0).count();
        let j = serde_json::json!({
            "out": out.display().to_string(),
            "format": format!("{format:?}"),
            "faces_only": a.faces_only,
            "cells": m.cells.len(),
            "points": m.points.len(),
            "faces": m.n_faces(),
            "wall_faces": wall_faces,
            "vertex_keys": m.n_keys,
            "max_weld_offset": m.max_weld_offset,
            "volume_sum": m.cells.iter().map(|c| c.volume).sum::<f64>(),
            "mesh_bytes": bytes,
            "peak_builder_bytes": m.builder_bytes,
            "seeds": t.len(),
            "periodic": t.domain().periodic,
            "rng_seed": a.sd.seed,
            "seconds": seconds,
            "threads": threads,
            "version": env!("CARGO_PKG_VERSION"),
        });
        println!("{}", serde_json::to_string_pretty(&j)?);
        Ok(())
    })
}
