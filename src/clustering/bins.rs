//! Separation bins: linear, logarithmic, explicit edges, or a Corrfunc-style bins file.
//!
//! # Convention (Corrfunc's, read from its `countpairs_kernels.c.src`)
//! Bin `b` holds the pairs with `e[b]² ≤ r² < e[b+1]²` — closed at the lower edge, open at the
//! upper one — where `r²` is the pair's squared separation (see [`super::kernel`] for exactly
//! how it is computed) and `e[b]²` is the edge squared in `f64` (`e * e`, one rounding), the very
//! numbers Corrfunc compares with (`rupp_sqr[i] = rupp[i]*rupp[i]`). No square root is taken
//! before a pair is binned, so a pair whose distance is exactly an edge goes to the bin above
//! that edge, and a pair at exactly `rmax` is not counted.
//!
//! # Bins files
//! Corrfunc's format: one bin per line, `rlow rhigh` (whitespace separated, more columns
//! ignored), `#` comment lines allowed. Corrfunc itself only reads the first line's `rlow` and
//! every `rhigh`; we also check that the bins are contiguous (`rlow` of each line equals `rhigh`
//! of the line before) and increasing, and refuse the file otherwise.

use crate::error::{Error, Result};
use std::path::Path;

/// Separation bins, given by their `nbins + 1` strictly increasing edges (`edges[0] ≥ 0`).
///
/// # Examples
/// ```
/// use vorocosm::clustering::Bins;
/// let b = Bins::log(0.1, 10.0, 2).unwrap();
/// assert_eq!(b.nbins(), 2);
/// assert_eq!(b.edges(), &[0.1, 1.0, 10.0][..]);
/// assert_eq!(b.bin_of_squared(1.0), Some(1)); // r = an inner edge: the bin above it
/// assert_eq!(b.bin_of_squared(100.0), None); // r = rmax is excluded
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bins {
    edges: Vec<f64>,
    /// `true` when the bins were made logarithmically (only informative: affects plots and the
    /// nominal bin centre).
    pub log: bool,
}

impl Bins {
    /// Bins from explicit edges (at least two, finite, `edges[0] ≥ 0`, strictly increasing).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first offending edge.
    pub fn from_edges(edges: Vec<f64>) -> Result<Bins> {
        if edges.len() < 2 {
            return Err(Error::param(
                "bins",
                format!("need at least two edges (one bin), got {}", edges.len()),
            ));
        }
        for (i, &e) in edges.iter().enumerate() {
            if !e.is_finite() {
                return Err(Error::param("bins", format!("edge {i} is not finite: {e}")));
            }
        }
        if edges[0] < 0.0 {
            return Err(Error::param(
                "rmin",
                format!("must be ≥ 0, got {}", edges[0]),
            ));
        }
        for i in 1..edges.len() {
            if edges[i] <= edges[i - 1] {
                return Err(Error::param(
                    "bins",
                    format!(
                        "edges must increase strictly: edge {} = {} ≤ edge {} = {}",
                        i,
                        edges[i],
                        i - 1,
                        edges[i - 1]
                    ),
                ));
            }
        }
        let last = *edges.last().unwrap_or(&0.0);
        if !(last * last).is_finite() {
            return Err(Error::param("rmax", format!("{last} is too large")));
        }
        Ok(Bins { edges, log: false })
    }

    fn check_range(rmin: f64, rmax: f64, nbins: usize) -> Result<()> {
        if nbins == 0 {
            return Err(Error::param("nbins", "must be at least 1"));
        }
        if !(rmin.is_finite() && rmax.is_finite()) {
            return Err(Error::param("rmin/rmax", "must be finite numbers"));
        }
        if rmin >= rmax {
            return Err(Error::param(
                "rmin",
                format!("must be smaller than rmax (rmin = {rmin}, rmax = {rmax})"),
            ));
        }
        Ok(())
    }

    /// `nbins` bins of equal width between `rmin` and `rmax` (edges `rmin + i·Δ`, the last edge
    /// set to `rmax` exactly).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `rmin ≥ rmax`, `rmin < 0` or `nbins = 0`.
    pub fn linear(rmin: f64, rmax: f64, nbins: usize) -> Result<Bins> {
        Self::check_range(rmin, rmax, nbins)?;
        let d = (rmax - rmin) / nbins as f64;
        let mut e: Vec<f64> = (0..=nbins).map(|i| rmin + i as f64 * d).collect();
        e[nbins] = rmax;
        Self::from_edges(e)
    }

