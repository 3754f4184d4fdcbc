//! `mesh`: the welded face mesh of selected cells as VTK-ready arrays, and writing a mesh with
//! the library's writers (`vorocosm::io::mesh::write_mesh_with`: atomic, metadata as FieldData).

use crate::common::{points_slice, put, put3, DomainArgs};
use crate::errors::{to_py, value_error};
use crate::run::{run, Cancel};
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use vorocosm::cells::{Order, Selection};
use vorocosm::geom::{Aabb, Vec3};
use vorocosm::io::mesh::{write_mesh_with, MeshFormat};
use vorocosm::io::table::Metadata;
use vorocosm::mesh::{
    cell_cut_by_plane, selection_ids, FaceFilter, Mesh, MeshBuilder, MeshCell, MeshSelection,
};
use vorocosm::Error;

/// The mesh as the arrays handed to Python (int64 indices, as VTK's `vtkIdType`).
#[derive(Debug, Default)]
struct MeshArrays {
    points: Vec<Vec3>,
    face_offsets: Vec<i64>,
    face_connectivity: Vec<i64>,
    face_cells: Vec<i64>,
    face_neighbors: Vec<i64>,
    face_areas: Vec<f64>,
    cell_ids: Vec<i64>,
    cell_volumes: Vec<f64>,
    cell_areas: Vec<f64>,
    cell_n_faces: Vec<i32>,
    cell_face_offsets: Vec<i64>,
    n_keys: usize,
    max_weld_offset: f64,
    builder_bytes: usize,
}

fn widen(v: Vec<u32>) -> Vec<i64> {
    v.into_iter().map(i64::from).collect()
}

impl From<Mesh> for MeshArrays {
    fn from(m: Mesh) -> Self {
        MeshArrays {
            points: m.points,
            face_offsets: widen(m.face_start),
            face_connectivity: widen(m.face_verts),
            face_cells: widen(m.face_cell),
            face_neighbors: m.face_neighbor,
            face_areas: m.face_area,
            cell_ids: m.cells.iter().map(|c| i64::from(c.id)).collect(),
            cell_volumes: m.cells.iter().map(|c| c.volume).collect(),
            cell_areas: m.cells.iter().map(|c| c.area).collect(),
            cell_n_faces: m.cells.iter().map(|c| c.n_faces as i32).collect(),
            cell_face_offsets: widen(m.cell_face_start),
            n_keys: m.n_keys,
            max_weld_offset: m.max_weld_offset,
            builder_bytes: m.builder_bytes,
        }
    }
}

/// The selection as the binding receives it from Python.
fn selection(kind: &str, v: &[f64], ids: Option<Vec<u32>>) -> vorocosm::Result<MeshSelection> {
    let need = |n: usize| -> vorocosm::Result<()> {
        if v.len() == n {
            Ok(())
        } else {
            Err(Error::param(
                "select",
                format!("{kind} needs {n} numbers, got {}", v.len()),
            ))
        }
    };
    Ok(match kind {
        "all" => MeshSelection::All,
        "box" => {
            need(6)?;
            MeshSelection::Box(Aabb::new([v[0], v[1], v[2]], [v[3], v[4], v[5]]))
        }
        "sphere" => {
            need(4)?;
            MeshSelection::Sphere {
                center: [v[0], v[1], v[2]],
                radius: v[3],
            }
        }
        "plane" => {
            need(4)?;
            MeshSelection::Plane {
                normal: [v[0], v[1], v[2]],
                offset: v[3],
            }
        }
        "ids" => MeshSelection::Ids(ids.unwrap_or_default()),
        other => {
            return Err(Error::param(
                "select",
                format!("unknown selection '{other}' (box, sphere, plane or ids)"),
            ))
        }
    })
}

fn compute_mesh(
    xyz: &[Vec3],
    dom: &DomainArgs,
    sel: &MeshSelection,
    faces_only: bool,
    cancel: &Cancel,
) -> vorocosm::Result<MeshArrays> {
    let t = dom.tessellation(xyz)?;
    let ids = match sel {
        // The plane selection computes every cell once: stream it here so that Ctrl-C is
        // honoured (the other selections only look at seeds).
        MeshSelection::Plane { normal, offset } => {
            if !(normal.iter().all(|c| c.is_finite()) && offset.is_finite())
                || normal.iter().all(|&c| c == 0.0)
            {
                return Err(Error::param(
                    "select",
                    "plane needs a finite, non-zero normal and a finite offset",
                ));
            }
            let mut ids = Vec::new();
            t.visit(
                &Selection::All,
                Order::Id,
                |c| cell_cut_by_plane(&t, c, normal, *offset).map(|cut| (c.id, cut)),
                |r| {
                    cancel.check()?;
                    let (id, cut) = r?;
                    if cut {
                        ids.push(id);
                    }
                    Ok(())
                },
            )?;
            ids
        }
        _ => selection_ids(&t, sel)?,
    };
    let periodic = t.domain().periodic;
    let filter = FaceFilter::new(faces_only, periodic, &ids, t.len());
    let mut b = MeshBuilder::new(faces_only, periodic);
    t.visit_with_numbers(
        &Selection::Ids(ids),
        Order::Id,
        |n, c| filter.extract_numbered(&t, n, c),
        |p| {
            cancel.check()?;
            b.push(p?);
            Ok(())
        },
    )?;
    Ok(MeshArrays::from(b.finish()?))
}

