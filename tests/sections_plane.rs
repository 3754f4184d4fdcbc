//! Plane sections: tiling of plane ∩ box, lattice polygons, degenerate planes, shared edges,
//! the mean number of sides.

use vorocosm::prelude::*;
use vorocosm::sections::plane::{
    random_triples, section_planes, Plane, SectionSummary, SummaryAcc,
};
use vorocosm::sections::SectionPolygon;

/// Area of plane ∩ box by an independent route: the intersection points of the plane with the
/// 12 box edges, sorted by angle about their mean, fan area.
fn box_section_area(n: [f64; 3], d: f64, lo: [f64; 3], hi: [f64; 3]) -> f64 {
    let mut pts: Vec<[f64; 3]> = Vec::new();
    for axis in 0..3 {
        let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
        for &u in &[lo[a1], hi[a1]] {
            for &v in &[lo[a2], hi[a2]] {
                let mut p = [0.0; 3];
                p[a1] = u;
                p[a2] = v;
                if n[axis] == 0.0 {
                    continue;
                }
                let x = (d - n[a1] * u - n[a2] * v) / n[axis];
                if x >= lo[axis] && x <= hi[axis] {
                    p[axis] = x;
                    pts.push(p);
                }
            }
        }
    }
    let m = pts.len() as f64;
    let c: [f64; 3] = std::array::from_fn(|k| pts.iter().map(|p| p[k]).sum::<f64>() / m);
    let nn = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let u = [n[0] / nn, n[1] / nn, n[2] / nn];
    let a = if u[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = cross(a, u);
    let l = (e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]).sqrt();
    let e1 = [e1[0] / l, e1[1] / l, e1[2] / l];
    let e2 = cross(u, e1);
    let mut q: Vec<(f64, [f64; 2])> = pts
        .iter()
        .map(|p| {
            let r = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
            let x = r[0] * e1[0] + r[1] * e1[1] + r[2] * e1[2];
            let y = r[0] * e2[0] + r[1] * e2[1] + r[2] * e2[2];
            (y.atan2(x), [x, y])
        })
        .collect();
    q.sort_by(|a, b| a.0.total_cmp(&b.0));
    let k = q.len();
    (0..k)
        .map(|i| {
            let (a, b) = (q[i].1, q[(i + 1) % k].1);
            0.5 * (a[0] * b[1] - a[1] * b[0])
        })
        .sum()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn plane_area(polys: &[SectionPolygon], plane: usize) -> f64 {
    polys
        .iter()
        .filter(|p| p.plane == plane)
        .map(|p| p.area)
        .sum()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn oblique_planes() -> Vec<Plane> {
    vec![
        Plane::new([0.0, 0.0, 1.0], 0.37).unwrap(),
        Plane::new([1.0, 0.0, 0.0], 0.81).unwrap(),
        Plane::new([0.3, -0.7, 0.2], -0.11).unwrap(),
        Plane::new([1.0, 1.0, 1.0], 1.3).unwrap(),
        Plane::new([0.2, 0.9, -0.4], 0.35).unwrap(),
        Plane::new([1.0, 1.0, 0.0], 1.0).unwrap(),
    ]
}

#[test]
fn walls_areas_sum_to_plane_box_area() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(600, &d.bounds, 11).unwrap(), d).unwrap();
    let planes = oblique_planes();
    let polys = section_planes(&t, &planes).unwrap();
    for (i, p) in planes.iter().enumerate() {
        let want = box_section_area(p.n, p.d, [0.0; 3], [1.0; 3]);
        let got = plane_area(&polys, i);
        assert!(rel(got, want) < 1e-12, "plane {i}: {got} vs {want}");
    }
    for p in &polys {
        assert!(p.n_sides >= 3 && p.area > 0.0 && p.perimeter > 0.0);
        assert_eq!(p.vertices.len(), p.n_sides);
        let c = t.cell(p.cell).unwrap();
        assert_eq!(p.boundary, c.touches_wall);
    }
}

