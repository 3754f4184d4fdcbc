//! `vorocosm corr`: two-point correlation functions of catalogues (exact pair counts).

use super::common::{parse_number, NumList};
use anyhow::{bail, Context};
use std::path::{Path, PathBuf};
use vorocosm::clustering::catalogue::{xi_of_catalogue, Catalogue, Randoms, XiRequest};
use vorocosm::clustering::randoms::{distance_euclid_mpc_h, Sky};
use vorocosm::clustering::{Bins, Boundary, Estimator, Points, XiResult};

/// Two-point correlation function ξ(r) with exact pair counts.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  vorocosm corr --data box.csv --periodic --side 100 --rmin 0.5 --rmax 20 --nbins 12 --log --out xi.csv
  vorocosm corr --data sdss.fits --sky ra,dec,z --weights weight --random-factor 3 \\
      --rmin 1 --rmax 50 --nbins 15 --log --jackknife 25 --fit 1,20 --out xi.csv --figure xi.png --summary")]
pub struct CorrArgs {
    /// Data catalogue: CSV (header row naming the columns) or FITS binary table.
    #[arg(long, value_name = "FILE")]
    pub data: PathBuf,
    /// Second catalogue for a cross-correlation (D1D2/RR − 1).
    #[arg(long, value_name = "FILE")]
    pub data2: Option<PathBuf>,
    /// Random catalogue (same columns as the data).
    #[arg(long, value_name = "FILE", conflicts_with = "random_factor")]
    pub randoms: Option<PathBuf>,
    /// Generate K × N randoms: uniform in the box, or (with --sky) directions and redshifts
    /// shuffled from the data.
    #[arg(long, value_name = "K", value_parser = parse_number)]
    pub random_factor: Option<f64>,
    /// Smallest separation (length unit of the catalogue).
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    pub rmin: Option<f64>,
    /// Largest separation.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    pub rmax: Option<f64>,
    /// Number of bins.
    #[arg(long)]
    pub nbins: Option<usize>,
    /// Logarithmic bins (default: linear).
    #[arg(long)]
    pub log: bool,
    /// Corrfunc-style bins file (`rlow rhigh` per line) instead of --rmin/--rmax/--nbins.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["rmin", "rmax", "nbins", "log"])]
    pub bins: Option<PathBuf>,
    /// Estimator: natural (DD/RR − 1) or ls (Landy–Szalay). Default: ls with randoms, natural
    /// with the analytic RR of a periodic box.
    #[arg(long, value_name = "natural|ls")]
    pub estimator: Option<Estimator>,
    /// Periodic box (minimum image); needs --side or --box.
    #[arg(long)]
    pub periodic: bool,
    /// Cube [0, L]^3 (the periodic box, or the box of uniform randoms).
    #[arg(long, value_name = "L", value_parser = parse_number, conflicts_with = "bbox")]
    pub side: Option<f64>,
    /// Box x0,y0,z0,x1,y1,z1.
    #[arg(
        long = "box",
        id = "bbox",
        value_name = "x0,y0,z0,x1,y1,z1",
        allow_hyphen_values = true
    )]
    pub bbox: Option<NumList>,
    /// Coordinate columns (Cartesian), default x,y,z.
    #[arg(long, value_name = "X,Y,Z", conflicts_with = "sky")]
    pub columns: Option<String>,
    /// Sky columns ra,dec,redshift (degrees, degrees, z): distances D = c z / H0 in Mpc/h
    /// (the paper's Euclidean relation, H0 = 100 h km/s/Mpc).
    #[arg(long, value_name = "RA,DEC,Z")]
    pub sky: Option<String>,
    /// Weight column (pair weight = product).
    #[arg(long, value_name = "COL")]
    pub weights: Option<String>,
    /// Jackknife regions: box sub-volumes, or equal-count sky regions with --sky.
    #[arg(long, value_name = "K")]
    pub jackknife: Option<usize>,
    /// Power-law fit log ξ = a + b log r over RMIN,RMAX → r_G, γ.
    #[arg(long, value_name = "RMIN,RMAX")]
    pub fit: Option<NumList>,
    /// Output table (CSV): rmin,rmax,ravg,npairs,weightavg,xi,sigma_xi,DD,DR,RR.
    #[arg(long, value_name = "xi.csv")]
    pub out: Option<PathBuf>,
    /// Log–log figure: FILE.png and FILE.svg beside it (`--plot` is an old alias).
    #[arg(long = "figure", alias = "plot", value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub summary: bool,
    /// Only count DD (D1D2 with --data2) and write Corrfunc's DD columns
    /// (rmin,rmax,ravg,npairs,weightavg); no randoms or estimator needed.
    #[arg(long, conflicts_with_all = ["randoms", "random_factor", "estimator", "fit", "jackknife"])]
    pub counts_only: bool,
    /// Do not accumulate the mean separation (ravg = 0, as Corrfunc's output_ravg=False).
    #[arg(long)]
    pub no_ravg: bool,
    /// RNG seed of generated randoms.
    #[arg(long, value_name = "S", default_value_t = vorocosm::config::DEFAULT_RNG_SEED)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
}

