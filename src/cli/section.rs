//! `vorocosm section`: exact sections of the tessellation by planes or spheres.

use super::cells::{reported_cells, require_cells};
use super::common::{self, NumList, SeedDomainArgs};
use super::limits::{self, MemoryNeed};
use super::output;
use super::progress::Progress;
use anyhow::{bail, Context};
use std::path::PathBuf;
use vorocosm::cells::Order;
use vorocosm::io::section_table::{
    encode_plane_section, encode_polygon, encode_sphere_section, plane_section_columns,
    polygon_columns, sphere_section_columns,
};
use vorocosm::io::table::{TableFormat, TableWriter};
use vorocosm::sections::plane::{
    random_triples, visit_section_numbers, visit_sections_flat, Plane, SummaryAcc,
};
use vorocosm::sections::sphere::{visit_sphere_sections, Sphere};

const EXAMPLES: &str = "\
Examples:
  vorocosm section --poisson 1e5 --side 10 --triples 5 --out sections.csv --summary
  vorocosm section --seeds seeds.csv --side 1 --plane 0,0,1,0.5 --polygons polygons.csv
  vorocosm section --poisson 1e4 --periodic --sphere 0.5,0.5,0.5,0.3 --summary
  vorocosm section --seeds gals.ecsv --id-column objid --side 100 --triples 3 --out sections.fits

Tables: CSV, ECSV (units and the run's metadata) or FITS, by extension or --format; cell ids are
the input's (--id-column, a column named id, voro++'s first column), else seed rows.

Units: areas L², perimeters L, solid angles sr (L = --length-unit). A plane is n·x = d.";

/// Cells between two advances of the progress bar (one `inc` per cell was ~100 instructions:
/// 1 % of a one-plane run, whose cells mostly cost only the visit's filter).
const TICK_CELLS: u64 = 1024;

/// Counts the visited cells and advances the bar every [`TICK_CELLS`] of them.
struct Ticker<'a> {
    progress: &'a Progress,
    n: u64,
}

impl<'a> Ticker<'a> {
    fn new(progress: &'a Progress) -> Ticker<'a> {
        Ticker { progress, n: 0 }
    }

    #[inline]
    fn tick(&mut self) {
        self.n += 1;
        if self.n == TICK_CELLS {
            self.flush();
        }
    }

    /// Advances the bar by the cells counted since the last advance.
    fn flush(&mut self) {
        if self.n > 0 {
            self.progress.inc(self.n);
            self.n = 0;
        }
    }
}

/// Exact plane or sphere sections of the Voronoi cells.
#[derive(clap::Args, Debug)]
#[command(after_help = EXAMPLES)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["plane", "triples", "sphere"])))]
pub struct SectionArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// A plane n·x = d (repeatable).
    #[arg(long, value_name = "nx,ny,nz,d", allow_hyphen_values = true)]
    pub plane: Vec<NumList>,
    /// The paper's protocol: K triples of mutually perpendicular planes, random orientations,
    /// through random points of the box.
    #[arg(long, value_name = "K", value_parser = limits::count::<1>, allow_hyphen_values = true)]
    pub triples: Option<usize>,
    /// RNG seed of the random triples.
    #[arg(long, value_name = "S", default_value_t = vorocosm::config::DEFAULT_RNG_SEED, value_parser = limits::rng_seed, allow_hyphen_values = true)]
    pub plane_seed: u64,
    /// A sphere (repeatable).
    #[arg(long, value_name = "cx,cy,cz,R", allow_hyphen_values = true)]
    pub sphere: Vec<NumList>,
    /// Sections table: plane,cell,area,perimeter,vertices,boundary (planes) or
    /// sphere,cell,solid_angle,area,arcs (spheres): .csv, .ecsv or .fits; `-` for stdout.
    #[arg(long, value_name = "sections.csv")]
    pub out: Option<PathBuf>,
    /// Polygon vertices: plane,cell,k,x,y,z: .csv, .ecsv or .fits; `-` for stdout.
    #[arg(long, value_name = "polygons.csv")]
    pub polygons: Option<PathBuf>,
    /// Table format of --out and --polygons: csv, ecsv or fits [default: from the extension].
    #[arg(long, value_name = "csv|ecsv|fits")]
    pub format: Option<TableFormat>,
    /// Print a JSON summary (statistics and run metadata) on stdout.
    #[arg(long)]
    pub summary: bool,
}

