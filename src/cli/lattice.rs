//! `vorocosm lattice`: the paper's pixel-lattice method on the same seeds as the exact engine,
//! and (with `--compare`) its error against the exact cells.

use super::common::{self, NumList, SeedDomainArgs};
use super::output::{self, StagedDir};
use anyhow::{bail, Context};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use vorocosm::io::section_table::seed_id;
use vorocosm::io::table::{Column, Dtype, Metadata, RowEncoder, TableFormat, TableWriter};
use vorocosm::lattice::compare::{
    compare_cuts, compare_spheres, exact_sections, fit_power, lattice_cuts, SampleStats,
};
use vorocosm::lattice::faces::{scan_volume, slice_galaxies};
use vorocosm::lattice::memory;
use vorocosm::lattice::thick::{thick_faces, thick_grid_bytes, ThickParams};
use vorocosm::lattice::{IndexBox, Labeller, LatticeSpec, Neighbourhood, PixelGrid, VolumeScan};
use vorocosm::sections::plane::{analysis_box, check_planes, random_triples, Plane};
use vorocosm::sections::slice::Slice;
use vorocosm::sections::sphere::{check_spheres, Sphere};

const AFTER_HELP: &str = "Examples:
  # 300,000 seeds in the paper's guard (volume x 1.2), 41 random triples of planes, 600^3 lattice,
  # per-cell and distribution errors against the exact sections:
  vorocosm lattice --poisson 300000 --amplify 1.2 --pixels 600 --triples 41 --compare --summary
  # convergence of the plane-cut areas with pixels (one exact pass, several lattices):
  vorocosm lattice --poisson 20000 --amplify 1.2 --pixels 100,200,400,800 --plane 0,0,1,0.5 --compare --summary
  # the 3D lattice: face pixels with their exact displacement, streamed to a CSV:
  vorocosm lattice --poisson 2000 --pixels 200 --compare --faces-out faces.csv --summary
  # the per-cell table and summary.json in a folder (the table as FITS):
  vorocosm lattice --poisson 3000 --pixels 100 --triples 2 --compare --out-dir lat --format fits
  # the paper's 2dFGRS-like slice (75 x 3 degrees, observer at the box centre), 5000 galaxies:
  vorocosm lattice --poisson 20000 --amplify 1.2 --pixels 400 --slice 0,75,3 --galaxies 5000 --summary
  # thick faces P(i,j,k), sigma = 0.01 box units, the paper's way and exactly:
  vorocosm lattice --poisson 12 --amplify 1.2 --pixels 60 --thick 0.01 --summary

Units: lengths in the box's units; areas in those units squared (the summary's distribution
block uses lambda^(-2/3), lambda = seeds / domain volume). Memory is checked before any lattice
array is allocated (global --max-memory, default: the available memory). Tables (--faces-out,
the per-cell table of --out-dir) are CSV, ECSV or FITS by extension or --format, with the run's
metadata; the JSON summary goes to stdout with --summary and to DIR/summary.json.";

