//! A screenshot-style render of a [`Mesh`]: orthographic projection, the painter's algorithm
//! (faces sorted back to front by mean depth), flat Lambert shading, one colour per cell and dark
//! edges. Meant for documentation figures and quick looks, not as a viewer: use ParaView on the
//! VTK output for that.
//!
//! In polyhedra mode the faces pointing away from the viewer are culled (they are outward
//! oriented); in face mode nothing is culled and faces are shaded by `|n·view|`.
//!
//! The painter's algorithm is exact only where the drawn faces cannot overlap wrongly: a single
//! convex polyhedron, or the box's outer surface. For the documentation figures use
//! [`View::walls_only`]: the wall faces of the tessellation (the cells' traces on the box), with
//! back faces culled — the three visible sides of the box never overlap, so the picture has no
//! depth-sort errors. Interior faces of many cells need a z-buffer (ParaView).

use crate::error::{Error, Result};
use crate::io::mesh::Mesh;
use plotters::prelude::*;
use std::path::Path;

/// Viewing parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Azimuth of the viewer around +z, degrees from +x.
    pub azimuth_deg: f64,
    /// Elevation of the viewer above the xy plane, degrees.
    pub elevation_deg: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Margin around the projected mesh, pixels (the title, if any, is drawn in the top margin).
    pub margin: u32,
    /// Draw only the wall faces (neighbor < 0) that face the viewer: an exact picture of the
    /// tessellation's trace on the box (see the module docs).
    pub walls_only: bool,
}

impl Default for View {
    fn default() -> Self {
        View {
            azimuth_deg: 35.0,
            elevation_deg: 25.0,
            width: 800,
            height: 700,
            margin: 40,
            walls_only: false,
        }
    }
}

/// The orthographic camera of a [`View`] fitted to a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Screen-right unit vector.
    pub right: [f64; 3],
    /// Screen-up unit vector.
    pub up: [f64; 3],
    /// Unit vector towards the viewer.
    pub toward: [f64; 3],
    /// Pixels per unit length.
    pub scale: f64,
    /// Projected coordinates of the image centre.
    pub center: [f64; 2],
    /// Image size.
    pub size: (u32, u32),
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Camera {
    /// Fits the view to the mesh's points.
    pub fn fit(mesh: &Mesh, v: &View) -> Camera {
        let (az, el) = (v.azimuth_deg.to_radians(), v.elevation_deg.to_radians());
        let toward = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
        let right = [-az.sin(), az.cos(), 0.0];
        let up = [-el.sin() * az.cos(), -el.sin() * az.sin(), el.cos()];
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &mesh.points {
            let q = [dot(p, &right), dot(p, &up)];
            for k in 0..2 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        if mesh.points.is_empty() {
            lo = [0.0; 2];
            hi = [1.0; 2];
        }
        let m = 2.0 * v.margin as f64;
        let sx = (v.width as f64 - m).max(1.0) / (hi[0] - lo[0]).max(f64::MIN_POSITIVE);
        let sy = (v.height as f64 - m).max(1.0) / (hi[1] - lo[1]).max(f64::MIN_POSITIVE);
        Camera {
            right,
            up,
            toward,
            scale: sx.min(sy),
            center: [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])],
            size: (v.width, v.height),
        }
    }

    /// Pixel coordinates of a point.
    pub fn pixel(&self, p: &[f64; 3]) -> (i32, i32) {
        let x = (dot(p, &self.right) - self.center[0]) * self.scale + 0.5 * self.size.0 as f64;
        let y = 0.5 * self.size.1 as f64 - (dot(p, &self.up) - self.center[1]) * self.scale;
        (x.round() as i32, y.round() as i32)
    }
}

