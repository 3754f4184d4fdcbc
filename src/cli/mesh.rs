//! `vorocosm mesh`: exact face meshes for ParaView, MeshLab, Blender (VTK, VTU, PLY, OBJ).

use super::common::{self, parse_list, SeedDomainArgs};
use super::output;
use super::progress::Progress;
use anyhow::{bail, Context};
use std::path::{Path, PathBuf};
use std::time::Instant;
use vorocosm::geom::Aabb;
use vorocosm::io::mesh::{build_mesh, read_ids, write_mesh_with, MeshFormat, MeshSelection};

/// Output format names of `--format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormatArg {
    /// VTK legacy unstructured grid (ASCII).
    Vtk,
    /// VTK XML unstructured grid (binary; --ascii, --compress).
    Vtu,
    /// VTK XML PolyData: the face polygons (binary; --ascii, --compress).
    Vtp,
    /// PLY (binary little-endian; `--ascii` for text).
    Ply,
    /// Wavefront OBJ.
    Obj,
}

const EXAMPLES: &str = "\
Examples:
  vorocosm mesh --poisson 1000 --format vtu --out cells.vtu
  vorocosm mesh --poisson 1e4 --side 10 --format ply --faces-only --select sphere:5,5,5,2 --out faces.ply
  vorocosm mesh --seeds seeds.csv --side 1 --format obj --out - > cells.obj

Coordinates in the length unit of the seeds. The file is written complete or not at all.";

/// Write exact face meshes of the tessellation.
#[derive(clap::Args, Debug)]
#[command(after_help = EXAMPLES)]
pub struct MeshArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// Output format (required): vtk (legacy ASCII), vtu (XML unstructured grid, binary), vtp
    /// (XML PolyData of the faces, binary: the pair of --faces-only), ply (binary little-endian),
    /// obj.
    #[arg(long, value_name = "vtk|vtu|vtp|ply|obj")]
    pub format: Option<String>,
    /// Each face once with both cell ids (cell, neighbor; neighbor < 0 = wall), instead of one
    /// closed polyhedron per cell.
    #[arg(long)]
    pub faces_only: bool,
    /// Cells to write: box:x0,y0,z0,x1,y1,z1 | sphere:cx,cy,cz,R | plane:nx,ny,nz,d (the cells
    /// cut by n·x = d) | ids:FILE (whitespace/comma separated ids). Default: all cells.
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    pub select: Option<String>,
    /// vtu, vtp, ply: write ASCII instead of binary.
    #[arg(long)]
    pub ascii: bool,
    /// vtu, vtp: zlib-compress the binary data.
    #[arg(long)]
    pub compress: bool,
    /// Output file (required); `-` for stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print a JSON summary (counts, bytes and run metadata) on stdout.
    #[arg(long)]
    pub summary: bool,
}

/// Memory of the mesh: ~3 kB per selected cell (the welded mesh ~1.3 kB and the builder's
/// peak ~1.7 kB, measured on 1e5 Poisson cells), the selected share estimated from the
/// selection's volume.
fn mesh_need(
    sd: &SeedDomainArgs,
    sel: &MeshSelection,
) -> anyhow::Result<super::limits::MemoryNeed> {
    let mut m = sd.memory_need()?;
    let n = sd.seed_count()? as f64;
    let b = sd.analysis_box()?;
    let share = match sel {
        MeshSelection::Box(x) => {
            let v: f64 = (0..3)
                .map(|k| (x.hi[k].min(b.hi[k]) - x.lo[k].max(b.lo[k])).max(0.0))
                .product();
            (v / b.volume()).min(1.0)
        }
        MeshSelection::Sphere { radius, .. } => {
            (4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) / b.volume()).min(1.0)
        }
        MeshSelection::Plane { .. } => (3.0 * n.powf(-1.0 / 3.0)).min(1.0),
        MeshSelection::Ids(v) => (v.len() as f64 / n).min(1.0),
        MeshSelection::All => 1.0,
    };
    let cells = (n * share).ceil();
    m.add(
        (cells * 3000.0) as u128,
        format!("a mesh of ~{cells:.0} cells at ~3 kB each"),
    );
    Ok(m)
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
        "vtp" => FormatArg::Vtp,
        "ply" => FormatArg::Ply,
        "obj" => FormatArg::Obj,
        _ => bail!(
            "--format '{}': expected vtk, vtu, vtp, ply or obj",
            super::limits::clip(s)
        ),
    })
}