/// A catalogue as read: points, and its sky coordinates when read with --sky.
type Read = Catalogue;

/// Reads named numeric columns of a CSV, ECSV or FITS table (the io layer's reader).
fn read_columns(path: &Path, names: &[&str]) -> anyhow::Result<Vec<Vec<f64>>> {
    let t = vorocosm::io::table::read_table(path, &vorocosm::io::table::ReadOptions::default())?;
    names
        .iter()
        .map(|n| t.f64_column(n).map_err(anyhow::Error::from))
        .collect()
}

fn split3(s: &str, what: &str) -> anyhow::Result<[String; 3]> {
    let v: Vec<String> = s.split(',').map(|t| t.trim().to_string()).collect();
    if v.len() != 3 || v.iter().any(|t| t.is_empty()) {
        bail!("--{what} needs three column names separated by commas, got '{s}'");
    }
    Ok([v[0].clone(), v[1].clone(), v[2].clone()])
}

fn read_catalog(path: &Path, a: &CorrArgs) -> anyhow::Result<Read> {
    let mut names: Vec<String> = match (&a.sky, &a.columns) {
        (Some(s), _) => split3(s, "sky")?.to_vec(),
        (None, Some(c)) => split3(c, "columns")?.to_vec(),
        (None, None) => vec!["x".into(), "y".into(), "z".into()],
    };
    if let Some(w) = &a.weights {
        names.push(w.clone());
    }
    let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let cols = read_columns(path, &refs).with_context(|| format!("reading {}", path.display()))?;
    if cols[0].is_empty() {
        bail!("{}: the catalogue is empty", path.display());
    }
    for (k, c) in cols.iter().enumerate() {
        if let Some((i, v)) = c.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            bail!("{}: row {i}: column '{}' is {v}", path.display(), names[k]);
        }
    }
    let w = a.weights.as_ref().map(|_| cols[3].clone());
    if let (Some(w), Some(name)) = (&w, &a.weights) {
        if let Some((i, v)) = w.iter().enumerate().find(|(_, v)| **v < 0.0) {
            bail!(
                "{}: row {i}: weight column '{name}' is negative ({v})",
                path.display()
            );
        }
    }
    if a.sky.is_some() {
        let sky = Sky {
            ra: cols[0].clone(),
            dec: cols[1].clone(),
            dist: cols[2].iter().map(|&z| distance_euclid_mpc_h(z)).collect(),
        };
        if let Some((i, d)) = sky.dec.iter().enumerate().find(|(_, d)| d.abs() > 90.0) {
            bail!(
                "{}: row {i}: declination {d} is outside [-90, 90]",
                path.display()
            );
        }
        let points = sky.to_points(w)?;
        Ok(Read {
            points,
            sky: Some(sky),
        })
    } else {
        let points = Points::new(cols[0].clone(), cols[1].clone(), cols[2].clone(), w)?;
        Ok(Read { points, sky: None })
    }
}

