//! Real catalogs in: sky coordinates (ra, dec, z) of a table (read by the io layer's
//! [`crate::io::table::read_table`]: FITS BINTABLE, ECSV or CSV) converted to comoving Cartesian
//! positions, and the survey-boundary flags of the Voronoi cells of real galaxies. Cartesian
//! seed files go through [`crate::io::points::read_points`].

use super::sky::{cartesian_from_redshifts, SkyCosmology};
use super::survey::Survey;
use crate::cells::Cell;
use crate::error::{Error, Result};
use crate::geom::{Aabb, Vec3};
use crate::io::table::{read_table, ReadOptions, Table};
use std::path::Path;

/// Reads the named numeric columns of a table file (only those are loaded). Every value must
/// be finite.
///
/// # Errors
/// As [`read_table`]; [`Error::MissingColumn`]; [`Error::Format`] for a table without rows, a
/// string column or a non-finite value (naming the row and column).
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>> {
    let t = read_selected(path, names.iter().map(|s| s.to_string()).collect())?;
    names.iter().map(|n| finite_column(&t, n)).collect()
}

fn read_selected(path: &Path, select: Vec<String>) -> Result<Table> {
    let t = read_table(
        path,
        &ReadOptions {
            select: Some(select),
            ..ReadOptions::default()
        },
    )?;
    if t.nrows == 0 {
        return Err(Error::Format {
            path: path.to_path_buf(),
            line: 0,
            msg: "the table has no rows".into(),
        });
    }
    Ok(t)
}

fn finite_column(t: &Table, name: &str) -> Result<Vec<f64>> {
    let v = t.f64_column(name)?;
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(Error::Format {
            path: t.path.clone(),
            line: 0,
            msg: format!(
                "row {}: column '{}' is {} (values must be finite)",
                i + 1,
                crate::io::clip(name),
                v[i]
            ),
        });
    }
    Ok(v)
}

/// Reads sky coordinates (`names` = the ra, dec [degrees] and redshift columns) and converts
/// them to comoving Cartesian positions about an observer at the origin with `cosmo`; with
/// `id_column`, also the ids of that column (distinct non-negative integers).
///
/// # Errors
/// As [`read_columns`]; bad sky values; ids that are not distinct non-negative integers.
pub fn read_sky_points(
    path: &Path,
    names: &[String; 3],
    id_column: Option<&str>,
    cosmo: &SkyCosmology,
) -> Result<(Vec<Vec3>, Option<Vec<i64>>)> {
    let mut sel: Vec<String> = names.to_vec();
    if let Some(c) = id_column {
        sel.push(c.to_string());
    }
    let t = read_selected(path, sel)?;
    let (ra, dec, z) = (
        finite_column(&t, &names[0])?,
        finite_column(&t, &names[1])?,
        finite_column(&t, &names[2])?,
    );
    let pts = cartesian_from_redshifts(&ra, &dec, &z, cosmo, &[0.0; 3])?;
    let ids = match id_column {
        Some(c) => {
            let v = t.i64_column(c)?;
            let mut seen = std::collections::HashSet::with_capacity(v.len());
            for (i, &x) in v.iter().enumerate() {
                if x < 0 || !seen.insert(x) {
                    return Err(Error::Format {
                        path: t.path.clone(),
                        line: 0,
                        msg: format!(
                            "row {}: id {x} in column '{}' is {} (ids must be distinct non-negative integers)",
                            i + 1,
                            crate::io::clip(c),
                            if x < 0 { "negative" } else { "repeated" }
                        ),
                    });
                }
            }
            Some(v)
        }
        None => None,
    };
    Ok((pts, ids))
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
    fn ecsv_and_csv_read_the_same_sky_points() {
        let dir = std::env::temp_dir().join(format!("vc-real-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.csv");
        std::fs::write(
            &a,
            "# comment\nra,dec,z,id\n10,20,0.01,7\n200.5,-5,6e-2,3\n",
        )
        .unwrap();
        let b = dir.join("b.ecsv");
        std::fs::write(
            &b,
            "# %ECSV 1.0\n# ---\n# datatype:\n# - {name: ra, datatype: float64}\n# - {name: dec, datatype: float64}\n# - {name: z, datatype: float64}\n# - {name: id, datatype: int64}\nra dec z id\n10 20 0.01 7\n200.5 -5 6e-2 3\n",
        )
        .unwrap();
        let c = SkyCosmology::euclidean(1.0).unwrap();
        let n = ["ra".to_string(), "dec".into(), "z".into()];
        let pa = read_sky_points(&a, &n, Some("id"), &c).unwrap();
        assert_eq!(pa, read_sky_points(&b, &n, Some("id"), &c).unwrap());
        assert_eq!(pa.1, Some(vec![7, 3]));
        let r = (pa.0[0][0].powi(2) + pa.0[0][1].powi(2) + pa.0[0][2].powi(2)).sqrt();
        assert!((r - c.comoving_distance(0.01)).abs() < 1e-9 * r);
        let bad = ["ra".to_string(), "q".into(), "z".into()];
        assert!(matches!(
            read_sky_points(&a, &bad, None, &c),
            Err(Error::MissingColumn { .. })
        ));
        std::fs::write(&a, "ra,dec,z\n10,nan,0.1\n").unwrap();
        assert!(read_columns(&a, &["ra", "dec"]).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
