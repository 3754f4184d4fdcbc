//! Helpers shared by the sub-commands: error lines, number parsing, the seed and domain options
//! and the run metadata of every `--summary`.

use super::limits::{self, MemoryNeed};
use super::progress::{self, Progress};
use anyhow::{bail, Context};
use std::io::Write;
use std::path::PathBuf;
use vorocosm::cells::{Domain, Tessellation};
use vorocosm::geom::Aabb;
use vorocosm::seeds::{Lattice, SeedSet};

/// Longest error line printed (characters): long inputs echoed by a message are cut.
pub const MAX_ERROR_LINE: usize = 300;

/// Prints `error: msg` as one line of at most [`MAX_ERROR_LINE`] characters (a closed stderr
/// is ignored: there is nowhere left to report to).
pub fn print_error_line(msg: &str) {
    let one: String = msg
        .chars()
        .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
        .collect();
    let mut line = format!("error: {one}");
    if line.chars().count() > MAX_ERROR_LINE {
        line = line.chars().take(MAX_ERROR_LINE - 1).collect::<String>() + "…";
    }
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Prints an error and its causes on one line of stderr.
pub fn report_error(e: &anyhow::Error) {
    let mut msg = format!("{e}");
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg.push_str(": ");
            msg.push_str(&c);
        }
    }
    print_error_line(&msg);
}

/// Parses a number, accepting fractions like `7/3`.
pub fn parse_number(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let bad = || format!("'{}' is not a number", limits::clip(s));
    let v = if let Some((a, b)) = t.split_once('/') {
        let a: f64 = a.trim().parse().map_err(|_| bad())?;
        let b: f64 = b.trim().parse().map_err(|_| bad())?;
        if b == 0.0 {
            return Err(format!("'{}': division by zero", limits::clip(s)));
        }
        a / b
    } else {
        t.parse().map_err(|_| bad())?
    };
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("'{}' is not a finite number", limits::clip(s)))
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

/// Builds the rayon pool of the run (global `--threads`, capped with a warning).
///
/// # Errors
/// The pool cannot be created.
pub fn pool() -> anyhow::Result<rayon::ThreadPool> {
    let (t, warning) = limits::threads(super::global().threads);
    if let Some(w) = warning {
        progress::warn(&w);
    }
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = t {
        b = b.num_threads(t);
    }
    b.build().context("creating the thread pool")
}

/// Checks a run's memory need against the limit of this run (`--max-memory` or the detected
/// available memory).
///
/// # Errors
/// The need exceeds the limit.
pub fn check_memory(need: &MemoryNeed) -> anyhow::Result<()> {
    let lim = limits::memory_limit(super::global().max_memory);
    need.check(lim.as_ref())
}

