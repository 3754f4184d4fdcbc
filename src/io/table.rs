//! A small CSV column reader: one numeric column of a CSV file with a header row (lines starting
//! with `#` are comments; surrounding spaces are trimmed; empty cells are skipped).

use crate::{Error, Result};
use std::path::Path;

/// Reads the numeric column `column` of the CSV file at `path`.
///
/// Errors: the file cannot be read ([`Error::Io`]), the column is absent
/// ([`Error::MissingColumn`]), a cell is not a finite number ([`Error::Format`] with its line),
/// or the column holds no value ([`Error::InvalidParameter`]).
pub fn read_csv_column(path: &Path, column: &str) -> Result<Vec<f64>> {
    let file = std::fs::File::open(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(file);
    let fmt = |line: usize, msg: String| Error::Format {
        path: path.to_path_buf(),
        line,
        msg,
    };
    let headers = rdr
        .headers()
        .map_err(|e| {
            fmt(
                e.position().map(|p| p.line() as usize).unwrap_or(1),
                e.to_string(),
            )
        })?
        .clone();
    let idx = headers
        .iter()
        .position(|h| h == column)
        .ok_or_else(|| Error::MissingColumn {
            path: path.to_path_buf(),
            name: column.to_string(),
            found: headers.iter().collect::<Vec<_>>().join(", "),
        })?;
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            fmt(
                e.position().map(|p| p.line() as usize).unwrap_or(0),
                e.to_string(),
            )
        })?;
        let line = rec.position().map(|p| p.line() as usize).unwrap_or(0);
        let cell = match rec.get(idx) {
            Some(c) if !c.is_empty() => c,
            _ => continue,
        };
        let v: f64 = cell
            .parse()
            .map_err(|_| fmt(line, format!("column '{column}': '{cell}' is not a number")))?;
        if !v.is_finite() {
            return Err(fmt(
                line,
                format!("column '{column}': {cell} is not a finite number"),
            ));
        }
        out.push(v);
    }
    if out.is_empty() {
        return Err(Error::param(
            "column",
            format!("column '{column}' of {} holds no values", path.display()),
        ));
    }
    Ok(out)
}