/// The Python entry point (the public wrapper is `vorocosm.mesh`).
#[pyfunction]
#[pyo3(signature = (points, lo, hi, periodic, amplify, threads, select_kind, select_values, select_ids, faces_only, lattice=None))]
#[allow(clippy::too_many_arguments)]
pub fn _mesh<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    lo: [f64; 3],
    hi: [f64; 3],
    periodic: bool,
    amplify: Option<(f64, String)>,
    threads: Option<usize>,
    select_kind: &str,
    select_values: Vec<f64>,
    select_ids: Option<PyReadonlyArray1<'py, i64>>,
    faces_only: bool,
    lattice: Option<(String, usize)>,
) -> PyResult<Bound<'py, PyDict>> {
    let xyz = points_slice(&points)?;
    let dom = DomainArgs::from_py(lo, hi, periodic, amplify)?.with_lattice(lattice)?;
    let ids = match &select_ids {
        None => None,
        Some(a) => {
            let s = a
                .as_slice()
                .map_err(|_| value_error("select ids must be a contiguous array"))?;
            let n = xyz.len();
            let mut v = Vec::with_capacity(s.len());
            for &i in s {
                if i < 0 || i as u64 >= n as u64 {
                    return Err(value_error(format!(
                        "invalid parameter select: {i} is not a seed id (there are {n} seeds)"
                    )));
                }
                v.push(i as u32);
            }
            Some(v)
        }
    };
    let sel = selection(select_kind, &select_values, ids).map_err(to_py)?;
    let m = run(py, threads, |c| {
        compute_mesh(xyz, &dom, &sel, faces_only, c)
    })?;
    let d = PyDict::new(py);
    dom.record(&d)?;
    d.set_item("faces_only", faces_only)?;
    put3(&d, "points", m.points)?;
    put(&d, "face_offsets", m.face_offsets)?;
    put(&d, "face_connectivity", m.face_connectivity)?;
    put(&d, "face_cells", m.face_cells)?;
    put(&d, "face_neighbors", m.face_neighbors)?;
    put(&d, "face_areas", m.face_areas)?;
    put(&d, "cell_ids", m.cell_ids)?;
    put(&d, "cell_volumes", m.cell_volumes)?;
    put(&d, "cell_areas", m.cell_areas)?;
    put(&d, "cell_n_faces", m.cell_n_faces)?;
    put(&d, "cell_face_offsets", m.cell_face_offsets)?;
    d.set_item("n_keys", m.n_keys)?;
    d.set_item("max_weld_offset", m.max_weld_offset)?;
    d.set_item("builder_bytes", m.builder_bytes)?;
    Ok(d)
}

/// The output format named `name`, or chosen from the extension of `path`.
fn mesh_format(name: Option<&str>, path: &std::path::Path) -> vorocosm::Result<MeshFormat> {
    let n = match name {
        Some(n) => n.to_ascii_lowercase(),
        None => path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default(),
    };
    Ok(match n.as_str() {
        "vtk" => MeshFormat::Vtk,
        "vtu" => MeshFormat::Vtu,
        "vtu-ascii" => MeshFormat::VtuAscii,
        "vtu-zlib" => MeshFormat::VtuZlib,
        "vtp" => MeshFormat::Vtp,
        "vtp-ascii" => MeshFormat::VtpAscii,
        "vtp-zlib" => MeshFormat::VtpZlib,
        "ply" => MeshFormat::PlyBinary,
        "ply-ascii" => MeshFormat::PlyAscii,
        "obj" => MeshFormat::Obj,
        _ => {
            return Err(Error::param(
                "format",
                match name {
                    Some(f) => format!("unknown mesh format '{f}' (vtk, vtu, vtu-ascii, vtu-zlib, vtp, vtp-ascii, vtp-zlib, ply, ply-ascii, obj)"),
                    None => format!(
                        "cannot tell the format from the name {} (use .vtk, .vtu, .vtp, .ply or .obj, or give format=)",
                        path.display()
                    ),
                },
            ))
        }
    })
}

/// A 1-D array's elements as `u32` indices, each in `0..bound` (or any `u32` without a bound).
fn indices(a: &PyReadonlyArray1<'_, i64>, what: &str, bound: Option<usize>) -> PyResult<Vec<u32>> {
    let s = a
        .as_slice()
        .map_err(|_| value_error(format!("{what} must be contiguous")))?;
    let end = bound.map_or(1u64 << 32, |b| b as u64);
    s.iter()
        .map(|&i| {
            if i >= 0 && (i as u64) < end {
                Ok(i as u32)
            } else {
                Err(value_error(format!("{what}: index {i} out of range")))
            }
        })
        .collect()
}