/// The paper's pixel-lattice method, and its error against the exact engine.
#[derive(clap::Args, Debug)]
#[command(after_help = AFTER_HELP)]
pub struct LatticeArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// Lattice points per axis (≥ 2); a comma list (planes with --compare only) measures the
    /// convergence with one exact pass.
    #[arg(long, value_name = "P[,P...]", required = true)]
    pub pixels: String,
    /// Where the points sit: `nodes` (the paper's: δ = side/(pixels−1), both faces of the box
    /// included) or `centres` (voxel centres, δ = side/pixels).
    #[arg(long, value_name = "nodes|centres", default_value = "nodes")]
    pub pixel_grid: PixelGrid,
    /// Face pixels: a point with a differently labelled neighbour among its 6 face neighbours
    /// (default; a face pixel then lies within δ of its face) or all 26.
    #[arg(long, value_name = "6|26", default_value = "6")]
    pub neighbourhood: Neighbourhood,
    /// A cutting plane n·x = d (repeatable).
    #[arg(long, value_name = "nx,ny,nz,d", allow_hyphen_values = true)]
    pub plane: Vec<NumList>,
    /// K random triples of mutually perpendicular planes (the paper's stereology protocol).
    #[arg(long, value_name = "K", conflicts_with = "plane", value_parser = super::limits::count::<1>, allow_hyphen_values = true)]
    pub triples: Option<usize>,
    /// RNG seed of the random triples and of the galaxy choice.
    #[arg(long, value_name = "S", default_value_t = vorocosm::config::DEFAULT_RNG_SEED, value_parser = super::limits::rng_seed, allow_hyphen_values = true)]
    pub plane_seed: u64,
    /// A spherical cut (repeatable): solid angles by pixel counting on the sphere.
    #[arg(long, value_name = "cx,cy,cz,R", allow_hyphen_values = true)]
    pub sphere: Vec<NumList>,
    /// The paper's slice, observer at the box centre: RA centre and length and opening angle α
    /// in degrees, optional maximum distance (default: half the smallest side). Points with
    /// |Z − Z_obs| ≤ √(X²+Y²)·tan(α/2).
    #[arg(
        long,
        value_name = "ra,length,alpha[,rmax]",
        allow_hyphen_values = true
    )]
    pub slice: Option<NumList>,
    /// Galaxies drawn at random from the slice's face pixels (more than the slice has is an
    /// error).
    #[arg(long, value_name = "N", default_value_t = 0, value_parser = super::limits::count::<0>, allow_hyphen_values = true)]
    pub galaxies: usize,
    /// Thick faces: the probability grid P(i,j,k) with Gaussian σ (box units), the paper's way
    /// (distance to the nearest face pixel) and exactly (to the nearest exact face).
    #[arg(long, value_name = "SIGMA", allow_hyphen_values = true, value_parser = super::common::parse_number)]
    pub thick: Option<f64>,
    /// Compare with the exact engine on the same seeds and cuts.
    #[arg(long)]
    pub compare: bool,
    /// Face pixels (3D mode, or the chosen galaxies of a slice): x,y,z,i,j,k,cell[,distance]
    /// (.csv, .ecsv or .fits; `-` for stdout).
    #[arg(long, value_name = "FILE.csv")]
    pub faces_out: Option<PathBuf>,
    /// Folder for the per-cell table (cells.csv, or cells.ecsv / cells.fits with --format) and
    /// summary.json.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Table format of --faces-out and of the --out-dir table: csv, ecsv or fits [default: from
    /// the extension; the --out-dir table: csv].
    #[arg(long, value_name = "csv|ecsv|fits")]
    pub format: Option<TableFormat>,
    /// Print the JSON summary on stdout.
    #[arg(long)]
    pub summary: bool,
}

fn parse_pixels(s: &str) -> anyhow::Result<Vec<usize>> {
    let mut v = Vec::new();
    for t in s.split(',').filter(|t| !t.trim().is_empty()) {
        let x: f64 =
            super::common::parse_number(t).map_err(|e| anyhow::anyhow!("--pixels: {e}"))?;
        if x.fract() != 0.0 || x < 2.0 {
            bail!("--pixels must be whole numbers >= 2, got {t}");
        }
        if x > (1u64 << 20) as f64 {
            bail!("--pixels {t} is beyond the supported 2^20 points per axis");
        }
        v.push(x as usize);
    }
    if v.is_empty() {
        bail!("--pixels needs at least one value");
    }
    Ok(v)
}

/// The per-cell table of a mode: columns and a row writer, written into the staged --out-dir.
struct CellsTable {
    w: Option<TableWriter>,
}

