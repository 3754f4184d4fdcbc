//! `vorocosm lattice`: the paper's pixel-lattice method on the same seeds as the exact engine,
//! and (with `--compare`) its error against the exact cells.

use super::common::{NumList, SeedDomainArgs};
use anyhow::{bail, Context};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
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
  # the paper's 2dFGRS-like slice (75 x 3 degrees, observer at the box centre), 5000 galaxies:
  vorocosm lattice --poisson 20000 --amplify 1.2 --pixels 400 --slice 0,75,3 --galaxies 5000 --summary
  # thick faces P(i,j,k), sigma = 0.01 box units, the paper's way and exactly:
  vorocosm lattice --poisson 12 --amplify 1.2 --pixels 60 --thick 0.01 --summary

Units: lengths in the box's units; areas in those units squared (the summary's distribution
block uses lambda^(-2/3), lambda = seeds / domain volume). Memory is checked before any lattice
array is allocated (--memory-limit, default 80% of the available memory).";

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
    #[arg(long, value_name = "K", conflicts_with = "plane")]
    pub triples: Option<usize>,
    /// RNG seed of the random triples and of the galaxy choice.
    #[arg(long, value_name = "S", default_value_t = vorocosm::config::DEFAULT_RNG_SEED)]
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
    /// Galaxies drawn at random from the slice's face pixels.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub galaxies: usize,
    /// Thick faces: the probability grid P(i,j,k) with Gaussian σ (box units), the paper's way
    /// (distance to the nearest face pixel) and exactly (to the nearest exact face).
    #[arg(long, value_name = "SIGMA", allow_hyphen_values = true, value_parser = super::common::parse_number)]
    pub thick: Option<f64>,
    /// Compare with the exact engine on the same seeds and cuts.
    #[arg(long)]
    pub compare: bool,
    /// Face pixels (3D mode, or the chosen galaxies of a slice): x,y,z,i,j,k,cell[,distance].
    #[arg(long, value_name = "FILE.csv")]
    pub faces_out: Option<PathBuf>,
    /// Directory for per-cell tables (cells.csv) and summary.json.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Print the JSON summary on stdout (also the default when no file output is asked for).
    #[arg(long)]
    pub summary: bool,
    /// Memory limit in GB (default: 80% of the available memory).
    #[arg(long, value_name = "GB", allow_hyphen_values = true, value_parser = super::common::parse_number)]
    pub memory_limit: Option<f64>,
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

/// An output file that appears complete or not at all (`io::output::AtomicFile`).
struct OutFile(vorocosm::io::output::AtomicFile);