/// Memory of one chunk of sectioned cells: polygons per plane bounded by 2.06 n^{2/3} (the
/// largest cross-section of a box, √2 L², over the mean section area 0.687 λ^{-2/3}) at
/// ~220 B per polygon (record and vertices), and 32 B per plane.
pub(crate) fn section_need(sd: &SeedDomainArgs, planes: u128) -> anyhow::Result<MemoryNeed> {
    let mut m = sd.memory_need()?;
    let n = sd.seed_count()? as f64;
    let chunk = (vorocosm::config::STREAM_CHUNK as f64 / n).min(1.0);
    let polys = planes as f64 * 2.06 * n.powf(2.0 / 3.0) * chunk;
    m.add(planes * 32, format!("{planes} planes"));
    m.add(
        (polys * 220.0) as u128,
        format!("~{polys:.0} polygons in flight ({planes} planes)"),
    );
    Ok(m)
}

/// Runs the sub-command.
pub fn run(a: SectionArgs) -> anyhow::Result<()> {
    output::check_run_outputs(
        &[
            ("--out", a.out.as_deref()),
            ("--polygons", a.polygons.as_deref()),
        ],
        a.summary,
        a.sd.seeds.as_deref(),
        "--out FILE, --polygons FILE or --summary",
    )?;
    let n_planes = match a.triples {
        Some(k) => 3 * k as u128,
        None => (a.plane.len() + a.sphere.len()) as u128,
    };
    common::check_memory(&section_need(&a.sd, n_planes)?)?;
    let pool = common::pool()?;
    let progress = Progress::start();
    let unit = a.sd.length_unit.clone();
    pool.install(|| -> anyhow::Result<()> {
        let (t, ids, id_column) = a.sd.tessellation_with_ids(&progress)?;
        let ids = ids.as_deref();
        let n_cells = reported_cells(&t);
        require_cells(&t, n_cells)?;
        let start = std::time::Instant::now();
        let mut tmeta = common::metadata(&a.sd, &t);
        if let Some(c) = &id_column {
            tmeta = tmeta.with("id_column", c.as_str());
        }
        let meta = tmeta.to_json();
        if !a.sphere.is_empty() {
            if a.polygons.is_some() {
                bail!("--polygons applies to plane sections only");
            }
            let mut spheres = Vec::new();
            for NumList(v) in &a.sphere {
                if v.len() != 4 {
                    bail!("--sphere needs 4 numbers cx,cy,cz,R, got {}", v.len());
                }
                spheres.push(Sphere::new([v[0], v[1], v[2]], v[3])?);
            }
            let mut w = a
                .out
                .as_deref()
                .map(|p| TableWriter::create(p, super::output::table_format(p, a.format), &sphere_section_columns(&tmeta), &tmeta))
                .transpose()?;
            progress.phase("sphere sections", Some(n_cells));
            let mut omega = vec![0.0; spheres.len()];
            let mut regions = 0usize;
            let mut tick = Ticker::new(&progress);
            visit_sphere_sections(&t, &spheres, Order::Id, |regs| {
                tick.tick();
                for r in regs {
                    omega[r.sphere] += r.solid_angle;
                    regions += 1;
                    if let Some(w) = w.as_mut() {
                        encode_sphere_section(w.row()?, &r, ids);
                    }
                }
                Ok(())
            })?;
            tick.flush();
            if let Some(w) = w {
                w.finish().context("the sections table")?;
            }
            if a.summary {
                let j = serde_json::json!({
                    "spheres": spheres.len(),
                    "regions": regions,
                    "total_solid_angle": omega.iter().sum::<f64>(),
                    "solid_angle_per_sphere": omega,
                    "seeds": t.len(),
                    "seconds": start.elapsed().as_secs_f64(),
                    "version": env!("CARGO_PKG_VERSION"),
                    "units": {"solid_angle": "sr", "area": format!("{unit}^2")},
                    "meta": meta,
                });
                progress.finish();
                output::print_json(&j)?;
            }
            return Ok(());
        }
        let planes: Vec<Plane> = if let Some(k) = a.triples {
            random_triples(
                k,
                &vorocosm::sections::plane::analysis_box(&t),
                a.plane_seed,
            )?
        } else {
            let mut v = Vec::new();
            for NumList(p) in &a.plane {
                if p.len() != 4 {
                    bail!("--plane needs 4 numbers nx,ny,nz,d, got {}", p.len());
                }
                v.push(Plane::new([p[0], p[1], p[2]], p[3])?);
            }
            v
        };
        let mut w = a
            .out
            .as_deref()
            .map(|p| TableWriter::create(p, super::output::table_format(p, a.format), &plane_section_columns(&tmeta), &tmeta))
            .transpose()?;
        let mut pw = a
            .polygons
            .as_deref()
            .map(|p| TableWriter::create(p, super::output::table_format(p, a.format), &polygon_columns(&tmeta), &tmeta))
            .transpose()?;
        let mut acc = SummaryAcc::default();
        let order = if w.is_none() && pw.is_none() {
            Order::Spatial
        } else {
            Order::Id
        };
        progress.phase(&format!("sections by {} planes", planes.len()), Some(n_cells));
        let mut tick = Ticker::new(&progress);
        if let Some(pw) = pw.as_mut() {
            visit_sections_flat(&t, &planes, order, |cs| {
                tick.tick();
                for (p, verts, _) in cs.iter() {
                    acc.add_meta(p);
                    if let Some(w) = w.as_mut() {
                        encode_plane_section(w.row()?, p, ids);
                    }
                    encode_polygon(pw.row()?, p, verts, ids);
                }
                Ok(())
            })?;
        } else {
            // No vertex table: the records carry the polygons' numbers only.
            visit_section_numbers(&t, &planes, order, |metas| {
                tick.tick();
                for p in metas {
                    acc.add_meta(p);
                    if let Some(w) = w.as_mut() {
                        encode_plane_section(w.row()?, p, ids);
                    }
                }
                Ok(())
            })?;
        }
        tick.flush();
        progress.phase("writing the tables", None);
        output::finish_tables(w.into_iter().chain(pw).collect())?;
        if a.summary {
            let s = acc.summary();
            let j = serde_json::json!({
                "planes": planes.len(),
                "polygons": s.polygons,
                "total_area": s.total_area,
                "mean_vertices": s.mean_vertices,
                "mean_area": s.mean_area,
                "var_area_normalized": s.var_area_normalized,
                "polygons_all": s.polygons_all,
                "total_area_all": s.total_area_all,
                "mean_vertices_all": s.mean_vertices_all,
                "seeds": t.len(),
                "periodic": t.domain().periodic,
                "amplify": a.sd.amplify,
                "amplify_of": a.sd.amplify.map(|_| a.sd.amplify_of.name()),
                "plane_seed": a.plane_seed,
                "seconds": start.elapsed().as_secs_f64(),
                "version": env!("CARGO_PKG_VERSION"),
                "units": {"total_area": format!("{unit}^2"), "mean_area": format!("{unit}^2"), "total_area_all": format!("{unit}^2")},
                "meta": meta,
            });
            progress.finish();
            output::print_json(&j)?;
        }
        Ok(())
    })
}