/// The seed and domain options shared by `cells`, `section`, `mesh` and `stereology`.
#[derive(clap::Args, Debug, Clone)]
pub struct SeedDomainArgs {
    /// Seeds from a table: CSV with a header naming columns x,y,z (other columns ignored), or
    /// ECSV / FITS (see --columns and --sky); needs --side or --box (except with --sky).
    #[arg(long, value_name = "FILE.csv", group = "seedsrc")]
    pub seeds: Option<PathBuf>,
    /// N uniform (Poisson) seeds in the domain (1e5 accepted).
    #[arg(long, value_name = "N", group = "seedsrc", value_parser = limits::count::<2>, allow_hyphen_values = true)]
    pub poisson: Option<usize>,
    /// A lattice: sc, bcc or fcc (with --per-side K).
    #[arg(long, value_name = "sc|bcc|fcc", group = "seedsrc")]
    pub lattice: Option<Lattice>,
    /// Lattice cells per side K (spacing h = L/K; K³, 2K³ or 4K³ seeds).
    #[arg(long, value_name = "K", value_parser = limits::count::<1>, allow_hyphen_values = true)]
    pub per_side: Option<usize>,
    /// The cube [0, L]³, in --length-unit [default: 1 when neither --side nor --box is given].
    #[arg(long, value_name = "L", conflicts_with = "bbox", allow_hyphen_values = true, value_parser = parse_number)]
    pub side: Option<f64>,
    /// The box x0,y0,z0,x1,y1,z1, in --length-unit.
    #[arg(
        long = "box",
        id = "bbox",
        value_name = "x0,y0,z0,x1,y1,z1",
        allow_hyphen_values = true
    )]
    pub bbox: Option<NumList>,
    /// Fully periodic box (default: walls).
    #[arg(long)]
    pub periodic: bool,
    /// The paper's guard: seeds fill the box enlarged by F about the same centre (see
    /// --amplify-of), cells are reported for seeds in the given box only [default: none].
    #[arg(long, value_name = "F", allow_hyphen_values = true, value_parser = parse_number)]
    pub amplify: Option<f64>,
    /// What --amplify multiplies: `volume` (the paper's "volume pixels³ × amplify": sides ×
    /// F^(1/3)) or `side` (sides × F, volume × F³).
    #[arg(long, value_name = "volume|side", default_value = "volume")]
    pub amplify_of: vorocosm::cells::AmplifyOf,
    /// RNG seed of the Poisson generator.
    #[arg(long, value_name = "S", default_value_t = vorocosm::config::DEFAULT_RNG_SEED, value_parser = limits::rng_seed, allow_hyphen_values = true)]
    pub seed: u64,
    /// Name of the length unit of coordinates, recorded in every output (e.g. Mpc/h).
    #[arg(long, value_name = "UNIT", default_value = "unit")]
    pub length_unit: String,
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
    ///
    /// # Errors
    /// A malformed or empty box.
    pub fn analysis_box(&self) -> anyhow::Result<Aabb> {
        if let Some(NumList(b)) = &self.bbox {
            if b.len() != 6 {
                bail!("--box needs 6 numbers x0,y0,z0,x1,y1,z1, got {}", b.len());
            }
            let bx = Aabb::new([b[0], b[1], b[2]], [b[3], b[4], b[5]]);
            for k in 0..3 {
                if bx.hi[k] <= bx.lo[k] {
                    bail!(
                        "--box has zero or negative extent on axis {k}: {:?} .. {:?}",
                        bx.lo[k],
                        bx.hi[k]
                    );
                }
            }
            return Ok(bx);
        }
        let l = self.side.unwrap_or(1.0);
        if l <= 0.0 {
            bail!("--side must be positive, got {l:?}");
        }
        Ok(Aabb::new([0.0; 3], [l; 3]))
    }

    /// The flag that named the domain (for messages).
    fn domain_flag(&self) -> &'static str {
        if self.bbox.is_some() {
            "--box"
        } else if self.side.is_some() {
            "--side"
        } else {
            "the default --side 1"
        }
    }

    /// The number of seeds the run will hold (for a file: an estimate from its size, at least
    /// one seed per 24 bytes), checked against the 32-bit id limit.
    ///
    /// # Errors
    /// More seeds than ids, or no seed source.
    pub fn seed_count(&self) -> anyhow::Result<u64> {
        let n: u128 = if let Some(p) = &self.seeds {
            let len = std::fs::metadata(p)
                .with_context(|| format!("reading seeds from {}", p.display()))?
                .len();
            (len / 24).max(2) as u128
        } else if let Some(n) = self.poisson {
            n as u128
        } else if let Some(kind) = self.lattice {
            let k = self.per_side.context("--lattice needs --per-side K")? as u128;
            k.pow(3) * kind.offsets().len() as u128
        } else {
            bail!(
                "no seeds: give --seeds FILE.csv, --poisson N or --lattice sc|bcc|fcc --per-side K"
            );
        };
        if n > limits::MAX_SEEDS as u128 && self.seeds.is_none() {
            let what = if self.poisson.is_some() {
                format!("--poisson {n}")
            } else {
                format!(
                    "--lattice --per-side {} gives {n} seeds",
                    self.per_side.unwrap_or(0)
                )
            };
            bail!(
                "{what}: at most {} seeds (seed ids are 32-bit)",
                limits::MAX_SEEDS
            );
        }
        Ok(n as u64)
    }

    /// The memory of the tessellation, for [`check_memory`].
    ///
    /// # Errors
    /// As [`SeedDomainArgs::seed_count`].
    pub fn memory_need(&self) -> anyhow::Result<MemoryNeed> {
        let n = self.seed_count()?;
        let mut m = MemoryNeed::default();
        m.add(
            n as u128 * limits::BYTES_PER_SEED as u128,
            format!("{n} seeds at ~{} B each", limits::BYTES_PER_SEED),
        );
        Ok(m)
    }

    /// Reads or generates the seeds and builds the tessellation (progress: its phases).
    ///
    /// # Errors
    /// Bad options or bad seeds, one line each.
    pub fn tessellation(&self, progress: &Progress) -> anyhow::Result<Tessellation> {
        // Named columns, sky coordinates, ECSV and FITS go through the catalogs' table reader.
        let table_pts = match &self.seeds {
            Some(p) if self.columns.is_some() || self.sky.is_some() || !is_plain_csv(p) => {
                progress.phase(&format!("reading {}", p.display()), None);
                Some(
                    self.read_table_points(p)
                        .with_context(|| format!("reading seeds from {}", p.display()))?,
                )
            }
            _ => None,
        };
        let auto_box = self.sky.is_some() && self.side.is_none() && self.bbox.is_none();
        if self.seeds.is_some() && self.side.is_none() && self.bbox.is_none() && !auto_box {
            bail!("--seeds needs the domain: give --side L or --box x0,y0,z0,x1,y1,z1");
        }
        if self.per_side.is_some() && self.lattice.is_none() {
            bail!("--per-side only applies to --lattice");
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
        base.validate()
            .with_context(|| format!("the box of {}", self.domain_flag()))?;
        let domain = match self.amplify {
            Some(f) => {
                if self.periodic {
                    bail!("--amplify is a guard for boxes with walls; a periodic box needs none");
                }
                let d = base.with_amplify(vorocosm::cells::Amplify {
                    factor: f,
                    of: self.amplify_of,
                })?;
                d.validate().with_context(|| {
                    format!("the box of {} amplified by {f:?}", self.domain_flag())
                })?;
                d
            }
            None => base,
        };
        if let Some(kind) = self.lattice {
            // Generated lattices are tessellated in exact lattice units (see cells::frame); a
            // guarded domain's inner box is mapped into that frame by `Tessellation::lattice`.
            let k = self.per_side.context("--lattice needs --per-side K")?;
            progress.phase("generating the lattice", None);
            return Ok(Tessellation::lattice(kind, k, domain)?);
        }
        let generated = self.seeds.is_none();
        let seeds = if let Some(pts) = table_pts {
            SeedSet::new(pts)
        } else if let Some(p) = &self.seeds {
            progress.phase(&format!("reading {}", p.display()), None);
            vorocosm::io::csv::read_seeds(p)
                .with_context(|| format!("reading seeds from {}", p.display()))?
        } else if let Some(n) = self.poisson {
            progress.phase("generating seeds", None);
            SeedSet::poisson(n, &domain.bounds, self.seed)?
        } else {
            bail!(
                "no seeds: give --seeds FILE.csv, --poisson N or --lattice sc|bcc|fcc --per-side K"
            );
        };
        progress.phase("building the neighbour grid", None);
        // A guarded domain carries its inner box: the tessellation reports those cells only.
        match Tessellation::new(seeds, domain) {
            Err(vorocosm::Error::CoordinateRange { value, .. }) if generated => bail!(
                "{}: the box is too small (or too large) for exact predicates: a generated seed has the coordinate {value:e}, and coordinates must be 0 or within [1e-40, 1e50]; choose a length unit in which the box is larger",
                self.domain_flag()
            ),
            r => Ok(r?),
        }
    }
}