#[test]
fn periodic_areas_sum_to_plane_box_area() {
    let d = Domain::periodic([0.0; 3], [1.0, 1.5, 0.8]);
    let t = Tessellation::new(SeedSet::poisson(500, &d.bounds, 5).unwrap(), d).unwrap();
    let planes = vec![
        Plane::axis(2, 0.3).unwrap(),
        Plane::axis(0, 0.05).unwrap(),
        Plane::axis(1, 1.2).unwrap(),
        Plane::new([0.3, -0.7, 0.2], -0.3).unwrap(),
        Plane::new([1.0, 1.0, 1.0], 1.6).unwrap(),
    ];
    let polys = section_planes(&t, &planes).unwrap();
    let area_axis = [1.0 * 1.5, 1.5 * 0.8, 1.0 * 0.8];
    for (i, want) in [(0, area_axis[0]), (1, area_axis[1]), (2, area_axis[2])] {
        let got = plane_area(&polys, i);
        assert!(rel(got, want) < 1e-12, "axis plane {i}: {got} vs {want}");
        assert!(polys.iter().filter(|p| p.plane == i).all(|p| !p.boundary));
    }
    for (i, p) in planes.iter().enumerate().skip(3) {
        let want = box_section_area(p.n, p.d, [0.0; 3], [1.0, 1.5, 0.8]);
        let got = plane_area(&polys, i);
        assert!(rel(got, want) < 1e-12, "oblique plane {i}: {got} vs {want}");
        let clipped = polys.iter().filter(|q| q.plane == i && q.boundary).count();
        assert!(clipped > 0);
    }
}

#[test]
fn periodic_axis_plane_is_a_torus_tiling_with_mean_six_sides() {
    // On a torus with trivalent vertices Euler gives exactly Σ sides = 6 F.
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let t = Tessellation::new(SeedSet::poisson(3000, &d.bounds, 8).unwrap(), d).unwrap();
    let polys = section_planes(&t, &[Plane::axis(2, 0.43).unwrap()]).unwrap();
    let sides: usize = polys.iter().map(|p| p.n_sides).sum();
    assert!(polys.len() > 100);
    assert_eq!(sides, 6 * polys.len());
}

fn cubic(k: usize, periodic: bool) -> (Tessellation, f64) {
    let d = if periodic {
        Domain::periodic([0.0; 3], [1.0; 3])
    } else {
        Domain::cube(1.0)
    };
    let s = SeedSet::lattice(Lattice::Sc, k, &d.bounds).unwrap();
    (Tessellation::new(s, d).unwrap(), 1.0 / k as f64)
}

#[test]
fn cubic_lattice_gives_squares() {
    for periodic in [false, true] {
        let (t, h) = cubic(4, periodic);
        // Through the seeds (half-spacing from the faces) and exactly along faces.
        for z in [0.5 * h, 0.25 + 0.5 * h, 2.0 * h] {
            let polys = section_planes(&t, &[Plane::axis(2, z).unwrap()]).unwrap();
            assert_eq!(polys.len(), 16, "z = {z}");
            for p in &polys {
                assert_eq!(p.n_sides, 4);
                assert!(rel(p.area, h * h) < 1e-12);
                assert!(rel(p.perimeter, 4.0 * h) < 1e-12);
            }
            assert!(rel(plane_area(&polys, 0), 1.0) < 1e-12);
        }
    }
}