/// CSR offsets: start at 0, non-decreasing, end at `total`, `rows + 1` entries.
fn check_offsets(o: &[u32], rows: usize, total: usize, what: &str) -> PyResult<()> {
    let ok = o.len() == rows + 1
        && o.first() == Some(&0)
        && o.last().map(|&l| l as usize) == Some(total)
        && o.windows(2).all(|w| w[0] <= w[1]);
    if ok {
        Ok(())
    } else {
        Err(value_error(format!(
            "{what} must have {} non-decreasing entries from 0 to {total}",
            rows + 1
        )))
    }
}

/// Writes a mesh given by the arrays of `vorocosm.Mesh` (checked for consistency first).
#[pyfunction]
#[pyo3(signature = (path, format, points, face_offsets, face_connectivity, face_cells, face_neighbors, face_areas, cell_ids, cell_volumes, cell_areas, cell_n_faces, cell_face_offsets, faces_only, lo, hi, periodic, amplify))]
#[allow(clippy::too_many_arguments)]
pub fn _write_mesh<'py>(
    py: Python<'py>,
    path: PathBuf,
    format: Option<&str>,
    points: PyReadonlyArray2<'py, f64>,
    face_offsets: PyReadonlyArray1<'py, i64>,
    face_connectivity: PyReadonlyArray1<'py, i64>,
    face_cells: PyReadonlyArray1<'py, i64>,
    face_neighbors: PyReadonlyArray1<'py, i64>,
    face_areas: PyReadonlyArray1<'py, f64>,
    cell_ids: PyReadonlyArray1<'py, i64>,
    cell_volumes: PyReadonlyArray1<'py, f64>,
    cell_areas: PyReadonlyArray1<'py, f64>,
    cell_n_faces: PyReadonlyArray1<'py, i32>,
    cell_face_offsets: PyReadonlyArray1<'py, i64>,
    faces_only: bool,
    lo: [f64; 3],
    hi: [f64; 3],
    periodic: bool,
    amplify: Option<(f64, String)>,
) -> PyResult<()> {
    let fmt = mesh_format(format, &path).map_err(to_py)?;
    let pts: Vec<Vec3> = points_slice(&points)?.to_vec();
    let n_faces = face_cells.len();
    let face_start = indices(&face_offsets, "face_offsets", None)?;
    let face_verts = indices(&face_connectivity, "face_connectivity", Some(pts.len()))?;
    check_offsets(&face_start, n_faces, face_verts.len(), "face_offsets")?;
    let cell_start = indices(&cell_face_offsets, "cell_face_offsets", None)?;
    let n_cells = cell_ids.len();
    check_offsets(&cell_start, n_cells, n_faces, "cell_face_offsets")?;
    let f64s = |a: &PyReadonlyArray1<'_, f64>, what: &str, n: usize| -> PyResult<Vec<f64>> {
        let s = a
            .as_slice()
            .map_err(|_| value_error(format!("{what} must be contiguous")))?;
        if s.len() != n {
            return Err(value_error(format!(
                "{what} has {} entries, expected {n}",
                s.len()
            )));
        }
        Ok(s.to_vec())
    };
    let face_area = f64s(&face_areas, "face_areas", n_faces)?;
    let volumes = f64s(&cell_volumes, "cell_volumes", n_cells)?;
    let areas = f64s(&cell_areas, "cell_areas", n_cells)?;
    let nb = face_neighbors
        .as_slice()
        .map_err(|_| value_error("face_neighbors must be contiguous"))?;
    let nf = cell_n_faces
        .as_slice()
        .map_err(|_| value_error("cell_n_faces must be contiguous"))?;
    if nb.len() != n_faces || nf.len() != n_cells {
        return Err(value_error(
            "face_neighbors and cell_n_faces must match the faces and cells",
        ));
    }
    let ids = indices(&cell_ids, "cell_ids", None)?;
    if n_cells == 0 {
        return Err(value_error("the mesh has no cell (nothing to write)"));
    }
    let mesh = Mesh {
        faces_only,
        periodic,
        points: pts,
        face_start,
        face_verts,
        face_cell: indices(&face_cells, "face_cells", None)?,
        face_neighbor: nb.to_vec(),
        face_area,
        cells: (0..n_cells)
            .map(|c| MeshCell {
                id: ids[c],
                volume: volumes[c],
                area: areas[c],
                n_faces: nf[c].max(0) as u32,
            })
            .collect(),
        cell_face_start: cell_start,
        ..Mesh::default()
    };
    let dom = DomainArgs::from_py(lo, hi, periodic, amplify)?;
    let meta = Metadata::new()
        .domain(&dom.base())
        .amplify(dom.amplify_factor())
        .with("interface", "python");
    let meta = match dom.amplify {
        Some(a) => meta.with("amplify_of", a.of.name()),
        None => meta,
    };
    py.detach(|| write_mesh_with(&path, &mesh, fmt, &meta))
        .map_err(to_py)
}
