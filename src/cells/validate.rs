//! Tessellation-wide invariants: volumes fill the domain, every face has its twin, every
//! Voronoi vertex is shared by exactly the cells of its generators, every cell is a valid
//! polyhedron. Holds all faces in memory: meant for tests and small runs.

use super::{Cell, Order, Selection, Tessellation, VertexKey};
use crate::error::{Error, Result};
use std::collections::HashMap;

/// What [`validate_tessellation`] measured.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ValidationReport {
    /// Cells checked.
    pub cells: usize,
    /// Σ volumes.
    pub volume_sum: f64,
    /// Domain volume.
    pub domain_volume: f64,
    /// Interior faces checked for twins.
    pub twin_faces: usize,
    /// Largest relative area difference between twins.
    pub max_twin_area_rel_diff: f64,
    /// Distinct perturbed vertex keys checked for sharing.
    pub vertex_keys: usize,
}

/// Checks all invariants on every cell of `t` (all seeds must be reported: no amplify guard).
///
/// # Errors
/// [`Error::Internal`] describing the first violation.
pub fn validate_tessellation(t: &Tessellation) -> Result<ValidationReport> {
    if t.inner().is_some() {
        return Err(Error::param(
            "validate",
            "not available under an amplify guard",
        ));
    }
    let mut cells: Vec<Cell> = Vec::with_capacity(t.len());
    t.visit(
        &Selection::All,
        Order::Id,
        |c| c.clone(),
        |c| {
            cells.push(c);
            Ok(())
        },
    )?;
    let mut rep = ValidationReport {
        cells: cells.len(),
        domain_volume: t.domain().volume(),
        ..Default::default()
    };
    let mut vol = 0.0;
    // (i, j, shift) -> (area, sorted vertex-key sets)
    let mut faces: HashMap<(i64, i64, [i32; 3]), (f64, usize)> = HashMap::new();
    let mut key_cells: HashMap<VertexKey, Vec<u32>> = HashMap::new();
    for c in &cells {
        c.validate()?;
        vol += c.volume;
        for (fi, f) in c.faces.iter().enumerate() {
            if f.neighbor >= 0 {
                let k = (c.id as i64, f.neighbor, f.shift);
                if faces
                    .insert(k, (f.area, c.face_vertices(fi).len()))
                    .is_some()
                {
                    return Err(Error::Internal(format!(
                        "cell {}: two faces with neighbour {} shift {:?}",
                        c.id, f.neighbor, f.shift
                    )));
                }
            }
        }
        for k in 0..c.n_vertices() {
            for key in c.vertex_keys(k) {
                key_cells.entry(*key).or_default().push(c.id);
            }
        }
    }
    rep.volume_sum = vol;
    for (&(i, j, s), &(a, nv)) in &faces {
        let twin = (j, i, [-s[0], -s[1], -s[2]]);
        match faces.get(&twin) {
            None => {
                return Err(Error::Internal(format!(
                    "face ({i},{j}) shift {s:?} has no twin"
                )));
            }
            Some(&(b, nvb)) => {
                if nv != nvb {
                    return Err(Error::Internal(format!(
                        "face ({i},{j}) has {nv} vertices, its twin {nvb}"
                    )));
                }
                let d = (a - b).abs() / a.max(b).max(f64::MIN_POSITIVE);
                rep.max_twin_area_rel_diff = rep.max_twin_area_rel_diff.max(d);
            }
        }
        rep.twin_faces += 1;
    }
    for (key, owners) in &key_cells {
        let mut expect: Vec<u32> = key
            .0
            .iter()
            .filter(|g| g.0 >= 0)
            .map(|g| g.0 as u32)
            .collect();
        expect.sort_unstable();
        expect.dedup();
        let mut got = owners.clone();
        got.sort_unstable();
        got.dedup();
        // A perturbed vertex of seeds {a,b,c,d} belongs to exactly those cells; images of one
        // seed count once.
        if got != expect {
            return Err(Error::Internal(format!(
                "vertex {:?} found in cells {:?}, expected {:?}",
                key, got, expect
            )));
        }
    }
    rep.vertex_keys = key_cells.len();
    Ok(rep)
}