fn the_box(a: &CorrArgs) -> anyhow::Result<Option<([f64; 3], [f64; 3])>> {
    if let Some(NumList(b)) = &a.bbox {
        if b.len() != 6 {
            bail!("--box needs 6 numbers x0,y0,z0,x1,y1,z1, got {}", b.len());
        }
        for k in 0..3 {
            if b[k + 3] <= b[k] || b[k + 3].is_nan() || b[k].is_nan() {
                bail!("--box has zero or negative extent on axis {k}");
            }
        }
        return Ok(Some(([b[0], b[1], b[2]], [b[3], b[4], b[5]])));
    }
    if let Some(l) = a.side {
        if l <= 0.0 || l.is_nan() {
            bail!("--side must be positive, got {l}");
        }
        return Ok(Some(([0.0; 3], [l; 3])));
    }
    Ok(None)
}

fn bins_of(a: &CorrArgs) -> anyhow::Result<Bins> {
    if let Some(p) = &a.bins {
        return Ok(Bins::read_file(p)?);
    }
    let (Some(lo), Some(hi), Some(n)) = (a.rmin, a.rmax, a.nbins) else {
        bail!("give --rmin R --rmax R --nbins N [--log], or --bins FILE");
    };
    Ok(if a.log {
        Bins::log(lo, hi, n)?
    } else {
        Bins::linear(lo, hi, n)?
    })
}

/// Writes `bytes` to `path` atomically (no partial file is left if writing fails), or to
/// standard output for `-` (flushed, so a full or closed stdout is an error).
fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    use std::io::Write;
    let mut o = vorocosm::io::output::Output::create(path)?;
    o.write_all(bytes).map_err(|e| o.io_error(e))?;
    o.commit()?;
    Ok(())
}

fn table(res: &XiResult, header: &str, (s1, s2): (f64, f64)) -> String {
    let norm = s1 * s1 - s2;
    let b = &res.dd.bins;
    let mut s = String::new();
    s.push_str(header);
    s.push_str("rmin,rmax,ravg,npairs,weightavg,xi,sigma_xi,DD,DR,RR\n");
    for i in 0..b.nbins() {
        let dr = res
            .dr
            .as_ref()
            .map_or(String::new(), |d| format!("{}", d.weighted_count(i)));
        let rr = res
            .rr
            .as_ref()
            .map_or(format!("{}", res.xi.rr[i] * norm), |d| {
                format!("{}", d.weighted_count(i))
            });
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            b.lo(i),
            b.hi(i),
            res.dd.ravg(i),
            res.dd.npairs[i],
            res.dd.weightavg(i),
            res.xi.xi[i],
            res.xi.sigma[i],
            res.dd.weighted_count(i),
            dr,
            rr
        ));
    }
    s
}

/// Runs the sub-command.
pub fn run(a: CorrArgs) -> anyhow::Result<()> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        if t == 0 {
            bail!("--threads must be at least 1");
        }
        b = b.num_threads(t);
    }
    let pool = b.build().context("creating the thread pool")?;
    let threads = pool.current_num_threads();
    pool.install(|| run_in_pool(&a, threads))
}

/// Bytes per catalogue point while counting: coordinates, weight and region label, the
/// grid's sorted copy and the labelled copy a jackknife makes, with growth slack.
const CORR_BYTES_PER_POINT: u128 = 160;

/// Refuses, before anything is generated or counted, a run whose points (data, second data,
/// randoms) and jackknife pair matrices (K² × bins per pair count, DD, DR, RR and the
/// leave-one-out sums) would not fit in the memory limit.
fn check_corr_memory(
    n_points: u128,
    n_randoms: u128,
    k: usize,
    nbins: usize,
) -> anyhow::Result<()> {
    let mut need = super::limits::MemoryNeed::default();
    need.add(
        n_points * CORR_BYTES_PER_POINT,
        format!("{n_points} catalogue points"),
    );
    need.add(
        n_randoms * CORR_BYTES_PER_POINT,
        format!("{n_randoms} randoms"),
    );
    if k > 1 {
        let kk = k as u128;
        need.add(
            4 * kk * kk * nbins as u128 * 8,
            format!("the {k}² × {nbins} jackknife pair matrices"),
        );
    }
    super::common::check_memory(&need)
}