impl CellsTable {
    fn create(
        path: Option<&Path>,
        format: Option<TableFormat>,
        cols: &[Column],
        meta: &Metadata,
    ) -> anyhow::Result<CellsTable> {
        Ok(CellsTable {
            w: path
                .map(|p| TableWriter::create(p, format, cols, meta))
                .transpose()?,
        })
    }
    fn row(&mut self, f: impl FnOnce(&mut RowEncoder)) -> anyhow::Result<()> {
        if let Some(w) = self.w.as_mut() {
            f(w.row()?);
        }
        Ok(())
    }
    fn finish(self) -> anyhow::Result<()> {
        if let Some(w) = self.w {
            w.finish()?;
        }
        Ok(())
    }
}

fn col(name: &str, dtype: Dtype, unit: Option<String>, desc: &str) -> Column {
    Column::new(name, dtype).unit(unit).description(desc)
}

/// The face-pixel columns (x,y,z,i,j,k,cell[,distance]).
fn face_pixel_columns(meta: &Metadata, distance: bool) -> Vec<Column> {
    let l = Some(meta.unit_length());
    let mut c = vec![
        col("x", Dtype::F64, l.clone(), "lattice point x"),
        col("y", Dtype::F64, l.clone(), "lattice point y"),
        col("z", Dtype::F64, l.clone(), "lattice point z"),
        col("i", Dtype::I64, None, "lattice index along x"),
        col("j", Dtype::I64, None, "lattice index along y"),
        col("k", Dtype::I64, None, "lattice index along z"),
        col(
            "cell",
            Dtype::I64,
            None,
            "label: seed id of the nearest seed",
        ),
    ];
    if distance {
        c.push(col(
            "distance",
            Dtype::F64,
            l,
            "distance of the point to the nearest exact face of its cell",
        ));
    }
    c
}

fn encode_face_pixel(
    e: &mut RowEncoder,
    fp: &vorocosm::lattice::cut::FacePixel,
    d: Option<f64>,
    ids: Option<&[i64]>,
) {
    e.f64(fp.pos[0])
        .f64(fp.pos[1])
        .f64(fp.pos[2])
        .i64(fp.index[0] as i64)
        .i64(fp.index[1] as i64)
        .i64(fp.index[2] as i64)
        .i64(seed_id(ids, fp.label));
    if let Some(d) = d {
        e.f64(d);
    }
    e.end_row();
}

