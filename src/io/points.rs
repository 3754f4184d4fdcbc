//! The one entry point for seed files: [`read_points`] reads coordinates (and optionally ids)
//! from a CSV/TSV/whitespace/voro++ text file, an ECSV file or a FITS binary table.
//!
//! * Coordinates: the columns named by [`PointColumns::xyz`] (default `x`, `y`, `z`, matched
//!   case-insensitively). A headerless file with 3 columns is `x y z`; with 4 it is voro++'s
//!   `id x y z`.
//! * Ids: [`IdColumn::Auto`] (the default) takes a column named `id` if there is one, or the
//!   first column of a headerless 4-column (voro++) file; otherwise the seeds are numbered by
//!   row. [`IdColumn::Named`] insists on a column, [`IdColumn::Rows`] ignores any. Ids must be
//!   distinct non-negative integers (negative neighbour ids mark walls in the outputs); they are
//!   returned beside the seeds ([`Points::ids`]) for the writers to carry — the engine itself
//!   numbers seeds by row.
//!
//! ```
//! use vorocosm::io::points::{read_points, PointColumns};
//! let dir = std::env::temp_dir().join(format!("vorocosm-doc-points-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let p = dir.join("seeds.txt");
//! std::fs::write(&p, "10 0.1 0.2 0.3\n11 0.7 0.8 0.9\n").unwrap(); // voro++ format
//! let pts = read_points(&p, &PointColumns::default()).unwrap();
//! assert_eq!(pts.seeds.xyz[1], [0.7, 0.8, 0.9]);
//! assert_eq!(pts.ids.as_deref(), Some(&[10, 11][..]));
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

use super::table::{read_table, ReadOptions, Table, TableFormat};
use crate::error::{Error, Result};
use crate::seeds::SeedSet;
use std::path::{Path, PathBuf};

/// Which column holds the seed ids.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum IdColumn {
    /// A column named `id` (case-insensitive) if present, or the first column of a headerless
    /// 4-column file; else row numbers.
    #[default]
    Auto,
    /// Row numbers (0-based), whatever the file holds.
    Rows,
    /// This column (an error if absent).
    Named(String),
}

/// How to find the coordinates and ids in a table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointColumns {
    /// The three coordinate columns (default `x`, `y`, `z`).
    pub xyz: Option<[String; 3]>,
    /// The id column.
    pub id: IdColumn,
    /// Format, delimiter and header options.
    pub read: ReadOptions,
}

impl PointColumns {
    /// Coordinates from the comma-separated names `a,b,c` (a `--columns` value).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless there are exactly three non-empty names.
    pub fn with_columns(mut self, spec: &str) -> Result<Self> {
        let v: Vec<String> = spec.split(',').map(|s| s.trim().to_string()).collect();
        if v.len() != 3 || v.iter().any(|s| s.is_empty()) {
            return Err(Error::param(
                "columns",
                format!(
                    "needs three column names a,b,c, got '{}'",
                    super::clip(spec)
                ),
            ));
        }
        self.xyz = Some([v[0].clone(), v[1].clone(), v[2].clone()]);
        Ok(self)
    }

    /// Ids from the column `name` (an `--id-column` value).
    pub fn with_id_column(mut self, name: &str) -> Self {
        self.id = IdColumn::Named(name.trim().to_string());
        self
    }
}

/// Seeds read from a file, with what the outputs need to describe them.
#[derive(Clone, Debug, PartialEq)]
pub struct Points {
    /// The coordinates, in file order (the engine's seed `i` is row `i`).
    pub seeds: SeedSet,
    /// The ids to write for each seed (`None`: row numbers).
    pub ids: Option<Vec<i64>>,
    /// The column the ids came from.
    pub id_column: Option<String>,
    /// The coordinate columns used, as named in the file.
    pub columns: [String; 3],
    /// The coordinate columns' units, when the file states them (ECSV, FITS).
    pub units: [Option<String>; 3],
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: TableFormat,
}