fn run_in_pool(a: &CorrArgs, threads: usize) -> anyhow::Result<()> {
    if let Some(n) = a.nbins {
        super::limits::at_most("--nbins", n, super::limits::MAX_BINS, "histogram bins")?;
    }
    let bins = bins_of(a)?;
    super::limits::at_most(
        "bins",
        bins.nbins(),
        super::limits::MAX_BINS,
        "histogram bins",
    )?;
    let bx = the_box(a)?;
    if a.periodic && bx.is_none() {
        bail!("--periodic needs the box: --side L or --box x0,y0,z0,x1,y1,z1");
    }
    if a.periodic && a.sky.is_some() {
        bail!("--periodic does not apply to sky catalogues");
    }
    let boundary = match (a.periodic, bx) {
        (true, Some((lo, hi))) => Boundary::Periodic { lo, hi },
        _ => Boundary::Open,
    };
    if let Boundary::Periodic { lo, hi } = boundary {
        for k in 0..3 {
            if bins.rmax() > 0.5 * (hi[k] - lo[k]) {
                bail!(
                    "--rmax {} exceeds half the period {} (the minimum image is ambiguous beyond L/2)",
                    bins.rmax(),
                    hi[k] - lo[k]
                );
            }
        }
    }
    let data = read_catalog(&a.data, a)?;
    let data2 = a.data2.as_ref().map(|p| read_catalog(p, a)).transpose()?;
    if a.counts_only {
        return counts_only(
            a,
            &bins,
            &boundary,
            &data.points,
            data2.as_ref().map(|d| &d.points),
            threads,
        );
    }
    let k = a.jackknife.unwrap_or(1);
    let n_data = (data.points.len() + data2.as_ref().map_or(0, |d| d.points.len())) as u128;
    let n_generated = match (&a.randoms, a.random_factor) {
        (None, Some(f)) if f.is_finite() && f > 0.0 => {
            ((data.points.len() as f64) * f).round().max(1.0) as u128
        }
        _ => 0,
    };
    check_corr_memory(n_data, n_generated, k, bins.nbins())?;
    let randoms = match (&a.randoms, a.random_factor) {
        (Some(p), _) => Randoms::Given(read_catalog(p, a)?),
        (None, Some(k)) => {
            if k <= 0.0 || k.is_nan() {
                bail!("--random-factor must be positive, got {k}");
            }
            if data.sky.is_none() && bx.is_none() {
                bail!("--random-factor with Cartesian data needs the box (--side or --box)");
            }
            Randoms::Factor(k)
        }
        (None, None) => Randoms::None,
    };
    if k == 0 {
        bail!("--jackknife needs at least 1 region");
    }
    let fit = match &a.fit {
        None => None,
        Some(NumList(v)) => {
            if v.len() != 2 || v[0] >= v[1] {
                bail!("--fit needs RMIN,RMAX with RMIN < RMAX");
            }
            Some((v[0], v[1]))
        }
    };
    let req = XiRequest {
        bins: bins.clone(),
        bx,
        periodic: a.periodic,
        estimator: a.estimator,
        jackknife: k,
        fit,
        seed: a.seed,
    };
    let out = xi_of_catalogue(data, data2, randoms, &req)?;
    let (res, estimator, n_data, n_randoms) =
        (&out.result, out.estimator, out.n_data, out.n_randoms);
    // Outputs, all computed first; files written atomically.
    let cmd: Vec<String> = std::env::args().collect();
    let header = format!(
        "# vorocosm {} corr\n# command: {}\n# estimator: {:?}; boundary: {:?}; N_data = {}; N_randoms = {}; jackknife regions = {}\n# bins: [rmin, rmax) on r² compared with squared edges (Corrfunc's convention); npairs counts ordered pairs\n# DD, DR, RR: weighted ordered pair counts (RR without randoms: the analytic expectation N(N-1) V_shell / V)\n",
        env!("CARGO_PKG_VERSION"),
        cmd.join(" "),
        estimator,
        boundary,
        n_data,
        n_randoms,
        k
    );
    if let Some(p) = &a.out {
        write_atomic(p, table(res, &header, out.weight_sums).as_bytes())?;
    }
    if let Some(p) = &a.plot {
        let png = p.with_extension("png");
        let svg = p.with_extension("svg");
        let series = vec![vorocosm::plot::xi::XiSeries {
            label: format!("{} ({:?})", a.data.display(), estimator),
            r: res.r.clone(),
            xi: res.xi.xi.clone(),
            sigma: res.xi.sigma.clone(),
        }];
        let lines: Vec<_> = match (&res.fit, fit) {
            (Some(Ok(f)), Some(range)) => vec![vorocosm::plot::xi::PowerLawLine {
                label: format!(
                    "fit: r_G = {:.2} ± {:.2}, γ = {:.2} ± {:.2}",
                    f.r0, f.r0_err, f.gamma, f.gamma_err
                ),
                r0: f.r0,
                gamma: f.gamma,
                range,
            }],
            _ => Vec::new(),
        };
        let xlabel = if a.sky.is_some() { "s  [Mpc/h]" } else { "r" };
        vorocosm::io::output::write_via_path(&png, |tp| {
            vorocosm::io::output::write_via_path(&svg, |ts| {
                vorocosm::plot::xi::plot_xi(tp, ts, &series, &lines, xlabel)
            })
        })?;
    }
    if a.summary {
        let pairs: u64 = res.dd.npairs.iter().sum();
        let json = serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            "command": cmd.join(" "),
            "estimator": format!("{estimator:?}"),
            "boundary": boundary,
            "n_data": n_data,
            "n_randoms": n_randoms,
            "threads": threads,
            "seed": a.seed,
            "jackknife": k,
            "edges": bins.edges(),
            "npairs": res.dd.npairs,
            "xi": res.xi.xi,
            "sigma_xi": res.xi.sigma,
            "error_kind": res.xi.error_kind,
            "seconds": {"DD": res.seconds[0], "DR": res.seconds[1], "RR": res.seconds[2]},
            "dd_pairs_per_second": pairs as f64 / res.seconds[0].max(1e-12),
            "fit": res.fit.as_ref().and_then(|f| f.as_ref().ok()),
        });
        super::output::print_json(&json)?;
    }
    Ok(())
}