#[test]
fn bcc_cut_along_111_through_a_seed_gives_regular_hexagons() {
    // Truncated octahedron of the BCC lattice with cubic spacing h, cut through its centre
    // perpendicular to (1,1,1): {|x|,|y|,|z| ≤ 3h/8} in the plane — a regular hexagon with
    // circumradius 3√2h/8, area 27√3h²/64.
    let d = Domain::cube(1.0);
    let k = 8;
    let h = 1.0 / k as f64;
    let s = SeedSet::lattice(Lattice::Bcc, k, &d.bounds).unwrap();
    let seeds = s.xyz.clone();
    let t = Tessellation::new(s, d).unwrap();
    let c = [3.25 * h; 3];
    let dd = c[0] + c[1] + c[2];
    let polys = section_planes(&t, &[Plane::new([1.0, 1.0, 1.0], dd).unwrap()]).unwrap();
    let want_area = 27.0 * 3f64.sqrt() * h * h / 64.0;
    let side = 3.0 * 2f64.sqrt() * h / 8.0;
    let mut n_hex = 0;
    for p in &polys {
        let sd = seeds[p.cell as usize];
        if sd[0] + sd[1] + sd[2] == dd && !t.cell(p.cell).unwrap().touches_wall {
            n_hex += 1;
            assert_eq!(p.n_sides, 6);
            assert!(rel(p.area, want_area) < 1e-12);
            for i in 0..6 {
                let a = p.vertices[i];
                let b = p.vertices[(i + 1) % 6];
                let l =
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
                assert!(rel(l, side) < 1e-12);
            }
        }
    }
    assert!(n_hex >= 3, "{n_hex} interior cells on the plane");
    let want = box_section_area([1.0; 3], dd, [0.0; 3], [1.0; 3]);
    assert!(rel(plane_area(&polys, 0), want) < 1e-12);
}

#[test]
fn degenerate_planes_still_tile() {
    // Planes through many vertices, along faces and along edges of lattice cells.
    for kind in [Lattice::Sc, Lattice::Bcc, Lattice::Fcc] {
        for periodic in [false, true] {
            let d = if periodic {
                Domain::periodic([0.0; 3], [1.0; 3])
            } else {
                Domain::cube(1.0)
            };
            let s = SeedSet::lattice(kind, 4, &d.bounds).unwrap();
            let t = Tessellation::new(s, d).unwrap();
            let planes = vec![
                Plane::axis(0, 0.25).unwrap(),               // faces (sc), vertices
                Plane::axis(1, 0.5).unwrap(),                // faces / through seeds
                Plane::new([1.0, 1.0, 1.0], 1.5).unwrap(),   // many vertices
                Plane::new([1.0, -1.0, 0.0], 0.0).unwrap(),  // along edges (x = y)
                Plane::new([1.0, 1.0, 0.0], 1.0).unwrap(),   // along edges
                Plane::new([0.0, 1.0, 1.0], 0.75).unwrap(),  // along edges
                Plane::new([1.0, 2.0, 0.0], 1.125).unwrap(), // through vertices
            ];
            let polys = section_planes(&t, &planes).unwrap();
            for (i, p) in planes.iter().enumerate() {
                let want = box_section_area(p.n, p.d, [0.0; 3], [1.0; 3]);
                let got = plane_area(&polys, i);
                assert!(
                    rel(got, want) < 1e-12,
                    "{kind:?} periodic={periodic} plane {i}: {got} vs {want}"
                );
            }
            for p in &polys {
                // No degenerate slivers: exact merging of coincident points.
                let n = p.vertices.len();
                for i in 0..n {
                    assert_ne!(p.vertices[i], p.vertices[(i + 1) % n]);
                }
            }
        }
    }
}

#[test]
fn adjacent_polygons_share_edges_exactly() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(400, &d.bounds, 21).unwrap(), d).unwrap();
    let planes = oblique_planes();
    let polys = section_planes(&t, &planes).unwrap();
    for ip in 0..planes.len() {
        let mut edges: Vec<([u64; 3], [u64; 3])> = Vec::new();
        let bits = |v: &[f64; 3]| [v[0].to_bits(), v[1].to_bits(), v[2].to_bits()];
        use vorocosm::sections::plane::PointTag;
        // The side from point i to i+1 lies in the face common to both tags.
        let wall_side = |a: &PointTag, b: &PointTag| match (a, b) {
            (PointTag::Edge(_, f), PointTag::Edge(g, _)) => f == g && f.0 < 0,
            _ => false,
        };
        let mut interior = 0;
        for p in polys.iter().filter(|p| p.plane == ip) {
            let n = p.vertices.len();
            for i in 0..n {
                let (a, b) = (&p.vertices[i], &p.vertices[(i + 1) % n]);
                // Sides along the box boundary have no twin (also when the plane contains a
                // box edge: points tagged as cell vertices on the plane).
                let on_face = (0..3).any(|k| {
                    [0.0, 1.0]
                        .iter()
                        .any(|&w: &f64| (a[k] - w).abs() < 1e-15 && (b[k] - w).abs() < 1e-15)
                });
                if wall_side(&p.tags[i], &p.tags[(i + 1) % n]) || on_face {
                    continue;
                }
                interior += 1;
                edges.push((bits(a), bits(b)));
            }
        }
        edges.sort_unstable();
        for e in &edges {
            let f = |b: [u64; 3]| {
                [
                    f64::from_bits(b[0]),
                    f64::from_bits(b[1]),
                    f64::from_bits(b[2]),
                ]
            };
            assert!(
                edges.binary_search(&(e.1, e.0)).is_ok(),
                "plane {ip}: edge {:?} -> {:?} without its reversed twin",
                f(e.0),
                f(e.1)
            );
        }
        assert!(interior > 20);
    }
}