/// The metadata of every `--summary` (and of the table and mesh headers): the io layer's
/// [`Metadata`](vorocosm::io::table::Metadata) — version, command line, RNG seed, domain bounds,
/// periodicity, amplify, length unit — with the analysis box and the seed source.
pub fn metadata(sd: &SeedDomainArgs, t: &Tessellation) -> vorocosm::io::table::Metadata {
    let mut m = vorocosm::io::table::Metadata::new()
        .domain(t.domain())
        .amplify(sd.amplify)
        .length_unit(sd.length_unit.as_str());
    if let Some(a) = t.domain().amplify() {
        m = m.with("amplify_of", a.of.name());
    }
    if sd.poisson.is_some() {
        m = m.rng_seed(sd.seed);
    }
    let inner = t.inner().copied().unwrap_or(t.domain().bounds);
    m.with("analysis_lo", inner.lo)
        .with("analysis_hi", inner.hi)
        .with(
            "seed_source",
            if let Some(p) = &sd.seeds {
                format!("file {}", p.display())
            } else if let Some(n) = sd.poisson {
                format!("poisson {n}")
            } else {
                format!(
                    "lattice {:?} per side {}",
                    sd.lattice,
                    sd.per_side.unwrap_or(0)
                )
            },
        )
}

/// The `meta` of a summary without a tessellation (version and command line).
pub fn run_meta() -> serde_json::Value {
    vorocosm::io::table::Metadata::new().to_json()
}
