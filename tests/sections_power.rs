//! The independent check: plane sections equal the 2D power diagram of the projected seeds
//! with weights −(distance to the plane)² (polygons and areas, relative 1e-10).

use vorocosm::prelude::*;
use vorocosm::sections::plane::{section_planes, Plane};
use vorocosm::sections::polygon::area2d;
use vorocosm::sections::power2d::{power_cells, project_seeds, PlaneFrame};

fn compare(
    polys: &[vorocosm::sections::SectionPolygon],
    ip: usize,
    frame: &PlaneFrame,
    cells: &[Vec<[f64; 2]>],
    owner: &[(u32, [i32; 3])],
    scale: f64,
) {
    let mut matched = 0;
    for (k, c) in cells.iter().enumerate() {
        let a2 = area2d(c).abs();
        let found: Vec<_> = polys
            .iter()
            .filter(|p| p.plane == ip && (p.cell, p.shift) == owner[k])
            .collect();
        if a2 < 1e-14 * scale * scale {
            assert!(found.iter().all(|p| p.area < 1e-10 * scale * scale));
            continue;
        }
        assert_eq!(found.len(), 1, "plane {ip}, site {k}: power area {a2}");
        let p = found[0];
        assert!(
            (p.area - a2).abs() < 1e-10 * a2,
            "plane {ip}: {} vs {a2}",
            p.area
        );
        assert_eq!(p.n_sides, c.len(), "plane {ip}, site {k}");
        for v in c {
            let x = frame.lift(v);
            let dmin = p
                .vertices
                .iter()
                .map(|w| (0..3).map(|j| (w[j] - x[j]).powi(2)).sum::<f64>().sqrt())
                .fold(f64::INFINITY, f64::min);
            assert!(dmin < 1e-10 * scale, "vertex off by {dmin}");
        }
        matched += 1;
    }
    let n_polys = polys.iter().filter(|p| p.plane == ip).count();
    assert_eq!(matched, n_polys, "plane {ip}");
    assert!(matched > 10);
}

#[test]
fn walls_sections_equal_power_diagram() {
    let d = Domain::cube(1.0);
    let s = SeedSet::poisson(250, &d.bounds, 77).unwrap();
    let seeds = s.xyz.clone();
    let t = Tessellation::new(s, d).unwrap();
    let planes = vec![
        Plane::axis(2, 0.41).unwrap(),
        Plane::new([0.3, -0.7, 0.2], -0.11).unwrap(),
        Plane::new([1.0, 1.0, 1.0], 1.7).unwrap(),
    ];
    let polys = section_planes(&t, &planes).unwrap();
    for (ip, pl) in planes.iter().enumerate() {
        let frame = PlaneFrame::new(pl);
        let window: Vec<[f64; 2]> = pl
            .box_polygon(&d.bounds)
            .iter()
            .map(|p| frame.project(p).0)
            .collect();
        assert!(area2d(&window) > 0.0);
        let (sites, w) = project_seeds(&frame, &seeds);
        let cells = power_cells(&sites, &w, &window);
        let owner: Vec<(u32, [i32; 3])> = (0..seeds.len() as u32).map(|i| (i, [0; 3])).collect();
        compare(&polys, ip, &frame, &cells, &owner, 1.0);
    }
}

#[test]
fn periodic_axis_sections_equal_power_diagram_of_images() {
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let s = SeedSet::poisson(120, &d.bounds, 5).unwrap();
    let seeds = s.xyz.clone();
    let t = Tessellation::new(s, d).unwrap();
    let pl = Plane::axis(2, 0.07).unwrap();
    let polys = section_planes(&t, &[pl]).unwrap();
    let frame = PlaneFrame::new(&pl);
    // All 27 images as sites; only the images shifted along z own polygons of the period
    // (the others are their x/y translates).
    let mut img = Vec::new();
    let mut owner = Vec::new();
    for sx in -1..=1 {
        for sy in -1..=1 {
            for sz in -1..=1 {
                for (i, p) in seeds.iter().enumerate() {
                    img.push([p[0] + sx as f64, p[1] + sy as f64, p[2] + sz as f64]);
                    owner.push(((i as u32), [sx, sy, sz]));
                }
            }
        }
    }
    let (sites, w) = project_seeds(&frame, &img);
    let big = [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]];
    let window: Vec<[f64; 2]> = big.to_vec();
    let cells = power_cells(&sites, &w, &window);
    // Keep the power cells of the z-images; compare with the section polygons.
    let keep: Vec<usize> = (0..img.len())
        .filter(|&k| owner[k].1[0] == 0 && owner[k].1[1] == 0)
        .collect();
    let cells_k: Vec<Vec<[f64; 2]>> = keep.iter().map(|&k| cells[k].clone()).collect();
    let owner_k: Vec<(u32, [i32; 3])> = keep.iter().map(|&k| owner[k]).collect();
    compare(&polys, 0, &frame, &cells_k, &owner_k, 1.0);
}