fn counts_only(
    a: &CorrArgs,
    bins: &Bins,
    boundary: &Boundary,
    d1: &Points,
    d2: Option<&Points>,
    threads: usize,
) -> anyhow::Result<()> {
    let params = vorocosm::clustering::CountParams {
        ravg: !a.no_ravg,
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let c = match d2 {
        None => vorocosm::clustering::count_pairs_auto(d1, bins, boundary, &params)?,
        Some(q) => vorocosm::clustering::count_pairs_cross(d1, q, bins, boundary, &params)?,
    };
    let secs = t.elapsed().as_secs_f64();
    let cmd: Vec<String> = std::env::args().collect();
    if let Some(p) = &a.out {
        let mut s = format!(
            "# vorocosm {} corr --counts-only\n# command: {}\n# npairs: ordered pairs (Corrfunc's convention); bins [rmin, rmax)\nrmin,rmax,ravg,npairs,weightavg\n",
            env!("CARGO_PKG_VERSION"),
            cmd.join(" ")
        );
        for b in 0..bins.nbins() {
            s.push_str(&format!(
                "{},{},{},{},{}\n",
                bins.lo(b),
                bins.hi(b),
                c.ravg(b),
                c.npairs[b],
                c.weightavg(b)
            ));
        }
        write_atomic(p, s.as_bytes())?;
    }
    if a.summary {
        let pairs: u64 = c.npairs.iter().sum();
        let json = serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            "command": cmd.join(" "),
            "boundary": boundary,
            "n_data": d1.len(),
            "n_data2": d2.map_or(0, |q| q.len()),
            "threads": threads,
            "edges": bins.edges(),
            "npairs": c.npairs,
            "ravg": (0..bins.nbins()).map(|b| c.ravg(b)).collect::<Vec<_>>(),
            "weightavg": (0..bins.nbins()).map(|b| c.weightavg(b)).collect::<Vec<_>>(),
            "seconds": secs,
            "pairs_per_second": pairs as f64 / secs.max(1e-12),
        });
        super::output::print_json(&json)?;
    }
    Ok(())
}
