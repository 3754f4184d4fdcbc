//! Real catalogs in: tables from FITS BINTABLE, ECSV or CSV files with named columns, sky
//! coordinates (ra, dec, z) converted to comoving Cartesian positions, and the survey-boundary
//! flags of the Voronoi cells of real galaxies.
//!
//! The readers here are the catalogs' stop-gap until the io layer's shared table reader lands:
//! FITS goes through [`crate::io::fits::read_bintable`]; CSV through the `csv` crate (a header
//! row, `#` comment lines, comma, tab or whitespace separated); ECSV (astropy's format) by
//! skipping its `#` YAML header and reading the body with its declared delimiter (space by
//! default).

use super::sky::{cartesian_from_redshifts, SkyCosmology};
use super::survey::Survey;
use crate::cells::Cell;
use crate::error::{Error, Result};
use crate::geom::{Aabb, Vec3};
use std::path::{Path, PathBuf};

/// A numeric table: named columns of equal length.
#[derive(Clone, Debug)]
pub struct Table {
    /// Source file.
    pub path: PathBuf,
    /// Column names.
    pub names: Vec<String>,
    /// Columns (NaN where a field is empty or not a number).
    pub cols: Vec<Vec<f64>>,
}

impl Table {
    /// Rows.
    pub fn len(&self) -> usize {
        self.cols.first().map_or(0, |c| c.len())
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A column by case-insensitive name.
    ///
    /// # Errors
    /// [`Error::MissingColumn`] listing the columns present.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        self.names
            .iter()
            .position(|n| n.eq_ignore_ascii_case(name.trim()))
            .map(|j| self.cols[j].as_slice())
            .ok_or_else(|| Error::MissingColumn {
                path: self.path.clone(),
                name: name.to_string(),
                found: self.names.join(", "),
            })
    }
}

fn fmt_err(p: &Path, line: usize, msg: impl Into<String>) -> Error {
    Error::Format {
        path: p.to_path_buf(),
        line,
        msg: msg.into(),
    }
}

/// Reads a table by extension: `.fits`/`.fit`/`.fts` (first BINTABLE extension), `.ecsv`, or
/// anything else as CSV.
///
/// # Errors
/// [`Error::Io`] for an unreadable file, [`Error::Format`] for malformed content.
pub fn read_table(path: &Path) -> Result<Table> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "fits" | "fit" | "fts" => {
            let t = crate::io::fits::read_bintable(path)?;
            let mut names = Vec::new();
            let mut cols = Vec::new();
            for (j, n) in t.names.iter().enumerate() {
                if t.repeats[j] == 1 {
                    if let Ok(c) = t.scalar_column(n) {
                        names.push(n.clone());
                        cols.push(c);
                    }
                }
            }
            Ok(Table {
                path: path.to_path_buf(),
                names,
                cols,
            })
        }
        "ecsv" => read_text(path, true),
        _ => read_text(path, false),
    }
}