/// Runs the sub-command.
pub fn run(a: MeshArgs) -> anyhow::Result<()> {
    let fmt = parse_format(
        a.format
            .as_deref()
            .context("--format vtk|vtu|vtp|ply|obj is required")?,
    )?;
    let out = a.out.clone().context("--out FILE is required")?;
    let mut outs = vec![("--out", out.as_path())];
    if a.summary {
        outs.push(("--summary", Path::new("-")));
    }
    let mut ins: Vec<(&str, &Path)> =
        a.sd.seeds
            .iter()
            .map(|p| ("--seeds", p.as_path()))
            .collect();
    let ids_file = a
        .select
        .as_deref()
        .and_then(|s| s.strip_prefix("ids:"))
        .map(PathBuf::from);
    if let Some(p) = &ids_file {
        ins.push(("--select ids:", p.as_path()));
    }
    output::check_distinct(&outs, &ins)?;
    let sel = match &a.select {
        Some(s) => parse_select(s)?,
        None => MeshSelection::All,
    };
    if a.ascii && matches!(fmt, FormatArg::Vtk | FormatArg::Obj) {
        bail!("--ascii applies to --format vtu, vtp and ply (vtk and obj are text already)");
    }
    if a.compress && !matches!(fmt, FormatArg::Vtu | FormatArg::Vtp) {
        bail!("--compress applies to --format vtu and vtp");
    }
    if a.compress && a.ascii {
        bail!("--compress and --ascii exclude each other");
    }
    let format = match fmt {
        FormatArg::Vtk => MeshFormat::Vtk,
        FormatArg::Vtu if a.ascii => MeshFormat::VtuAscii,
        FormatArg::Vtu if a.compress => MeshFormat::VtuZlib,
        FormatArg::Vtu => MeshFormat::Vtu,
        FormatArg::Vtp if a.ascii => MeshFormat::VtpAscii,
        FormatArg::Vtp if a.compress => MeshFormat::VtpZlib,
        FormatArg::Vtp => MeshFormat::Vtp,
        FormatArg::Ply if a.ascii => MeshFormat::PlyAscii,
        FormatArg::Ply => MeshFormat::PlyBinary,
        FormatArg::Obj => MeshFormat::Obj,
    };
    common::check_memory(&mesh_need(&a.sd, &sel)?)?;
    let pool = common::pool()?;
    let threads = pool.current_num_threads();
    let progress = Progress::start();
    pool.install(|| -> anyhow::Result<()> {
        let t = a.sd.tessellation(&progress)?;
        let start = Instant::now();
        progress.phase("computing the cells and welding the mesh", None);
        let m = build_mesh(&t, &sel, a.faces_only)?;
        if m.cells.is_empty() {
            bail!(
                "--select {}: no cell selected (nothing to write)",
                a.select.as_deref().unwrap_or("all")
            );
        }
        let bytes = m.heap_bytes();
        let meta = common::metadata(&a.sd, &t);
        progress.phase(&format!("writing {}", out.display()), None);
        output::write_via_path(&out, |p| {
            write_mesh_with(p, &m, format, &meta)
                .with_context(|| format!("writing {}", out.display()))
        })?;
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
            "units": {"volume_sum": format!("{}^3", a.sd.length_unit), "mesh_bytes": "B"},
            "meta": meta.to_json(),
        });
        progress.finish();
        if a.summary {
            output::print_json(&j)?;
        }
        Ok(())
    })
}
