//! Plane normals of any magnitude (issue 17): `Plane::new` rescales by a power of two, so a plane
//! given as `1e300·(n, d)` or `1e-300·(n, d)` is the same plane — same polygons, same exact
//! topology, same areas — as `(n, d)`.

use vorocosm::prelude::*;
use vorocosm::sections::plane::{section_planes, Plane, SectionPolygon};

fn sections(t: &Tessellation, n: [f64; 3], d: f64) -> Vec<SectionPolygon> {
    section_planes(t, &[Plane::new(n, d).unwrap()]).unwrap()
}

fn total(p: &[SectionPolygon]) -> f64 {
    p.iter().map(|x| x.area).sum()
}

#[test]
fn x_equals_half_at_every_scale() {
    // The cases: 1e300 gave area 0, 1e-300 no polygon, 1e-160 an area of 1.0000056.
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(300, &d.bounds, 5).unwrap(), d).unwrap();
    let base = sections(&t, [1.0, 0.0, 0.0], 0.5);
    assert!((total(&base) - 1.0).abs() < 1e-14);
    // (Not below ~1e-308: there `0.5 * s` is itself rounded, a different plane.)
    for s in [1e300, 1e160, 1e-160, 1e-300, 1e-307] {
        let p = sections(&t, [s, 0.0, 0.0], 0.5 * s);
        assert_eq!(p.len(), base.len(), "scale {s:e}");
        assert!(
            (total(&p) - 1.0).abs() < 1e-14,
            "scale {s:e}: {}",
            total(&p)
        );
        for (a, b) in p.iter().zip(&base) {
            assert_eq!((a.cell, a.n_sides), (b.cell, b.n_sides));
            assert!(
                (a.area - b.area).abs() < 1e-15,
                "{s:e}: {} vs {}",
                a.area,
                b.area
            );
        }
    }
}

#[test]
fn oblique_and_degenerate_planes_at_every_scale() {
    // An oblique plane, and a plane exactly along lattice faces (exact topology: each face once).
    let d = Domain::cube(1.0);
    let t = Tessellation::lattice(Lattice::Sc, 4, d).unwrap();
    for (n, dd, want) in [([0.0, 0.0, 1.0], 0.5, 16usize), ([1.0, 1.0, 0.0], 1.0, 0)] {
        let base = sections(&t, n, dd);
        if want > 0 {
            assert_eq!(base.len(), want);
        }
        for s in [1e300, 1e-300, 3e-200, 7e250] {
            let ns = [n[0] * s, n[1] * s, n[2] * s];
            let p = sections(&t, ns, dd * s);
            assert_eq!(p.len(), base.len(), "{n:?} scale {s:e}");
            assert!((total(&p) - total(&base)).abs() < 1e-14);
        }
    }
}

#[test]
fn rescaling_is_exact_and_refuses_impossible_planes() {
    for s in [1e300, 1e-300, 1e-320, 1e160, 1e-160, 3.0, 0.1] {
        let p = Plane::new([s, -2.0 * s, 0.5 * s], 0.25 * s).unwrap();
        let m = p.n.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if s == 3.0 || s == 0.1 {
            assert_eq!(p.n, [s, -2.0 * s, 0.5 * s], "ordinary normals are kept");
        } else {
            assert!((1.0..2.0).contains(&m), "{s:e}: {m}");
        }
        // The plane through (0.25, 0, 0) stays through it.
        assert_eq!(p.signed_distance(&[0.25, 0.0, 0.0]), 0.0);
        let u = p.unit_normal();
        assert!(((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) - 1.0).abs() < 1e-15);
    }
    // The literal (unnormalised) form gets the same unit normal.
    let lit = Plane {
        n: [1e300, 0.0, 0.0],
        d: 5e299,
    };
    assert_eq!(lit.unit_normal(), [1.0, 0.0, 0.0]);
    assert_eq!(lit.signed_distance(&[0.75, 0.0, 0.0]), 0.25);
    assert!(Plane::new([1e-300, 0.0, 0.0], 1e300).is_err());
    assert!(Plane::new([0.0; 3], 1.0).is_err());
}

#[test]
fn wedge_directions_of_any_magnitude() {
    use vorocosm::sections::wedge::Wedge;
    let o = [0.5, 0.5, 0.5];
    let h = std::f64::consts::FRAC_PI_2;
    let base = Wedge::about_axis(o, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 0.1, h).unwrap();
    for (sa, sr) in [(1e300, 1e-300), (1e-300, 1e300), (1e-160, 1e160)] {
        let w = Wedge::about_axis(o, [0.0, 0.0, sa], [sr, 0.0, 0.0], 0.1, h).unwrap();
        for (p, q) in w.planes.iter().zip(&base.planes) {
            let (u, v) = (p.unit_normal(), q.unit_normal());
            assert!(
                (0..3).all(|k| (u[k] - v[k]).abs() < 1e-15),
                "{sa:e}: {u:?} vs {v:?}"
            );
        }
        for x in [
            [0.9, 0.6, 0.1],
            [0.6, 0.9, 0.5],
            [0.2, 0.6, 0.5],
            [0.9, 0.4, 0.5],
        ] {
            assert_eq!(w.contains(&x), base.contains(&x));
        }
    }
}

#[test]
fn command_line_planes_of_any_magnitude() {
    // The commands: total area 1 for the plane x = 1/2 however its numbers are scaled.
    for p in [
        "1,0,0,0.5",
        "1e300,0,0,5e299",
        "1e-300,0,0,5e-301",
        "1e-160,0,0,5e-161",
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_vorocosm"))
            .args([
                "section",
                "--poisson",
                "300",
                "--side",
                "1",
                "--plane",
                p,
                "--summary",
            ])
            .output()
            .unwrap();
        assert!(out.status.success(), "{p}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let a = v["total_area_all"].as_f64().unwrap();
        assert!((a - 1.0).abs() < 1e-14, "{p}: {a}");
    }
}