fn read_text(path: &Path, ecsv: bool) -> Result<Table> {
    let bytes = std::fs::read(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let text = String::from_utf8(bytes).map_err(|_| {
        fmt_err(
            path,
            0,
            "not a text table (binary content; FITS files need a .fits name)",
        )
    })?;
    let mut delim: Option<u8> = None;
    if ecsv {
        if !text.trim_start().starts_with("# %ECSV") {
            return Err(fmt_err(
                path,
                1,
                "not an ECSV file (no '# %ECSV' first line)",
            ));
        }
        for l in text.lines().take_while(|l| l.starts_with('#')) {
            if let Some(rest) = l.trim_start_matches('#').trim().strip_prefix("delimiter:") {
                let d = rest.trim().trim_matches(|c| c == '\'' || c == '"');
                delim = d.bytes().next();
            }
        }
        delim = Some(delim.unwrap_or(b' '));
    }
    let body: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .collect();
    let Some(&(hl, header)) = body.first() else {
        return Err(fmt_err(path, 0, "no header row"));
    };
    let d = delim.unwrap_or(if header.contains(',') {
        b','
    } else if header.contains('\t') {
        b'\t'
    } else {
        b' '
    });
    let split = |l: &str| -> Vec<String> {
        if d == b' ' {
            l.split_whitespace()
                .map(|s| s.trim_matches('"').to_string())
                .collect()
        } else {
            l.split(d as char)
                .map(|s| s.trim().trim_matches('"').to_string())
                .collect()
        }
    };
    let names = split(header);
    if names.iter().all(|n| n.parse::<f64>().is_ok()) {
        return Err(fmt_err(
            path,
            hl + 1,
            "the first row is numeric: a header row naming the columns is needed",
        ));
    }
    let mut cols = vec![Vec::with_capacity(body.len()); names.len()];
    for &(i, l) in &body[1..] {
        let f = split(l);
        if f.len() != names.len() {
            return Err(fmt_err(
                path,
                i + 1,
                format!("{} fields, the header has {}", f.len(), names.len()),
            ));
        }
        for (c, s) in cols.iter_mut().zip(&f) {
            c.push(s.parse::<f64>().unwrap_or(f64::NAN));
        }
    }
    Ok(Table {
        path: path.to_path_buf(),
        names,
        cols,
    })
}

/// How to turn a table into points.
#[derive(Clone, Debug, PartialEq)]
pub enum PointColumns {
    /// Cartesian coordinates from these three columns.
    Cartesian([String; 3]),
    /// Sky coordinates ra, dec (degrees) and redshift from these three columns, converted with
    /// a cosmology about an observer at the origin.
    Sky([String; 3]),
}

/// Reads points from a table. Non-finite values are errors naming the row.
///
/// # Errors
/// As [`read_table`]; missing columns; non-finite values; bad sky values.
pub fn read_points(path: &Path, cols: &PointColumns, c: &SkyCosmology) -> Result<Vec<Vec3>> {
    let t = read_table(path)?;
    if t.is_empty() {
        return Err(fmt_err(path, 0, "the table has no rows"));
    }
    match cols {
        PointColumns::Cartesian(n) => {
            let (x, y, z) = (t.column(&n[0])?, t.column(&n[1])?, t.column(&n[2])?);
            let mut out = Vec::with_capacity(t.len());
            for i in 0..t.len() {
                for v in [x[i], y[i], z[i]] {
                    if !v.is_finite() {
                        return Err(Error::InvalidCoordinate { index: i, value: v });
                    }
                }
                out.push([x[i], y[i], z[i]]);
            }
            Ok(out)
        }
        PointColumns::Sky(n) => {
            let (ra, dec, z) = (t.column(&n[0])?, t.column(&n[1])?, t.column(&n[2])?);
            cartesian_from_redshifts(ra, dec, z, c, &[0.0; 3])
        }
    }
}

/// The box holding `pts` and the origin (the observer of sky catalogs), enlarged by 5 % of its
/// largest extent on every side.
pub fn padded_bounds(pts: &[Vec3]) -> Aabb {
    let mut lo = [0.0f64; 3];
    let mut hi = [0.0f64; 3];
    for p in pts {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(1e-30);
    let pad = 0.05 * ext;
    Aabb::new(
        std::array::from_fn(|k| lo[k] - pad),
        std::array::from_fn(|k| hi[k] + pad),
    )
}

/// Whether the Voronoi cell of a real galaxy touches the survey boundary: it touches a wall
/// of the box, or one of its vertices lies outside the survey's footprint or distance range
/// (its volume is then not the galaxy's true Voronoi volume).
pub fn cell_on_boundary(cell: &Cell, survey: &Survey) -> bool {
    cell.touches_wall || cell.vertices.iter().any(|v| !survey.contains(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecsv_and_csv_read_the_same() {
        let dir = std::env::temp_dir().join(format!("vc-real-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.csv");
        std::fs::write(&a, "# comment\nx,y,z\n1,2,3\n4.5,5,6e-1\n").unwrap();
        let b = dir.join("b.ecsv");
        std::fs::write(
            &b,
            "# %ECSV 1.0\n# ---\n# datatype:\n# - {name: x, datatype: float64}\n# - {name: y, datatype: float64}\n# - {name: z, datatype: float64}\nx y z\n1 2 3\n4.5 5 6e-1\n",
        )
        .unwrap();
        let c = SkyCosmology::euclidean(1.0).unwrap();
        let cols = PointColumns::Cartesian(["x".into(), "y".into(), "z".into()]);
        assert_eq!(
            read_points(&a, &cols, &c).unwrap(),
            read_points(&b, &cols, &c).unwrap()
        );
        let bad = PointColumns::Cartesian(["x".into(), "q".into(), "z".into()]);
        assert!(matches!(
            read_points(&a, &bad, &c),
            Err(Error::MissingColumn { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