/// Runs the sub-command.
pub fn run(a: LatticeArgs) -> anyhow::Result<()> {
    let pixels = parse_pixels(&a.pixels)?;
    let n_modes = [
        !a.plane.is_empty() || a.triples.is_some(),
        !a.sphere.is_empty(),
        a.slice.is_some(),
        a.thick.is_some(),
    ]
    .iter()
    .filter(|&&x| x)
    .count();
    if n_modes > 1 {
        bail!("give one of --plane/--triples, --sphere, --slice or --thick");
    }
    let planes_mode = !a.plane.is_empty() || a.triples.is_some();
    if pixels.len() > 1 && !(planes_mode && a.compare) {
        bail!("several --pixels values need planes (--plane or --triples) and --compare");
    }
    if a.galaxies > 0 && a.slice.is_none() {
        bail!("--galaxies applies to --slice");
    }
    if a.faces_out.is_some() && (planes_mode || !a.sphere.is_empty() || a.thick.is_some()) {
        bail!("--faces-out applies to the 3D mode (no cut) and to --slice");
    }
    // Outputs: files and folders distinct from each other and from the inputs.
    output::check_run_outputs(
        &[
            ("--faces-out", a.faces_out.as_deref()),
            ("--out-dir", a.out_dir.as_deref()),
        ],
        a.summary,
        a.sd.seeds.as_deref(),
        "--summary, --out-dir DIR or --faces-out FILE",
    )?;
    if let Some(p) = &a.faces_out {
        TableFormat::resolve(p, super::output::table_format(p, a.format))?;
    }
    if planes_mode {
        // The planes, their exact sections in flight (as `section`) and one label per pixel
        // of each plane's lattice section, refused before the random triples are drawn.
        let n_planes = 3 * a.triples.unwrap_or(0) as u128 + a.plane.len() as u128;
        let mut need = super::section::section_need(&a.sd, n_planes)?;
        let px: u128 = pixels.iter().map(|&p| p as u128 * p as u128).sum();
        need.add(
            n_planes * px * 8,
            format!("{n_planes} planes of pixel sections"),
        );
        common::check_memory(&need)?;
    } else {
        common::check_memory(&a.sd.memory_need()?)?;
    }
    // The global --max-memory (else the detected available memory) bounds every lattice array.
    let limit = super::limits::memory_limit(super::global().max_memory)
        .map(|l| l.bytes)
        .unwrap_or_else(memory::default_limit);
    let pool = common::pool()?;
    let staged = a.out_dir.as_deref().map(StagedDir::new).transpose()?;
    let table_name = format!("cells.{}", a.format.unwrap_or(TableFormat::Csv).extension());
    let cells_path = staged.as_ref().map(|d| d.path().join(&table_name));
    let text = pool.install(|| -> anyhow::Result<String> {
        let t_start = Instant::now();
        let progress = super::progress::Progress::start();
        let (t, ids, id_column) = a.sd.tessellation_with_ids(&progress)?;
        let ids = ids.as_deref();
        let mut meta = common::metadata(&a.sd, &t)
            .with("pixels", pixels[pixels.len() - 1])
            .with("pixel_grid", format!("{:?}", a.pixel_grid).to_lowercase())
            .with("plane_seed", a.plane_seed);
        if let Some(c) = &id_column {
            meta = meta.with("id_column", c.as_str());
        }
        let bounds = analysis_box(&t);
        let specs: Vec<LatticeSpec> = pixels
            .iter()
            .map(|&p| LatticeSpec::new(bounds, p, a.pixel_grid))
            .collect::<Result<_, _>>()?;
        let spec = specs[specs.len() - 1];
        let seconds_tess = t_start.elapsed().as_secs_f64();
        let labeller = Labeller::from_tessellation(&t)?;
        let dom = t.domain();
        let mut summary = serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            "command": std::env::args().collect::<Vec<_>>().join(" "),
            "seeds": t.len(),
            "rng_seed": a.sd.seed,
            "domain": { "lo": dom.bounds.lo, "hi": dom.bounds.hi, "periodic": dom.periodic },
            "analysis_box": { "lo": bounds.lo, "hi": bounds.hi },
            "amplify": dom.amplify().map(|x| x.factor),
            "amplify_of": dom.amplify().map(|x| x.of.name()),
            "pixels": spec.pixels,
            "pixel_grid": a.pixel_grid,
            "delta": spec.delta,
            "neighbourhood": a.neighbourhood.count(),
            "threads": rayon::current_num_threads(),
            "memory_limit_bytes": limit,
            "length_unit": meta.length_unit,
        });
        let cells_path = cells_path.as_deref();
        let l2 = Some(meta.unit_area());
        let mut faces_file: Option<TableWriter> = None;
        if planes_mode {
            let planes: Vec<Plane> = if let Some(k) = a.triples {
                random_triples(k, &bounds, a.plane_seed)?
            } else {
                let mut v = Vec::new();
                for NumList(x) in &a.plane {
                    if x.len() != 4 {
                        bail!("--plane needs 4 numbers nx,ny,nz,d, got {}", x.len());
                    }
                    v.push(Plane::new([x[0], x[1], x[2]], x[3])?);
                }
                v
            };
            check_planes(&t, &planes)?;
            // Memory: one plane's rectangle at the largest lattice (≤ 3 pixels² for an oblique
            // plane through a cube), 8 bytes a pixel.
            let pmax = *pixels.iter().max().unwrap_or(&2) as u64;
            memory::check(
                "a plane cut",
                3 * pmax * pmax * 8 + labeller.heap_bytes() as u64,
                limit,
            )?;
            summary["planes"] = planes.len().into();
            summary["plane_seed"] = a.plane_seed.into();
            if a.compare {
                let ex = exact_sections(&t, &planes)?;
                let mut runs = Vec::new();
                let mut conv = Vec::new();
                let mut last = None;
                for sp in &specs {
                    let lc = lattice_cuts(&labeller, sp, &planes)?;
                    let c = compare_cuts(&t, sp, &ex, &lc)?;
                    conv.push((
                        sp.pixels as f64,
                        c.errors.rms_rel,
                        c.errors.mean_abs_over_mean,
                        c.errors.median_abs_rel,
                    ));
                    runs.push(serde_json::to_value(&c)?);
                    last = Some(c);
                }
                let c = last.context("no lattice run")?;
                if specs.len() > 1 {
                    let rms: Vec<(f64, f64)> = conv.iter().map(|x| (x.0, x.1)).collect();
                    let typ: Vec<(f64, f64)> = conv.iter().map(|x| (x.0, x.2)).collect();
                    let med: Vec<(f64, f64)> = conv.iter().map(|x| (x.0, x.3)).collect();
                    summary["convergence"] = serde_json::json!({
                        "runs": runs,
                        "order_mean_abs_over_mean": fit_power(&typ).map(|f| -f.0),
                        "order_median_abs_rel": fit_power(&med).map(|f| -f.0),
                        "order_rms_rel": fit_power(&rms).map(|f| -f.0),
                    });
                }
                summary["compare"] = serde_json::to_value(&c)?;
                let cols = [
                    col("plane", Dtype::U32, None, "plane index"),
                    col("cell", Dtype::I64, None, "seed id"),
                    col("exact_area", Dtype::F64, l2.clone(), "exact section area"),
                    col(
                        "lattice_area",
                        Dtype::F64,
                        l2.clone(),
                        "pixel-counted section area",
                    ),
                    col(
                        "pixels",
                        Dtype::U32,
                        None,
                        "pixels of the cell on the plane",
                    ),
                    col("components", Dtype::U32, None, "connected pixel components"),
                    col("rel_error", Dtype::F64, None, "(lattice - exact) / exact"),
                ];
                let mut tab = CellsTable::create(cells_path, a.format, &cols, &meta)?;
                for p in &c.pairs {
                    tab.row(|e| {
                        e.u32(p.cut as u32)
                            .i64(seed_id(ids, p.cell))
                            .f64(p.exact)
                            .f64(p.lattice)
                            .u32(p.pixels)
                            .u32(p.components)
                            .f64((p.lattice - p.exact) / p.exact)
                            .end_row();
                    })?;
                }
                tab.finish()?;
            } else {
                let lc = lattice_cuts(&labeller, &spec, &planes)?;
                let unit = vorocosm::lattice::compare::area_unit(&t);
                let areas: Vec<f64> = lc
                    .planes
                    .iter()
                    .flatten()
                    .filter(|c| !c.boundary)
                    .map(|c| c.area * unit)
                    .collect();
                summary["lattice"] = serde_json::json!({
                    "sample": SampleStats::of(&areas)?,
                    "seconds": lc.seconds,
                    "memory_bytes": lc.memory_bytes,
                    "pixels_labelled": lc.pixels_labelled,
                });
                let cols = [
                    col("plane", Dtype::U32, None, "plane index"),
                    col("cell", Dtype::I64, None, "seed id"),
                    col(
                        "pixels",
                        Dtype::U32,
                        None,
                        "pixels of the cell on the plane",
                    ),
                    col("area", Dtype::F64, l2.clone(), "pixel-counted section area"),
                    col("components", Dtype::U32, None, "connected pixel components"),
                    col(
                        "boundary",
                        Dtype::U32,
                        None,
                        "1: the section touches the box boundary",
                    ),
                ];
                let mut tab = CellsTable::create(cells_path, a.format, &cols, &meta)?;
                for (ip, cells) in lc.planes.iter().enumerate() {
                    for c in cells {
                        tab.row(|e| {
                            e.u32(ip as u32)
                                .i64(seed_id(ids, c.cell))
                                .u32(c.pixels)
                                .f64(c.area)
                                .u32(c.components)
                                .u32(u32::from(c.boundary))
                                .end_row();
                        })?;
                    }
                }
                tab.finish()?;
            }
        } else if !a.sphere.is_empty() {
            let mut spheres = Vec::new();
            for NumList(v) in &a.sphere {
                if v.len() != 4 {
                    bail!("--sphere needs 4 numbers cx,cy,cz,R, got {}", v.len());
                }
                spheres.push(Sphere::new([v[0], v[1], v[2]], v[3])?);
            }
            check_spheres(&t, &spheres)?;
            let pts: f64 = spheres
                .iter()
                .map(|s| 4.0 * std::f64::consts::PI * s.r * s.r / spec.min_delta().powi(2))
                .fold(0.0, f64::max);
            memory::check("a sphere cut", (pts * 1.2) as u64 * 12, limit)?;
            let c = compare_spheres(&t, &labeller, &spec, &spheres)?;
            summary["spheres"] = spheres.len().into();
            summary["compare"] = serde_json::to_value(&c)?;
            let sr = Some("sr".to_string());
            let cols = [
                col("sphere", Dtype::U32, None, "sphere index"),
                col("cell", Dtype::I64, None, "seed id"),
                col(
                    "exact_solid_angle",
                    Dtype::F64,
                    sr.clone(),
                    "exact solid angle",
                ),
                col(
                    "lattice_solid_angle",
                    Dtype::F64,
                    sr,
                    "pixel-counted solid angle",
                ),
                col("rel_error", Dtype::F64, None, "(lattice - exact) / exact"),
            ];
            let mut tab = CellsTable::create(cells_path, a.format, &cols, &meta)?;
            for p in &c.pairs {
                tab.row(|e| {
                    e.u32(p.cut as u32)
                        .i64(seed_id(ids, p.cell))
                        .f64(p.exact)
                        .f64(p.lattice)
                        .f64((p.lattice - p.exact) / p.exact)
                        .end_row();
                })?;
            }
            tab.finish()?;
        } else if let Some(NumList(v)) = &a.slice {
            if !(3..=4).contains(&v.len()) {
                bail!(
                    "--slice needs ra,length,alpha[,rmax] in degrees, got {} numbers",
                    v.len()
                );
            }
            let c = bounds.center();
            let s = bounds.size();
            let rmax = v.get(3).copied().unwrap_or(0.5 * s[0].min(s[1]).min(s[2]));
            if !(v[1] > 0.0 && v[1] <= 180.0 && v[2] > 0.0 && v[2] < 180.0 && rmax > 0.0) {
                bail!("--slice needs 0 < length ≤ 180, 0 < alpha < 180 and rmax > 0");
            }
            let sl = Slice::equatorial(c, v[0], v[1], v[2], (0.0, rmax))?;
            let ib = vorocosm::lattice::cut::slice_index_box(&spec, &sl)?;
            memory::check(
                "the slice scan",
                VolumeScan::memory_bytes(&ib) + ib.len() as u64 / 2 * 40,
                limit,
            )?;
            let (rep, gal) = slice_galaxies(
                &t,
                &labeller,
                &spec,
                &sl,
                a.neighbourhood,
                a.galaxies,
                a.plane_seed,
            )?;
            if (rep.galaxies as u64) < a.galaxies as u64 {
                bail!(
                    "--galaxies {} asks for more galaxies than the slice has face pixels ({}): \
                     ask for at most {} or use more --pixels",
                    a.galaxies,
                    rep.face_pixels,
                    rep.face_pixels
                );
            }
            summary["slice"] = serde_json::to_value(&rep)?;
            if let Some(p) = &a.faces_out {
                let mut f = TableWriter::create(
                    p,
                    super::output::table_format(p, a.format),
                    &face_pixel_columns(&meta, true),
                    &meta,
                )?;
                for (g, d) in &gal {
                    encode_face_pixel(f.row()?, g, Some(*d), ids);
                }
                faces_file = Some(f);
            }
        } else if let Some(sigma) = a.thick {
            let need = thick_grid_bytes(&spec) + VolumeScan::memory_bytes(&IndexBox::all(&spec));
            memory::check("the thick-face grid", need, limit)?;
            let rep = thick_faces(
                &t,
                &labeller,
                &spec,
                &ThickParams {
                    sigma,
                    neighbourhood: a.neighbourhood,
                },
                limit,
            )?;
            summary["thick"] = serde_json::to_value(&rep)?;
            if let Some(m) = &rep.mid_cut {
                let cols = [
                    col("k", Dtype::I64, None, "lattice index along z of the cut"),
                    col("i", Dtype::I64, None, "lattice index along x"),
                    col("j", Dtype::I64, None, "lattice index along y"),
                    col(
                        "p_paper",
                        Dtype::F64,
                        None,
                        "P(i,j,k), distance to the nearest face pixel",
                    ),
                    col(
                        "p_exact",
                        Dtype::F64,
                        None,
                        "P(i,j,k), distance to the nearest exact face",
                    ),
                ];
                let mut tab = CellsTable::create(cells_path, a.format, &cols, &meta)?;
                for i in 0..m.nx {
                    for j in 0..m.ny {
                        let k = i * m.ny + j;
                        tab.row(|e| {
                            e.i64(m.z as i64)
                                .i64(i as i64)
                                .i64(j as i64)
                                .f64(f64::from(m.paper[k]))
                                .f64(f64::from(m.exact[k]))
                                .end_row();
                        })?;
                    }
                }
                tab.finish()?;
            }
        } else {
            let need = VolumeScan::memory_bytes(&IndexBox::all(&spec))
                + t.len() as u64 * (9 + if a.compare { 700 } else { 0 });
            memory::check("the 3D scan", need, limit)?;
            let mut f = a
                .faces_out
                .as_ref()
                .map(|p| {
                    TableWriter::create(
                        p,
                        super::output::table_format(p, a.format),
                        &face_pixel_columns(&meta, a.compare),
                        &meta,
                    )
                })
                .transpose()?;
            let mut sink = |fp: &vorocosm::lattice::cut::FacePixel, d: Option<f64>| {
                if let Some(f) = f.as_mut() {
                    encode_face_pixel(f.row()?, fp, d, ids);
                }
                Ok(())
            };
            let rep = scan_volume(
                &t,
                &labeller,
                &spec,
                a.neighbourhood,
                a.compare,
                Some(&mut sink),
            )?;
            summary["volume"] = serde_json::to_value(&rep)?;
            faces_file = f;
        }
        summary["seconds_tessellation_setup"] = seconds_tess.into();
        summary["seconds_total"] = t_start.elapsed().as_secs_f64().into();
        summary["meta"] = meta.to_json();
        let text = serde_json::to_string_pretty(&summary)?;
        // Outputs only once everything succeeded: the face table, then the folder.
        if let Some(mut f) = faces_file {
            f.complete()?;
            if let Some(d) = &staged {
                let mut j =
                    vorocosm::io::output::AtomicFile::create(d.path().join("summary.json"))?;
                writeln!(j, "{text}").map_err(|e| j.io_error(e))?;
                j.commit()?;
            }
            f.finish()?;
        } else if let Some(d) = &staged {
            let mut j = vorocosm::io::output::AtomicFile::create(d.path().join("summary.json"))?;
            writeln!(j, "{text}").map_err(|e| j.io_error(e))?;
            j.commit()?;
        }
        progress.finish();
        Ok(text)
    })?;
    if let Some(d) = staged {
        d.commit()?;
    }
    if a.summary {
        output::print_text(&text)?;
    }
    Ok(())
}
