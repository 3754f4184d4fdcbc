//! `vorocosm section`: exact sections of the tessellation by planes or spheres.

use super::common::{NumList, SeedDomainArgs};
use anyhow::{bail, Context};
use std::io::Write;
use std::path::PathBuf;
use vorocosm::cells::Order;
use vorocosm::sections::plane::{random_triples, visit_sections_flat, Plane, SummaryAcc};
use vorocosm::sections::sphere::{visit_sphere_sections, Sphere};

/// Exact plane or sphere sections of the Voronoi cells.
#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["plane", "triples", "sphere"])))]
pub struct SectionArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// A plane n·x = d (repeatable).
    #[arg(long, value_name = "nx,ny,nz,d", allow_hyphen_values = true)]
    pub plane: Vec<NumList>,
    /// The paper's protocol: K triples of mutually perpendicular planes, random orientations,
    /// through random points of the box.
    #[arg(long, value_name = "K")]
    pub triples: Option<usize>,
    /// RNG seed of the random triples.
    #[arg(long, value_name = "S", default_value_t = vorocosm::config::DEFAULT_RNG_SEED)]
    pub plane_seed: u64,
    /// A sphere (repeatable).
    #[arg(long, value_name = "cx,cy,cz,R", allow_hyphen_values = true)]
    pub sphere: Vec<NumList>,
    /// Sections table: plane,cell,area,perimeter,vertices,boundary (planes) or
    /// sphere,cell,solid_angle,area,arcs (spheres).
    #[arg(long, value_name = "sections.csv")]
    pub out: Option<PathBuf>,
    /// Polygon vertices: plane,cell,k,x,y,z.
    #[arg(long, value_name = "polygons.csv")]
    pub polygons: Option<PathBuf>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub summary: bool,
}

fn create(p: &PathBuf) -> anyhow::Result<std::io::BufWriter<std::fs::File>> {
    let f = std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?;
    Ok(std::io::BufWriter::new(f))
}

/// Runs the sub-command.
pub fn run(a: SectionArgs) -> anyhow::Result<()> {
    let pool = a.sd.pool()?;
    pool.install(|| -> anyhow::Result<()> {
        let t = a.sd.tessellation()?;
        let start = std::time::Instant::now();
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
            let mut w = a.out.as_ref().map(create).transpose()?;
            if let Some(w) = w.as_mut() {
                writeln!(w, "sphere,cell,solid_angle,area,arcs")?;
            }
            let mut omega = vec![0.0; spheres.len()];
            let mut regions = 0usize;
            let mut io_err: Option<std::io::Error> = None;
            visit_sphere_sections(&t, &spheres, Order::Id, |regs| {
                for r in regs {
                    omega[r.sphere] += r.solid_angle;
                    regions += 1;
                    if let Some(w) = w.as_mut() {
                        if let Err(e) = writeln!(
                            w,
                            "{},{},{},{},{}",
                            r.sphere,
                            r.cell,
                            r.solid_angle,
                            r.area,
                            r.n_arcs()
                        ) {
                            io_err.get_or_insert(e);
                        }
                    }
                }
                Ok(())
            })?;
            if let Some(e) = io_err {
                return Err(e).context("writing the sections table");
            }
            if let Some(mut w) = w {
                w.flush().context("writing the sections table")?;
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
                });
                println!("{}", serde_json::to_string_pretty(&j)?);
            }
            return Ok(());
        }
        let planes: Vec<Plane> = if let Some(k) = a.triples {
            if k == 0 {
                bail!("--triples K needs K >= 1, got 0");
            }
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
        let mut w = a.out.as_ref().map(create).transpose()?;
        let mut pw = a.polygons.as_ref().map(create).transpose()?;
        if let Some(w) = w.as_mut() {
            writeln!(w, "plane,cell,area,perimeter,vertices,boundary")?;
        }
        if let Some(w) = pw.as_mut() {
            writeln!(w, "plane,cell,k,x,y,z")?;
        }
        let mut acc = SummaryAcc::default();
        let mut io_err: Option<std::io::Error> = None;
        let order = if w.is_none() && pw.is_none() {
            Order::Spatial
        } else {
            Order::Id
        };
        visit_sections_flat(&t, &planes, order, |cs| {
            for (p, verts, _) in cs.iter() {
                acc.add_meta(p);
                let r = (|| -> std::io::Result<()> {
                    if let Some(w) = w.as_mut() {
                        writeln!(
                            w,
                            "{},{},{},{},{},{}",
                            p.plane,
                            p.cell,
                            p.area,
                            p.perimeter,
                            p.n_sides,
                            u8::from(p.boundary)
                        )?;
                    }
                    if let Some(w) = pw.as_mut() {
                        for (k, v) in verts.iter().enumerate() {
                            writeln!(w, "{},{},{},{},{},{}", p.plane, p.cell, k, v[0], v[1], v[2])?;
                        }
                    }
                    Ok(())
                })();
                if let Err(e) = r {
                    io_err.get_or_insert(e);
                }
            }
            Ok(())
        })?;
        if let Some(e) = io_err {
            return Err(e).context("writing the tables");
        }
        if let Some(mut w) = w {
            w.flush().context("writing the sections table")?;
        }
        if let Some(mut w) = pw {
            w.flush().context("writing the polygons table")?;
        }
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
            });
            println!("{}", serde_json::to_string_pretty(&j)?);
        }
        Ok(())
    })
}
