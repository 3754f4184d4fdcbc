//! `sections`: exact plane sections (polygon table + vertices in CSR) and sphere sections
//! (regions with solid angles, optionally their boundary arcs).

use crate::common::{points_slice, put, put3, DomainArgs};
use crate::errors::value_error;
use crate::run::{run, Cancel};
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vorocosm::cells::Order;
use vorocosm::geom::Vec3;
use vorocosm::sections::plane::{analysis_box, random_triples, visit_sections_flat, Plane};
use vorocosm::sections::sphere::{visit_sphere_sections, Sphere};

/// Which planes.
enum PlaneSpec {
    /// Given as rows `nx, ny, nz, d` (`n·x = d`).
    Rows(Vec<[f64; 4]>),
    /// The paper's K random perpendicular triples, with their RNG seed.
    Triples(usize, u64),
}

/// The polygon table of plane sections.
#[derive(Debug, Default)]
struct PlaneArrays {
    planes: Vec<[f64; 4]>,
    plane: Vec<i32>,
    cell: Vec<i64>,
    shift: Vec<[i32; 3]>,
    area: Vec<f64>,
    perimeter: Vec<f64>,
    n_sides: Vec<i32>,
    boundary: Vec<bool>,
    vertex_offsets: Vec<i64>,
    vertices: Vec<Vec3>,
}

fn compute_planes(
    xyz: &[Vec3],
    dom: &DomainArgs,
    spec: &PlaneSpec,
    want_vertices: bool,
    cancel: &Cancel,
) -> vorocosm::Result<PlaneArrays> {
    let t = dom.tessellation(xyz)?;
    let planes: Vec<Plane> = match spec {
        PlaneSpec::Rows(rows) => rows
            .iter()
            .map(|r| Plane::new([r[0], r[1], r[2]], r[3]))
            .collect::<vorocosm::Result<_>>()?,
        PlaneSpec::Triples(k, seed) => random_triples(*k, &analysis_box(&t), *seed)?,
    };
    let mut a = PlaneArrays {
        planes: planes
            .iter()
            .map(|p| [p.n[0], p.n[1], p.n[2], p.d])
            .collect(),
        vertex_offsets: vec![0],
        ..PlaneArrays::default()
    };
    visit_sections_flat(&t, &planes, Order::Id, |cs| {
        cancel.check()?;
        for (m, verts, _) in cs.iter() {
            a.plane.push(m.plane as i32);
            a.cell.push(i64::from(m.cell));
            if dom.periodic {
                a.shift.push(m.shift);
            }
            a.area.push(m.area);
            a.perimeter.push(m.perimeter);
            a.n_sides.push(m.n_sides as i32);
            a.boundary.push(m.boundary);
            if want_vertices {
                a.vertices.extend_from_slice(verts);
                a.vertex_offsets.push(a.vertices.len() as i64);
            }
        }
        Ok(())
    })?;
    Ok(a)
}

/// The region table of sphere sections.
#[derive(Debug, Default)]
struct SphereArrays {
    sphere: Vec<i32>,
    cell: Vec<i64>,
    shift: Vec<[i32; 3]>,
    solid_angle: Vec<f64>,
    area: Vec<f64>,
    n_arcs: Vec<i32>,
    arc_offsets: Vec<i64>,
    arc_loop: Vec<i32>,
    arc_face: Vec<i64>,
    arc_center: Vec<Vec3>,
    arc_radius: Vec<f64>,
    arc_axis: Vec<Vec3>,
    arc_e1: Vec<Vec3>,
    arc_e2: Vec<Vec3>,
    arc_theta0: Vec<f64>,
    arc_span: Vec<f64>,
}

fn compute_spheres(
    xyz: &[Vec3],
    dom: &DomainArgs,
    rows: &[[f64; 4]],
    want_arcs: bool,
    cancel: &Cancel,
) -> vorocosm::Result<SphereArrays> {
    let t = dom.tessellation(xyz)?;
    let spheres: Vec<Sphere> = rows
        .iter()
        .map(|r| Sphere::new([r[0], r[1], r[2]], r[3]))
        .collect::<vorocosm::Result<_>>()?;
    let mut a = SphereArrays {
        arc_offsets: vec![0],
        ..SphereArrays::default()
    };
    visit_sphere_sections(&t, &spheres, Order::Id, |regs| {
        cancel.check()?;
        for r in regs {
            a.sphere.push(r.sphere as i32);
            a.cell.push(i64::from(r.cell));
            if dom.periodic {
                a.shift.push(r.shift);
            }
            a.solid_angle.push(r.solid_angle);
            a.area.push(r.area);
            a.n_arcs.push(r.n_arcs() as i32);
            if want_arcs {
                for (li, lp) in r.loops.iter().enumerate() {
                    for arc in lp {
                        a.arc_loop.push(li as i32);
                        a.arc_face.push(arc.face.0);
                        a.arc_center.push(arc.center);
                        a.arc_radius.push(arc.radius);
                        a.arc_axis.push(arc.axis);
                        a.arc_e1.push(arc.e1);
                        a.arc_e2.push(arc.e2);
                        a.arc_theta0.push(arc.theta0);
                        a.arc_span.push(arc.span);
                    }
                }
                a.arc_offsets.push(a.arc_loop.len() as i64);
            }
        }
        Ok(())
    })?;
    Ok(a)
}