/// A distinct, fairly light colour for a cell id.
fn cell_color(id: u32) -> (f64, f64, f64) {
    // Golden-ratio hue sequence; saturation and value fixed.
    let h = (id as f64 * 0.618_033_988_749_895).fract() * 6.0;
    let (s, v) = (0.45, 0.95);
    let c = v * s;
    let x = c * (1.0 - ((h % 2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    (r + m, g + m, b + m)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    mesh: &Mesh,
    cam: &Camera,
    title: Option<&str>,
    walls_only: bool,
) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    // Light from the upper left, in front.
    let l = {
        let v = [
            cam.toward[0] + 0.5 * cam.up[0] - 0.4 * cam.right[0],
            cam.toward[1] + 0.5 * cam.up[1] - 0.4 * cam.right[1],
            cam.toward[2] + 0.5 * cam.up[2] - 0.4 * cam.right[2],
        ];
        let n = dot(&v, &v).sqrt();
        [v[0] / n, v[1] / n, v[2] / n]
    };
    let mut order: Vec<(f64, usize, f64)> = Vec::with_capacity(mesh.n_faces());
    for f in 0..mesh.n_faces() {
        if walls_only && mesh.face_neighbor[f] >= 0 {
            continue;
        }
        let pts: Vec<[f64; 3]> = mesh
            .face(f)
            .iter()
            .map(|&i| mesh.points[i as usize])
            .collect();
        let a = crate::geom::polygon_area_vector(&pts);
        let an = dot(&a, &a).sqrt();
        if an == 0.0 {
            continue;
        }
        let n = [a[0] / an, a[1] / an, a[2] / an];
        let facing = dot(&n, &cam.toward);
        if (walls_only || !mesh.faces_only) && facing <= 0.0 {
            continue;
        }
        let depth = pts.iter().map(|p| dot(p, &cam.toward)).sum::<f64>() / pts.len() as f64;
        let shade = 0.35 + 0.65 * dot(&n, &l).abs();
        order.push((depth, f, shade));
    }
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let edge = RGBColor(40, 40, 40);
    for &(_, f, shade) in &order {
        let px: Vec<(i32, i32)> = mesh
            .face(f)
            .iter()
            .map(|&i| cam.pixel(&mesh.points[i as usize]))
            .collect();
        let (r, g, b) = cell_color(mesh.face_cell[f]);
        let c = RGBColor(
            (255.0 * r * shade).round() as u8,
            (255.0 * g * shade).round() as u8,
            (255.0 * b * shade).round() as u8,
        );
        root.draw(&Polygon::new(px.clone(), c.filled()))
            .map_err(|e| e.to_string())?;
        let mut closed = px;
        closed.push(closed[0]);
        root.draw(&PathElement::new(closed, edge.stroke_width(1)))
            .map_err(|e| e.to_string())?;
    }
    if let Some(t) = title {
        root.draw(&Text::new(
            t.to_string(),
            (10, 10),
            ("sans-serif", 18).into_font().color(&BLACK),
        ))
        .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Renders `mesh` into an RGB buffer (`width × height × 3` bytes) and returns it with the camera.
///
/// # Errors
/// [`Error::Numerical`] if plotters fails to draw.
pub fn render_mesh_rgb(mesh: &Mesh, view: &View, title: Option<&str>) -> Result<(Vec<u8>, Camera)> {
    super::register_fonts();
    let cam = Camera::fit(mesh, view);
    let mut buf = vec![0u8; view.width as usize * view.height as usize * 3];
    {
        let root =
            BitMapBackend::with_buffer(&mut buf, (view.width, view.height)).into_drawing_area();
        draw(root, mesh, &cam, title, view.walls_only)
            .map_err(|e| Error::Numerical(format!("render: {e}")))?;
    }
    Ok((buf, cam))
}

/// Renders `mesh` to a PNG file.
///
/// ```no_run
/// use vorocosm::prelude::*;
/// use vorocosm::io::mesh::{build_mesh, MeshSelection};
/// use vorocosm::plot::faces::{render_mesh_png, View};
/// let d = Domain::cube(1.0);
/// let t = Tessellation::new(SeedSet::poisson(60, &d.bounds, 1).unwrap(), d).unwrap();
/// let sel = MeshSelection::Sphere { center: [0.5; 3], radius: 0.3 };
/// let m = build_mesh(&t, &sel, false).unwrap();
/// render_mesh_png(std::path::Path::new("cells.png"), &m, &View::default(), Some("cells")).unwrap();
/// ```
///
/// # Errors
/// [`Error::Io`] if the file cannot be written.
pub fn render_mesh_png(path: &Path, mesh: &Mesh, view: &View, title: Option<&str>) -> Result<()> {
    super::register_fonts();
    let cam = Camera::fit(mesh, view);
    let root = BitMapBackend::new(path, (view.width, view.height)).into_drawing_area();
    draw(root, mesh, &cam, title, view.walls_only).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cells::{Domain, Tessellation};
    use crate::io::mesh::{build_mesh, MeshSelection};
    use crate::seeds::SeedSet;

    #[test]
    fn silhouette_of_the_unit_cube_has_the_projected_area() {
        // The orthographic shadow of the unit cube seen along the unit vector v has area
        // |vx| + |vy| + |vz| (the three visible faces). The render of the full tessellation must
        // cover that many pixels, up to the anti-aliasing of the outline.
        let d = Domain::cube(1.0);
        let t = Tessellation::new(SeedSet::poisson(40, &d.bounds, 3).unwrap(), d).unwrap();
        let m = build_mesh(&t, &MeshSelection::All, false).unwrap();
        let view = View {
            azimuth_deg: 30.0,
            elevation_deg: 20.0,
            width: 400,
            height: 400,
            margin: 30,
            walls_only: false,
        };
        let (buf, cam) = render_mesh_rgb(&m, &view, None).unwrap();
        let covered = buf
            .chunks(3)
            .filter(|p| p[0] != 255 || p[1] != 255 || p[2] != 255)
            .count() as f64;
        let v = cam.toward;
        let expected = (v[0].abs() + v[1].abs() + v[2].abs()) * cam.scale * cam.scale;
        // Outline: 6 projected edges, each at most √2 · scale pixels long, ±1 pixel wide.
        let tol = 6.0 * 2f64.sqrt() * cam.scale;
        eprintln!("covered {covered} expected {expected} tol {tol}");
        assert!(
            (covered - expected).abs() < tol,
            "covered {covered} px, expected {expected} ± {tol}"
        );
    }

    #[test]
    fn face_mode_renders_without_culling() {
        let d = Domain::cube(1.0);
        let t = Tessellation::new(SeedSet::poisson(20, &d.bounds, 1).unwrap(), d).unwrap();
        let m = build_mesh(&t, &MeshSelection::All, true).unwrap();
        let (buf, _) = render_mesh_rgb(&m, &View::default(), Some("faces")).unwrap();
        assert!(buf.chunks(3).any(|p| p != [255, 255, 255]));
    }
}