impl OutFile {
    fn create(path: &Path) -> anyhow::Result<OutFile> {
        Ok(OutFile(vorocosm::io::output::AtomicFile::create(path)?))
    }
    fn w(&mut self) -> &mut vorocosm::io::output::AtomicFile {
        &mut self.0
    }
    fn commit(self) -> anyhow::Result<()> {
        Ok(self.0.commit()?)
    }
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
    let limit = match a.memory_limit {
        Some(g) if g > 0.0 => (g * 1e9) as u64,
        Some(g) => bail!("--memory-limit must be positive, got {g}"),
        None => memory::default_limit(),
    };
    let pool = super::common::pool()?;
    pool.install(|| -> anyhow::Result<()> {
        let t_start = Instant::now();
        let progress = super::progress::Progress::start();
        let t = a.sd.tessellation(&progress)?;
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
        });
        let mut cells_rows: Option<(String, Vec<String>)> = None;
        let mut faces_file: Option<OutFile> = None;
        if planes_mode {
            let planes: Vec<Plane> = if let Some(k) = a.triples {
                if k == 0 {
                    bail!("--triples K needs K >= 1, got 0");
                }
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
                let mut rows = Vec::with_capacity(c.pairs.len());
                for p in &c.pairs {
                    rows.push(format!(
                        "{},{},{:.10e},{:.10e},{},{},{:.6e}",
                        p.cut,
                        p.cell,
                        p.exact,
                        p.lattice,
                        p.pixels,
                        p.components,
                        (p.lattice - p.exact) / p.exact
                    ));
                }
                cells_rows = Some((
                    "plane,cell,exact_area,lattice_area,pixels,components,rel_error".into(),
                    rows,
                ));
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
                let mut rows = Vec::new();
                for (ip, cells) in lc.planes.iter().enumerate() {
                    for c in cells {
                        rows.push(format!(
                            "{},{},{},{:.10e},{},{}",
                            ip, c.cell, c.pixels, c.area, c.components, c.boundary as u8
                        ));
                    }
                }
                cells_rows = Some(("plane,cell,pixels,area,components,boundary".into(), rows));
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
            let rows = c
                .pairs
                .iter()
                .map(|p| {
                    format!(
                        "{},{},{:.10e},{:.10e},{:.6e}",
                        p.cut,
                        p.cell,
                        p.exact,
                        p.lattice,
                        (p.lattice - p.exact) / p.exact
                    )
                })
                .collect();
            cells_rows = Some((
                "sphere,cell,exact_solid_angle,lattice_solid_angle,rel_error".into(),
                rows,
            ));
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
            summary["slice"] = serde_json::to_value(&rep)?;
            if let Some(p) = &a.faces_out {
                let mut f = OutFile::create(p)?;
                writeln!(f.w(), "x,y,z,i,j,k,cell,distance")?;
                for (g, d) in &gal {
                    writeln!(
                        f.w(),
                        "{},{},{},{},{},{},{},{:.6e}",
                        g.pos[0],
                        g.pos[1],
                        g.pos[2],
                        g.index[0],
                        g.index[1],
                        g.index[2],
                        g.label,
                        d
                    )?;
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
                let mut rows = Vec::with_capacity(m.paper.len());
                for i in 0..m.nx {
                    for j in 0..m.ny {
                        let k = i * m.ny + j;
                        rows.push(format!(
                            "{},{i},{j},{:.6e},{:.6e}",
                            m.z, m.paper[k], m.exact[k]
                        ));
                    }
                }
                cells_rows = Some(("k,i,j,p_paper,p_exact".into(), rows));
            }
        } else {
            let need = VolumeScan::memory_bytes(&IndexBox::all(&spec))
                + t.len() as u64 * (9 + if a.compare { 700 } else { 0 });
            memory::check("the 3D scan", need, limit)?;
            let mut f = a
                .faces_out
                .as_ref()
                .map(|p| OutFile::create(p))
                .transpose()?;
            if let Some(f) = f.as_mut() {
                writeln!(
                    f.w(),
                    "x,y,z,i,j,k,cell{}",
                    if a.compare { ",distance" } else { "" }
                )?;
            }
            let mut sink = |fp: &vorocosm::lattice::cut::FacePixel, d: Option<f64>| {
                if let Some(f) = f.as_mut() {
                    let r = match d {
                        Some(d) => writeln!(
                            f.w(),
                            "{},{},{},{},{},{},{},{:.6e}",
                            fp.pos[0],
                            fp.pos[1],
                            fp.pos[2],
                            fp.index[0],
                            fp.index[1],
                            fp.index[2],
                            fp.label,
                            d
                        ),
                        None => writeln!(
                            f.w(),
                            "{},{},{},{},{},{},{}",
                            fp.pos[0],
                            fp.pos[1],
                            fp.pos[2],
                            fp.index[0],
                            fp.index[1],
                            fp.index[2],
                            fp.label
                        ),
                    };
                    r.map_err(|e| vorocosm::Error::Io {
                        path: a.faces_out.clone().unwrap_or_default(),
                        source: e,
                    })?;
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
        let text = serde_json::to_string_pretty(&summary)?;
        // Outputs only once everything succeeded.
        if let Some(dir) = &a.out_dir {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            if let Some((hdr, rows)) = &cells_rows {
                let mut f = OutFile::create(&dir.join("cells.csv"))?;
                writeln!(f.w(), "{hdr}")?;
                for r in rows {
                    writeln!(f.w(), "{r}")?;
                }
                f.commit()?;
            }
            let mut f = OutFile::create(&dir.join("summary.json"))?;
            writeln!(f.w(), "{text}")?;
            f.commit()?;
        }
        if let Some(f) = faces_file {
            f.commit()?;
        }
        if a.summary || (a.out_dir.is_none() && a.faces_out.is_none()) {
            println!("{text}");
        }
        Ok(())
    })
}
