//! Helpers shared by the sub-commands.

/// Prints an error and its causes on one line of stderr.
pub fn report_error(e: &anyhow::Error) {
    let mut msg = format!("error: {e}");
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg.push_str(": ");
            msg.push_str(&c);
        }
    }
    eprintln!("{}", msg.replace('\n', " "));
}

/// Parses a number, accepting fractions like `7/3`.
pub fn parse_number(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let v = if let Some((a, b)) = t.split_once('/') {
        let a: f64 = a
            .trim()
            .parse()
            .map_err(|_| format!("'{s}' is not a number"))?;
        let b: f64 = b
            .trim()
            .parse()
            .map_err(|_| format!("'{s}' is not a number"))?;
        if b == 0.0 {
            return Err(format!("'{s}': division by zero"));
        }
        a / b
    } else {
        t.parse().map_err(|_| format!("'{s}' is not a number"))?
    };
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("'{s}' is not a finite number"))
    }
}

/// A comma-separated list of numbers as one command-line value (fractions accepted).
#[derive(Clone, Debug, PartialEq)]
pub struct NumList(pub Vec<f64>);

impl std::str::FromStr for NumList {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        parse_list(s).map(NumList)
    }
}

/// Parses a comma-separated list of numbers (fractions accepted).
pub fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .filter(|t| !t.trim().is_empty())
        .map(parse_number)
        .collect()
}

use anyhow::{bail, Context};
use std::path::PathBuf;
use vorocosm::cells::{Domain, Tessellation};
use vorocosm::geom::Aabb;
use vorocosm::seeds::{Lattice, SeedSet};

/// The seed and domain options shared by `cells`, `section`, `mesh` and `stereology`.
#[derive(clap::Args, Debug, Clone)]
pub struct SeedDomainArgs {
    /// Seeds from a table: CSV with a header naming columns x,y,z (other columns ignored), or
    /// ECSV / FITS (see --columns and --sky).
    #[arg(long, value_name = "FILE.csv", group = "seedsrc")]
    pub seeds: Option<PathBuf>,
    /// N uniform (Poisson) seeds in the domain.
    #[arg(long, value_name = "N", group = "seedsrc")]
    pub poisson: Option<usize>,
    /// A lattice: sc, bcc or fcc (with --per-side K).
    #[arg(long, value_name = "sc|bcc|fcc", group = "seedsrc")]
    pub lattice: Option<Lattice>,
    /// Lattice cells per side K (spacing h = L/K).
    #[arg(long, value_name = "K")]
    pub per_side: Option<usize>,
    /// Cube [0, L]^3.
    #[arg(long, value_name = "L", conflicts_with = "bbox", allow_hyphen_values = true, value_parser = parse_number)]
    pub side: Option<f64>,
    /// Box x0,y0,z0,x1,y1,z1.
    #[arg(
        long = "box",
        id = "bbox",
        value_name = "x0,y0,z0,x1,y1,z1",
        allow_hyphen_values = true
    )]
    pub bbox: Option<NumList>,
    /// Fully periodic box.
    #[arg(long)]
    pub periodic: bool,
    /// The paper's guard: seeds fill the box enlarged by F (sides × F, same centre), cells are
    /// reported for seeds in the given box only.
    #[arg(long, value_name = "F", allow_hyphen_values = true, value_parser = parse_number)]
    pub amplify: Option<f64>,
    /// RNG seed of the Poisson generator.
    #[arg(long, value_name = "S", default_value_t = vorocosm::config::DEFAULT_RNG_SEED)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
    /// Names of the x,y,z columns of --seeds (CSV, ECSV or FITS).
    #[arg(long, value_name = "X,Y,Z", conflicts_with = "sky")]
    pub columns: Option<String>,
    /// Seeds given as sky coordinates: the ra,dec,redshift columns of --seeds (degrees,
    /// degrees, z), converted to comoving Cartesian (observer at the origin) with --cosmology.
    /// Without --side/--box the domain is the points' bounding box (with the origin), padded 5 %.
    #[arg(long, value_name = "RA,DEC,Z")]
    pub sky: Option<String>,
    /// Distance-redshift relation for --sky (and catalogs): euclid[:h=H] (z = H0 D/c) or
    /// flat:h=H,om=OM (flat LCDM); lengths in Mpc for H0 = 100 h (h = 1: Mpc/h).
    #[arg(long, value_name = "euclid|flat:h=..,om=..", default_value = "euclid")]
    pub cosmology: String,
}

fn is_plain_csv(p: &std::path::Path) -> bool {
    !matches!(
        p.extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref(),
        Some("fits" | "fit" | "fts" | "ecsv")
    )
}

impl SeedDomainArgs {
    /// The cosmology of --cosmology.
    pub fn sky_cosmology(&self) -> anyhow::Result<vorocosm::catalogs::SkyCosmology> {
        Ok(vorocosm::catalogs::SkyCosmology::parse(&self.cosmology)?)
    }