/// Rows of a `(k, 4)` float64 array.
fn rows4(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<[f64; 4]>> {
    let s = a.shape();
    if s[1] != 4 {
        return Err(value_error(format!(
            "{what} must be a (k, 4) array, got shape ({}, {})",
            s[0], s[1]
        )));
    }
    let flat = a
        .as_slice()
        .map_err(|_| value_error(format!("{what} must be C-contiguous")))?;
    Ok(flat
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect())
}

/// The Python entry point of plane sections (the public wrapper is `vorocosm.sections`).
#[pyfunction]
#[pyo3(signature = (points, lo, hi, periodic, amplify, threads, planes, triples, plane_seed, vertices, lattice=None))]
#[allow(clippy::too_many_arguments)]
pub fn _plane_sections<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    lo: [f64; 3],
    hi: [f64; 3],
    periodic: bool,
    amplify: Option<(f64, String)>,
    threads: Option<usize>,
    planes: Option<PyReadonlyArray2<'py, f64>>,
    triples: Option<usize>,
    plane_seed: u64,
    vertices: bool,
    lattice: Option<(String, usize)>,
) -> PyResult<Bound<'py, PyDict>> {
    let xyz = points_slice(&points)?;
    let dom = DomainArgs::from_py(lo, hi, periodic, amplify)?.with_lattice(lattice)?;
    let spec = match (planes, triples) {
        (Some(p), None) => PlaneSpec::Rows(rows4(&p, "planes")?),
        (None, Some(k)) => PlaneSpec::Triples(k, plane_seed),
        _ => return Err(value_error("give exactly one of planes, triples")),
    };
    let a = run(py, threads, |c| {
        compute_planes(xyz, &dom, &spec, vertices, c)
    })?;
    let d = PyDict::new(py);
    dom.record(&d)?;
    let k = a.planes.len();
    let planes_flat: Vec<f64> = a.planes.into_iter().flatten().collect();
    d.set_item("planes", planes_flat.into_pyarray(py).reshape([k, 4])?)?;
    put(&d, "plane", a.plane)?;
    put(&d, "cell", a.cell)?;
    if periodic {
        put3(&d, "shift", a.shift)?;
    }
    put(&d, "area", a.area)?;
    put(&d, "perimeter", a.perimeter)?;
    put(&d, "n_sides", a.n_sides)?;
    put(&d, "boundary", a.boundary)?;
    if vertices {
        put(&d, "vertex_offsets", a.vertex_offsets)?;
        put3(&d, "vertices", a.vertices)?;
    }
    Ok(d)
}

/// The Python entry point of sphere sections (the public wrapper is `vorocosm.sections`).
#[pyfunction]
#[pyo3(signature = (points, lo, hi, periodic, amplify, threads, spheres, arcs, lattice=None))]
#[allow(clippy::too_many_arguments)]
pub fn _sphere_sections<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    lo: [f64; 3],
    hi: [f64; 3],
    periodic: bool,
    amplify: Option<(f64, String)>,
    threads: Option<usize>,
    spheres: PyReadonlyArray2<'py, f64>,
    arcs: bool,
    lattice: Option<(String, usize)>,
) -> PyResult<Bound<'py, PyDict>> {
    let xyz = points_slice(&points)?;
    let dom = DomainArgs::from_py(lo, hi, periodic, amplify)?.with_lattice(lattice)?;
    let rows = rows4(&spheres, "spheres")?;
    let a = run(py, threads, |c| compute_spheres(xyz, &dom, &rows, arcs, c))?;
    let d = PyDict::new(py);
    dom.record(&d)?;
    put(&d, "sphere", a.sphere)?;
    put(&d, "cell", a.cell)?;
    if periodic {
        put3(&d, "shift", a.shift)?;
    }
    put(&d, "solid_angle", a.solid_angle)?;
    put(&d, "area", a.area)?;
    put(&d, "n_arcs", a.n_arcs)?;
    if arcs {
        put(&d, "arc_offsets", a.arc_offsets)?;
        put(&d, "arc_loop", a.arc_loop)?;
        put(&d, "arc_face", a.arc_face)?;
        put3(&d, "arc_center", a.arc_center)?;
        put(&d, "arc_radius", a.arc_radius)?;
        put3(&d, "arc_axis", a.arc_axis)?;
        put3(&d, "arc_e1", a.arc_e1)?;
        put3(&d, "arc_e2", a.arc_e2)?;
        put(&d, "arc_theta0", a.arc_theta0)?;
        put(&d, "arc_span", a.arc_span)?;
    }
    Ok(d)
}