#[test]
fn mean_sides_of_poisson_sections_is_six() {
    // Walls with the amplify guard, 9 random planes (3 triples). All polygons of the cells of
    // inner-box seeds: a selection by seed position, unbiased for the polygon shape. (The
    // interior-only mean, which drops polygons crossing the inner box, favours small polygons
    // and comes out near 5.97 for large runs: an edge effect, not a property of V_p(2,3).)
    let inner = Domain::cube(1.0);
    let d = inner
        .with_amplify(vorocosm::cells::Amplify::side(1.2))
        .unwrap();
    let s = SeedSet::poisson(20_000, &d.bounds, 2026).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    let planes = random_triples(3, &inner.bounds, 99).unwrap();
    let polys = section_planes(&t, &planes).unwrap();
    let mut acc = SummaryAcc::default();
    let mut sides: Vec<f64> = Vec::new();
    let mut n_interior = 0;
    for p in &polys {
        acc.add(p);
        sides.push(p.n_sides as f64);
        assert!(!t.cell(p.cell).unwrap().touches_wall);
        if !p.boundary {
            n_interior += 1;
            assert!(p.vertices.iter().all(|v| inner.bounds.contains(v)));
        }
    }
    let s: SectionSummary = acc.summary();
    let n = sides.len() as f64;
    let mean = sides.iter().sum::<f64>() / n;
    let var = sides.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let se = (var / n).sqrt();
    assert_eq!(s.polygons, n_interior);
    assert_eq!(s.polygons_all, sides.len());
    assert!((s.mean_vertices_all - mean).abs() < 1e-12);
    assert!(
        (mean - 6.0).abs() < 3.0 * se,
        "mean sides {mean} ± {se} (n = {n})"
    );
    assert!(n > 3000.0);
}

#[test]
fn random_triples_are_orthonormal_and_deterministic() {
    let b = Aabb::new([0.0; 3], [2.0, 1.0, 3.0]);
    let p = random_triples(5, &b, 7).unwrap();
    assert_eq!(p.len(), 15);
    assert_eq!(p, random_triples(5, &b, 7).unwrap());
    assert_ne!(p, random_triples(5, &b, 8).unwrap());
    for tr in p.chunks(3) {
        for i in 0..3 {
            for j in 0..3 {
                let dd: f64 = (0..3).map(|k| tr[i].n[k] * tr[j].n[k]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((dd - want).abs() < 1e-14);
            }
        }
    }
    assert!(random_triples(0, &b, 7).is_err());
}

#[test]
fn bad_planes_are_rejected() {
    assert!(Plane::new([0.0; 3], 1.0).is_err());
    assert!(Plane::new([1.0, f64::NAN, 0.0], 1.0).is_err());
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(50, &d.bounds, 1).unwrap(), d).unwrap();
    assert!(section_planes(&t, &[Plane::axis(2, 1.5).unwrap()]).is_err());
    assert!(section_planes(&t, &[Plane::axis(2, 1.0).unwrap()]).is_err());
}