    /// Points of --seeds read as a table (--columns / --sky; CSV, ECSV or FITS).
    pub fn read_table_points(&self, p: &std::path::Path) -> anyhow::Result<Vec<[f64; 3]>> {
        use vorocosm::catalogs::real::{read_points, PointColumns};
        let three = |s: &str, what: &str| -> anyhow::Result<[String; 3]> {
            let v: Vec<String> = s.split(',').map(|t| t.trim().to_string()).collect();
            if v.len() != 3 || v.iter().any(|t| t.is_empty()) {
                bail!("{what} needs three column names a,b,c, got '{s}'");
            }
            Ok([v[0].clone(), v[1].clone(), v[2].clone()])
        };
        let cols = match (&self.sky, &self.columns) {
            (Some(s), _) => PointColumns::Sky(three(s, "--sky")?),
            (None, Some(c)) => PointColumns::Cartesian(three(c, "--columns")?),
            (None, None) => PointColumns::Cartesian(["x".into(), "y".into(), "z".into()]),
        };
        Ok(read_points(p, &cols, &self.sky_cosmology()?)?)
    }

    /// The analysis box.
    pub fn analysis_box(&self) -> anyhow::Result<Aabb> {
        if let Some(NumList(b)) = &self.bbox {
            if b.len() != 6 {
                bail!("--box needs 6 numbers x0,y0,z0,x1,y1,z1, got {}", b.len());
            }
            let bx = Aabb::new([b[0], b[1], b[2]], [b[3], b[4], b[5]]);
            for k in 0..3 {
                if bx.hi[k] <= bx.lo[k] {
                    bail!(
                        "--box has zero or negative extent on axis {k}: {} .. {}",
                        bx.lo[k],
                        bx.hi[k]
                    );
                }
            }
            return Ok(bx);
        }
        let l = self.side.unwrap_or(1.0);
        if l <= 0.0 {
            bail!("--side must be positive, got {l}");
        }
        Ok(Aabb::new([0.0; 3], [l; 3]))
    }

    /// Builds a rayon pool honouring --threads.
    pub fn pool(&self) -> anyhow::Result<rayon::ThreadPool> {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = self.threads {
            if t == 0 {
                bail!("--threads must be at least 1");
            }
            b = b.num_threads(t);
        }
        b.build().context("creating the thread pool")
    }

    /// Reads or generates the seeds and builds the tessellation.
    pub fn tessellation(&self) -> anyhow::Result<Tessellation> {
        // Named columns, sky coordinates, ECSV and FITS go through the catalogs' table reader.
        let table_pts = match &self.seeds {
            Some(p) if self.columns.is_some() || self.sky.is_some() || !is_plain_csv(p) => Some(
                self.read_table_points(p)
                    .with_context(|| format!("reading seeds from {}", p.display()))?,
            ),
            _ => None,
        };
        let auto_box = self.sky.is_some() && self.side.is_none() && self.bbox.is_none();
        if self.seeds.is_some() && self.side.is_none() && self.bbox.is_none() && !auto_box {
            bail!("--seeds needs the domain: give --side L or --box x0,y0,z0,x1,y1,z1");
        }
        let inner = match (&table_pts, auto_box) {
            (Some(pts), true) => vorocosm::catalogs::real::padded_bounds(pts),
            _ => self.analysis_box()?,
        };
        let base = if self.periodic {
            Domain::periodic(inner.lo, inner.hi)
        } else {
            Domain::walls(inner.lo, inner.hi)
        };
        base.validate()?;
        let domain = match self.amplify {
            Some(f) => {
                if self.periodic {
                    bail!("--amplify is a guard for boxes with walls; a periodic box needs none");
                }
                base.amplified(f)?
            }
            None => base,
        };
        if let Some(kind) = self.lattice {
            // Generated lattices are tessellated in exact lattice units (see cells::frame).
            let k = self.per_side.context("--lattice needs --per-side K")?;
            let mut t = Tessellation::lattice(kind, k, domain)?.with_progress(true);
            if self.amplify.is_some() {
                t = t.with_inner(inner)?;
            }
            return Ok(t);
        }
        let seeds = if let Some(pts) = table_pts {
            SeedSet::new(pts)
        } else if let Some(p) = &self.seeds {
            vorocosm::io::csv::read_seeds(p)
                .with_context(|| format!("reading seeds from {}", p.display()))?
        } else if let Some(n) = self.poisson {
            if n < 2 {
                bail!("--poisson needs at least 2 seeds, got {n}");
            }
            SeedSet::poisson(n, &domain.bounds, self.seed)?
        } else {
            bail!(
                "no seeds: give --seeds FILE.csv, --poisson N or --lattice sc|bcc|fcc --per-side K"
            );
        };
        if self.per_side.is_some() && self.lattice.is_none() {
            bail!("--per-side only applies to --lattice");
        }
        let mut t = Tessellation::new(seeds, domain)?.with_progress(true);
        if self.amplify.is_some() {
            t = t.with_inner(inner)?;
        }
        Ok(t)
    }
}
