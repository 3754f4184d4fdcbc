//! CSV: seed input and the cell/face tables of `vorocosm cells`.
//!
//! Numbers are written with Rust's shortest round-trip formatting, so a value read back is the
//! same `f64` bit for bit.

use crate::cells::Cell;
use crate::error::{Error, Result};
use crate::seeds::SeedSet;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;

/// Reads seeds from a CSV file with a header naming columns `x`, `y`, `z` (case-insensitive;
/// other columns are ignored; lines starting with `#` are comments).
///
/// # Errors
/// [`Error::Io`], [`Error::MissingColumn`], [`Error::Format`] (empty file, malformed row, not a
/// number).
pub fn read_seeds(path: &Path) -> Result<SeedSet> {
    let f = std::fs::File::open(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    read_seeds_from(BufReader::new(f), path)
}

/// Reads seeds from any reader (see [`read_seeds`]); `path` is only used in messages.
///
/// # Errors
/// As [`read_seeds`].
pub fn read_seeds_from<R: Read>(r: R, path: &Path) -> Result<SeedSet> {
    let fmt = |line: usize, msg: String| Error::Format {
        path: path.to_path_buf(),
        line,
        msg,
    };
    let mut lines = BufReader::new(r).lines().enumerate();
    let mut header: Option<(usize, Vec<String>)> = None;
    for (i, l) in lines.by_ref() {
        let l = l.map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        header = Some((
            i + 1,
            t.split(',')
                .map(|s| s.trim().to_ascii_lowercase())
                .collect(),
        ));
        break;
    }
    let (hline, cols) =
        header.ok_or_else(|| fmt(0, "empty file: expected a header with columns x,y,z".into()))?;
    let find = |name: &str| {
        cols.iter()
            .position(|c| c == name)
            .ok_or_else(|| Error::MissingColumn {
                path: path.to_path_buf(),
                name: name.into(),
                found: cols.join(","),
            })
    };
    let (ix, iy, iz) = (find("x")?, find("y")?, find("z")?);
    if cols.iter().all(|c| c.parse::<f64>().is_ok()) {
        return Err(fmt(
            hline,
            "the first line is numbers, not a header (expected x,y,z)".into(),
        ));
    }
    let mut xyz = Vec::new();
    for (i, l) in lines {
        let l = l.map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = t.split(',').map(|s| s.trim()).collect();
        if f.len() != cols.len() {
            return Err(fmt(
                i + 1,
                format!("expected {} columns, found {}", cols.len(), f.len()),
            ));
        }
        let num = |k: usize| -> Result<f64> {
            f[k].parse::<f64>().map_err(|_| {
                fmt(
                    i + 1,
                    format!("column '{}': '{}' is not a number", cols[k], f[k]),
                )
            })
        };
        xyz.push([num(ix)?, num(iy)?, num(iz)?]);
    }
    if xyz.is_empty() {
        return Err(fmt(hline, "no data rows after the header".into()));
    }
    Ok(SeedSet { xyz })
}

/// Header of the cells table.
pub const CELLS_HEADER: &str = "id,x,y,z,volume,area,faces,vertices,edges";
/// Header of the faces table.
pub const FACES_HEADER: &str = "cell,neighbor,area,vertices,nx,ny,nz";

/// Writes one row of the cells table.
///
/// # Errors
/// I/O errors of the writer.
pub fn write_cell_row<W: Write>(w: &mut W, c: &Cell) -> std::io::Result<()> {
    writeln!(
        w,
        "{},{},{},{},{},{},{},{},{}",
        c.id,
        c.seed[0],
        c.seed[1],
        c.seed[2],
        c.volume,
        c.area,
        c.n_faces(),
        c.n_vertices(),
        c.n_edges
    )
}

/// Writes the face rows of a cell.
///
/// # Errors
/// I/O errors of the writer.
pub fn write_face_rows<W: Write>(w: &mut W, c: &Cell) -> std::io::Result<()> {
    for (i, f) in c.faces.iter().enumerate() {
        writeln!(
            w,
            "{},{},{},{},{},{},{}",
            c.id,
            f.neighbor,
            f.area,
            c.face_vertices(i).len(),
            f.normal[0],
            f.normal[1],
            f.normal[2]
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rd(s: &str) -> Result<SeedSet> {
        read_seeds_from(s.as_bytes(), Path::new("t.csv"))
    }

    #[test]
    fn reads_named_columns_and_ignores_others() {
        let s = rd("# seeds\nid,Z,y,x,w\n0,3,2,1,9\n1,0.5,0.25,0.125,9\n").unwrap();
        assert_eq!(s.xyz, vec![[1.0, 2.0, 3.0], [0.125, 0.25, 0.5]]);
    }

    #[test]
    fn rejects_bad_files() {
        assert!(matches!(rd(""), Err(Error::Format { .. })));
        assert!(matches!(rd("x,y\n1,2\n"), Err(Error::MissingColumn { .. })));
        assert!(matches!(rd("x,y,z\n"), Err(Error::Format { .. })));
        let e = rd("x,y,z\n1,2,3\n1,2\n").unwrap_err().to_string();
        assert!(e.contains(":3:"), "{e}");
        assert!(rd("x,y,z\n1,abc,3\n")
            .unwrap_err()
            .to_string()
            .contains("not a number"));
        // NaN parses as a number here and is rejected by validation, with the seed index.
        assert!(rd("x,y,z\nNaN,0,0\n").is_ok());
    }
}