    /// `nbins` logarithmic bins between `rmin > 0` and `rmax`: edges
    /// `10^(log10 rmin + i·Δ)` with `Δ = (log10 rmax − log10 rmin)/nbins` (numpy's
    /// `logspace`), the first and last edges set to `rmin` and `rmax` exactly.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `rmin ≤ 0`, `rmin ≥ rmax` or `nbins = 0`.
    pub fn log(rmin: f64, rmax: f64, nbins: usize) -> Result<Bins> {
        Self::check_range(rmin, rmax, nbins)?;
        if rmin <= 0.0 {
            return Err(Error::param(
                "rmin",
                format!("must be > 0 for logarithmic bins, got {rmin}"),
            ));
        }
        let (a, b) = (rmin.log10(), rmax.log10());
        let d = (b - a) / nbins as f64;
        let mut e: Vec<f64> = (0..=nbins).map(|i| 10f64.powf(a + i as f64 * d)).collect();
        e[0] = rmin;
        e[nbins] = rmax;
        let mut bins = Self::from_edges(e)?;
        bins.log = true;
        Ok(bins)
    }

    /// Reads a Corrfunc-style bins file (`rlow rhigh` per line, `#` comments).
    ///
    /// # Errors
    /// [`Error::Io`] if unreadable; [`Error::Format`] for a malformed line, non-contiguous or
    /// non-increasing bins, or no bin at all.
    pub fn read_file(path: &Path) -> Result<Bins> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        Self::parse(&text, path)
    }

    /// Parses the text of a bins file (see [`Bins::read_file`]); `path` is for messages only.
    ///
    /// # Errors
    /// As [`Bins::read_file`].
    pub fn parse(text: &str, path: &Path) -> Result<Bins> {
        let fmt = |line: usize, msg: String| Error::Format {
            path: path.to_path_buf(),
            line,
            msg,
        };
        let mut edges: Vec<f64> = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let mut it = line.split_whitespace();
            let (Some(a), Some(b)) = (it.next(), it.next()) else {
                return Err(fmt(k + 1, "expected two numbers 'rlow rhigh'".into()));
            };
            let parse = |s: &str| -> Result<f64> {
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| fmt(k + 1, format!("'{s}' is not a finite number")))
            };
            let (lo, hi) = (parse(a)?, parse(b)?);
            if edges.is_empty() {
                edges.push(lo);
            } else if lo != *edges.last().unwrap_or(&f64::NAN) {
                return Err(fmt(
                    k + 1,
                    format!(
                        "bins are not contiguous: rlow = {lo} but the previous bin ends at {}",
                        edges.last().unwrap_or(&f64::NAN)
                    ),
                ));
            }
            if hi <= lo {
                return Err(fmt(k + 1, format!("rhigh = {hi} must exceed rlow = {lo}")));
            }
            edges.push(hi);
        }
        if edges.len() < 2 {
            return Err(fmt(0, "no bin found (expected lines 'rlow rhigh')".into()));
        }
        Self::from_edges(edges).map_err(|e| fmt(0, e.to_string()))
    }

    /// The bins in Corrfunc's bins-file format (`rlow rhigh` per line, shortest round-trip
    /// decimal, so that reading it back gives the same `f64` edges).
    pub fn to_file_text(&self) -> String {
        let mut s = String::new();
        for w in self.edges.windows(2) {
            s.push_str(&format!("{} {}\n", w[0], w[1]));
        }
        s
    }

    /// The edges (`nbins + 1` values).
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }

    /// Number of bins.
    pub fn nbins(&self) -> usize {
        self.edges.len() - 1
    }

    /// Lower edge of the first bin.
    pub fn rmin(&self) -> f64 {
        self.edges[0]
    }

    /// Upper edge of the last bin.
    pub fn rmax(&self) -> f64 {
        self.edges[self.edges.len() - 1]
    }

    /// Lower edge of bin `b`.
    pub fn lo(&self, b: usize) -> f64 {
        self.edges[b]
    }

    /// Upper edge of bin `b`.
    pub fn hi(&self, b: usize) -> f64 {
        self.edges[b + 1]
    }

    /// Nominal centre of bin `b`: geometric mean for log bins, arithmetic mean otherwise.
    pub fn centre(&self, b: usize) -> f64 {
        let (lo, hi) = (self.lo(b), self.hi(b));
        if self.log && lo > 0.0 {
            (lo * hi).sqrt()
        } else {
            0.5 * (lo + hi)
        }
    }

    /// The squared edges `e * e` (one rounding each, as Corrfunc's `rupp_sqr`).
    pub fn squared_edges(&self) -> Vec<f64> {
        self.edges.iter().map(|e| e * e).collect()
    }

    /// The bin of a squared separation, by the convention above (`None` outside
    /// `[rmin², rmax²)`).
    pub fn bin_of_squared(&self, r2: f64) -> Option<usize> {
        let e2 = self.squared_edges();
        if !(r2 >= e2[0] && r2 < e2[e2.len() - 1]) {
            return None;
        }
        // Largest b with e2[b] <= r2.
        Some(e2.partition_point(|&e| e <= r2) - 1)
    }

    /// Volume of the spherical shell of bin `b`, `4π/3 (hi³ − lo³)`.
    pub fn shell_volume(&self, b: usize) -> f64 {
        let (lo, hi) = (self.lo(b), self.hi(b));
        4.0 / 3.0 * std::f64::consts::PI * (hi * hi * hi - lo * lo * lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_and_linear_edges() {
        let b = Bins::log(0.1, 20.0, 10).unwrap();
        assert_eq!(b.nbins(), 10);
        assert_eq!(b.rmin(), 0.1);
        assert_eq!(b.rmax(), 20.0);
        let ratio = (20.0f64 / 0.1).powf(0.1);
        for i in 0..10 {
            assert!((b.hi(i) / b.lo(i) / ratio - 1.0).abs() < 1e-12);
        }
        let l = Bins::linear(0.0, 1.0, 4).unwrap();
        assert_eq!(l.edges(), &[0.0, 0.25, 0.5, 0.75, 1.0][..]);
    }

    #[test]
    fn bad_ranges_are_refused() {
        assert!(Bins::log(0.0, 1.0, 3).is_err());
        assert!(Bins::log(-1.0, 1.0, 3).is_err());
        assert!(Bins::linear(1.0, 1.0, 3).is_err());
        assert!(Bins::linear(2.0, 1.0, 3).is_err());
        assert!(Bins::linear(0.0, 1.0, 0).is_err());
        assert!(Bins::linear(-1.0, 1.0, 2).is_err());
        assert!(Bins::from_edges(vec![0.0, 1.0, 1.0]).is_err());
        assert!(Bins::from_edges(vec![0.0, f64::NAN]).is_err());
    }

    #[test]
    fn file_round_trip_and_checks() {
        let b = Bins::log(0.1, 20.0, 7).unwrap();
        let p = Path::new("bins");
        let back = Bins::parse(&b.to_file_text(), p).unwrap();
        assert_eq!(back.edges(), b.edges());
        let text = "# comment\n0.1 1.0\n\n1.0 2.5 extra\n";
        assert_eq!(Bins::parse(text, p).unwrap().edges(), &[0.1, 1.0, 2.5][..]);
        assert!(Bins::parse("0.1 1.0\n1.1 2.0\n", p).is_err()); // gap
        assert!(Bins::parse("0.1 1.0\n1.0 0.5\n", p).is_err()); // decreasing
        assert!(Bins::parse("# nothing\n", p).is_err());
        assert!(Bins::parse("0.1 x\n", p).is_err());
        assert!(Bins::parse("0.1\n", p).is_err());
    }

    #[test]
    fn edge_convention() {
        let b = Bins::from_edges(vec![1.0, 2.0, 3.0]).unwrap();
        assert_eq!(b.bin_of_squared(1.0), Some(0)); // r = rmin counted
        assert_eq!(b.bin_of_squared(4.0), Some(1)); // r = edge goes up
        assert_eq!(b.bin_of_squared(9.0), None); // r = rmax excluded
        assert_eq!(b.bin_of_squared(0.999), None);
    }
}