impl Points {
    /// The id written for seed `i` (its row number when the file has no id column).
    pub fn id(&self, i: usize) -> i64 {
        match &self.ids {
            Some(v) => v[i],
            None => i as i64,
        }
    }
}

/// Reads seeds (and ids) from a table file (see the module docs).
///
/// # Errors
/// [`Error::Io`]; [`Error::Format`] (with line, bounded excerpt); [`Error::MissingColumn`]
/// (listing the columns present, with a hint when the delimiter looks wrong); a coordinate
/// that is empty, NaN or infinite ([`Error::InvalidCoordinate`] with the row); ids that are
/// not distinct non-negative integers.
pub fn read_points(path: impl AsRef<Path>, spec: &PointColumns) -> Result<Points> {
    let path = path.as_ref();
    let mut read = spec.read.clone();
    if read.select.is_none() {
        // Only load what is needed: probe-free for named columns.
        if let Some(xyz) = &spec.xyz {
            let mut sel: Vec<String> = xyz.to_vec();
            if let IdColumn::Named(n) = &spec.id {
                sel.push(n.clone());
            }
            read.select = Some(sel);
        }
    }
    let t = read_table(path, &read)?;
    points_from_table(t, spec)
}

/// Extracts seeds (and ids) from a table already read (see [`read_points`]).
///
/// # Errors
/// As [`read_points`].
pub fn points_from_table(t: Table, spec: &PointColumns) -> Result<Points> {
    let headerless = t.columns.first().is_some_and(|c| c.name == "col1")
        && t.columns
            .iter()
            .enumerate()
            .all(|(i, c)| c.name == format!("col{}", i + 1));
    let xyz: [String; 3] = match &spec.xyz {
        Some(v) => v.clone(),
        None if headerless && t.columns.len() == 3 => ["col1".into(), "col2".into(), "col3".into()],
        None if headerless && t.columns.len() == 4 => ["col2".into(), "col3".into(), "col4".into()],
        None if headerless => {
            return Err(Error::Format {
                path: t.path.clone(),
                line: 1,
                msg: format!(
                    "a file without a header needs 3 columns (x y z) or 4 (voro++: id x y z), found {}; name the coordinate columns",
                    t.columns.len()
                ),
            })
        }
        None => ["x".into(), "y".into(), "z".into()],
    };
    let id_col: Option<String> = match &spec.id {
        IdColumn::Rows => None,
        IdColumn::Named(n) => Some(t.column(n)?.name.clone()),
        IdColumn::Auto if headerless && t.columns.len() == 4 && spec.xyz.is_none() => {
            Some("col1".into())
        }
        IdColumn::Auto => t
            .column("id")
            .ok()
            .filter(|c| !xyz.iter().any(|x| x.eq_ignore_ascii_case(&c.name)))
            .map(|c| c.name.clone()),
    };
    let mut cols = Vec::with_capacity(3);
    let mut names: Vec<String> = Vec::with_capacity(3);
    let mut units = Vec::with_capacity(3);
    for n in &xyz {
        let c = t.column(n)?;
        names.push(c.name.clone());
        units.push(c.unit.clone());
        cols.push(t.f64_column(n)?);
    }
    let mut pts = Vec::with_capacity(t.nrows);
    for (i, ((&x, &y), &z)) in cols[0].iter().zip(&cols[1]).zip(&cols[2]).enumerate() {
        let p = [x, y, z];
        if let Some(&v) = p.iter().find(|v| !v.is_finite()) {
            let k = p
                .iter()
                .position(|x| x.to_bits() == v.to_bits())
                .unwrap_or(0);
            return Err(Error::Format {
                path: t.path.clone(),
                line: 0,
                msg: format!(
                    "row {} (seed {i}): column '{}' is {}",
                    i + 1,
                    names[k],
                    if v.is_nan() {
                        "not a finite number (empty or NaN)".to_string()
                    } else {
                        format!("not a finite number ({v})")
                    }
                ),
            });
        }
        pts.push(p);
    }
    let ids = match &id_col {
        None => None,
        Some(name) => {
            let v = t.i64_column(name)?;
            if let Some((i, x)) = v.iter().enumerate().find(|(_, &x)| x < 0) {
                return Err(Error::Format {
                    path: t.path.clone(),
                    line: 0,
                    msg: format!(
                        "id column '{name}', row {}: {x} is negative (ids must be >= 0: negative neighbour ids mark walls)",
                        i + 1
                    ),
                });
            }
            let mut order: Vec<usize> = (0..v.len()).collect();
            order.sort_unstable_by_key(|&i| (v[i], i));
            for w in order.windows(2) {
                if v[w[0]] == v[w[1]] {
                    return Err(Error::Format {
                        path: t.path.clone(),
                        line: 0,
                        msg: format!(
                            "id column '{name}': id {} appears in rows {} and {}",
                            v[w[0]],
                            w[0] + 1,
                            w[1] + 1
                        ),
                    });
                }
            }
            Some(v)
        }
    };
    Ok(Points {
        seeds: SeedSet::new(pts),
        ids,
        id_column: id_col,
        columns: [names[0].clone(), names[1].clone(), names[2].clone()],
        units: [units[0].clone(), units[1].clone(), units[2].clone()],
        path: t.path,
        format: t.format,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::csv::read_text_from;

    fn pts(s: &str, spec: &PointColumns) -> Result<Points> {
        let t = read_text_from(
            s.as_bytes(),
            Path::new("t.csv"),
            TableFormat::Csv,
            &spec.read,
        )?;
        points_from_table(t, spec)
    }

    #[test]
    fn named_columns_and_ids() {
        let d = PointColumns::default();
        let p = pts("# seeds\nid,Z,y,x,w\n5,3,2,1,9\n3,0.5,0.25,0.125,9\n", &d).unwrap();
        assert_eq!(p.seeds.xyz, vec![[1.0, 2.0, 3.0], [0.125, 0.25, 0.5]]);
        assert_eq!(p.ids, Some(vec![5, 3]));
        let p = pts(
            "id,x,y,z\n5,3,2,1\n",
            &PointColumns {
                id: IdColumn::Rows,
                ..d.clone()
            },
        )
        .unwrap();
        assert_eq!(p.ids, None);
        let spec = PointColumns::default()
            .with_columns("ra,dec,dist")
            .unwrap()
            .with_id_column("gal");
        let p = pts("gal,ra,dec,dist\n7,1,2,3\n", &spec).unwrap();
        assert_eq!((p.seeds.xyz[0], p.id(0)), ([1.0, 2.0, 3.0], 7));
        let p = pts("0.1 0.2 0.3\n0.4 0.5 0.6\n", &d).unwrap();
        assert_eq!((p.ids.clone(), p.id(1)), (None, 1));
    }

    #[test]
    fn bad_ids_and_coordinates() {
        let d = PointColumns::default();
        let e = pts("id,x,y,z\n1,0,0,0\n1,1,1,1\n", &d)
            .unwrap_err()
            .to_string();
        assert!(e.contains("appears in rows 1 and 2"), "{e}");
        let e = pts("id,x,y,z\n-1,0,0,0\n", &d).unwrap_err().to_string();
        assert!(e.contains("negative"), "{e}");
        let e = pts("id,x,y,z\n1.5,0,0,0\n", &d).unwrap_err().to_string();
        assert!(e.contains("not an integer"), "{e}");
        let e = pts("x,y,z\n0,,0\n", &d).unwrap_err().to_string();
        assert!(
            e.contains("row 1") && e.contains("'y' is not a finite number (empty"),
            "{e}"
        );
        let e = pts("x,y\n0,0\n", &d).unwrap_err().to_string();
        assert!(e.contains("missing column 'z'"), "{e}");
        let e = pts("1 2\n3 4\n", &d).unwrap_err().to_string();
        assert!(e.contains("without a header"), "{e}");
        assert!(PointColumns::default().with_columns("a,b").is_err());
    }
}
