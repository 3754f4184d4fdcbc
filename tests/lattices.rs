//! Lattices give the exact polyhedra at every `K` and side: cubes, truncated octahedra, rhombic
//! dodecahedra (periodic: against closed forms), and with walls the exact truncated pieces
//! (against an independent clipping oracle on the integer lattice); with tiny perturbations and
//! at any scale every invariant still holds.
//!
//! `Tessellation::lattice` tessellates the lattice in exact integer units and reports it in user
//! coordinates. A lattice read from coordinates (`SeedSet::lattice` + `Tessellation::new`, i.e.
//! a lattice in a file) is exactly degenerate only when its coordinates are exact binary numbers
//! (e.g. side 1 and K a power of two); with K = 3 the rounded FCC coordinates are a slightly
//! perturbed lattice, and the exact engine faithfully reports its tiny real faces
//! (`rounded_coordinates_are_a_perturbed_lattice`).
//!
//! The full sweep (K = 2…12, three sides, walls and periodic, every cell against the oracle) is
//! `#[ignore]`d: `cargo test --release --test lattices -- --ignored`.

use std::collections::HashSet;
use vorocosm::cells::validate::validate_tessellation;
use vorocosm::geom::predicates::exact_path_counters;
use vorocosm::prelude::*;
use vorocosm::seeds::ExactLattice;

type V3 = [f64; 3];

fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn face_sizes(c: &Cell) -> Vec<usize> {
    let mut v: Vec<usize> = (0..c.n_faces()).map(|f| c.face_vertices(f).len()).collect();
    v.sort_unstable();
    v
}

/// Seeds per lattice cell and the integer sub-lattice offsets (lattice cell = 4 units): an
/// independent statement of the lattices, not the library's tables.
fn sublattice(kind: Lattice) -> Vec<[i64; 3]> {
    match kind {
        Lattice::Sc => vec![[2, 2, 2]],
        Lattice::Bcc => vec![[1, 1, 1], [3, 3, 3]],
        Lattice::Fcc => vec![[1, 1, 1], [3, 3, 1], [3, 1, 3], [1, 3, 3]],
    }
}

/// Closed forms of the periodic cells for cube side `h`: (F, V, E, face sizes, volume, sorted
/// face areas).
fn closed_form(kind: Lattice, h: f64) -> (usize, usize, usize, Vec<usize>, f64, Vec<f64>) {
    match kind {
        Lattice::Sc => (6, 8, 12, vec![4; 6], h * h * h, vec![h * h; 6]),
        Lattice::Bcc => {
            // Truncated octahedron of edge h√2/4: 6 squares of h²/8, 8 hexagons of 3√3h²/16.
            let mut a = vec![h * h / 8.0; 6];
            a.extend(vec![3.0 * 3f64.sqrt() * h * h / 16.0; 8]);
            let mut s = vec![4; 6];
            s.extend(vec![6; 8]);
            (14, 24, 36, s, h * h * h / 2.0, a)
        }
        // Rhombic dodecahedron: 12 rhombi with diagonals h/√2 and h/2, area √2h²/8.
        Lattice::Fcc => (
            12,
            14,
            24,
            vec![4; 12],
            h * h * h / 4.0,
            vec![2f64.sqrt() * h * h / 8.0; 12],
        ),
    }
}

/// A convex polyhedron as a list of faces (plane id, vertex loop), clipped in `f64` with a
/// tolerance: exact enough for the integer lattice (vertices are rationals with small
/// denominators), and an algorithm independent of the engine's (no predicates, no dual form).
struct Soup {
    faces: Vec<(i64, Vec<V3>)>,
}

const TOL: f64 = 1e-7;

impl Soup {
    fn cube(m: f64) -> Soup {
        let c = |x: f64, y: f64, z: f64| [x * m, y * m, z * m];
        let faces = vec![
            (
                -1,
                vec![c(0., 0., 0.), c(0., 0., 1.), c(0., 1., 1.), c(0., 1., 0.)],
            ),
            (
                -2,
                vec![c(1., 0., 0.), c(1., 1., 0.), c(1., 1., 1.), c(1., 0., 1.)],
            ),
            (
                -3,
                vec![c(0., 0., 0.), c(1., 0., 0.), c(1., 0., 1.), c(0., 0., 1.)],
            ),
            (
                -4,
                vec![c(0., 1., 0.), c(0., 1., 1.), c(1., 1., 1.), c(1., 1., 0.)],
            ),
            (
                -5,
                vec![c(0., 0., 0.), c(0., 1., 0.), c(1., 1., 0.), c(1., 0., 0.)],
            ),
            (
                -6,
                vec![c(0., 0., 1.), c(1., 0., 1.), c(1., 1., 1.), c(0., 1., 1.)],
            ),
        ];
        Soup { faces }
    }

    /// Keeps `n·x ≤ d`.
    fn clip(&mut self, n: &V3, d: f64, id: i64) {
        let s = |v: &V3| dot(n, v) - d;
        if self.faces.iter().all(|f| f.1.iter().all(|v| s(v) <= TOL)) {
            return;
        }
        let mut cap: Vec<V3> = Vec::new();
        let mut out = Vec::new();
        for (fid, lp) in &self.faces {
            let mut q = Vec::new();
            for i in 0..lp.len() {
                let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
                let (sa, sb) = (s(&a), s(&b));
                if sa <= TOL {
                    q.push(a);
                    if sa.abs() <= TOL {
                        cap.push(a);
                    }
                }
                if (sa < -TOL && sb > TOL) || (sa > TOL && sb < -TOL) {
                    let t = sa / (sa - sb);
                    let x = [
                        a[0] + t * (b[0] - a[0]),
                        a[1] + t * (b[1] - a[1]),
                        a[2] + t * (b[2] - a[2]),
                    ];
                    q.push(x);
                    cap.push(x);
                }
            }
            let q = dedup_loop(q);
            if q.len() >= 3 {
                out.push((*fid, q));
            }
        }
        let mut pts: Vec<V3> = Vec::new();
        for p in cap {
            if !pts.iter().any(|x| close(x, &p)) {
                pts.push(p);
            }
        }
        if pts.len() >= 3 {
            let c = centroid(&pts);
            let (e1, e2) = basis(n);
            pts.sort_by(|a, b| {
                let (da, db) = (sub(a, &c), sub(b, &c));
                let ta = dot(&da, &e2).atan2(dot(&da, &e1));
                let tb = dot(&db, &e2).atan2(dot(&db, &e1));
                ta.total_cmp(&tb)
            });
            out.push((id, pts));
        }
        self.faces = out;
    }

    fn vertices(&self) -> Vec<V3> {
        let mut v: Vec<V3> = Vec::new();
        for (_, lp) in &self.faces {
            for p in lp {
                if !v.iter().any(|x| close(x, p)) {
                    v.push(*p);
                }
            }
        }
        v
    }

    fn radius(&self, p: &V3) -> f64 {
        self.faces
            .iter()
            .flat_map(|f| f.1.iter())
            .map(|v| dot(&sub(v, p), &sub(v, p)).sqrt())
            .fold(0.0, f64::max)
    }

    fn area(lp: &[V3]) -> f64 {
        let mut s = [0.0; 3];
        for i in 0..lp.len() {
            let c = cross(&lp[i], &lp[(i + 1) % lp.len()]);
            s = [s[0] + c[0], s[1] + c[1], s[2] + c[2]];
        }
        0.5 * dot(&s, &s).sqrt()
    }

    /// (F, V, E, volume, sorted face areas) of the polyhedron.
    fn numbers(&self, p: &V3) -> (usize, usize, usize, f64, Vec<f64>) {
        let v = self.vertices();
        let mut edges: HashSet<(usize, usize)> = HashSet::new();
        let idx = |x: &V3| v.iter().position(|y| close(x, y)).unwrap();
        let mut vol = 0.0;
        let mut areas = Vec::new();
        for (_, lp) in &self.faces {
            for i in 0..lp.len() {
                let (a, b) = (idx(&lp[i]), idx(&lp[(i + 1) % lp.len()]));
                edges.insert((a.min(b), a.max(b)));
            }
            for k in 1..lp.len() - 1 {
                let (a, b, c) = (sub(&lp[0], p), sub(&lp[k], p), sub(&lp[k + 1], p));
                vol += dot(&a, &cross(&b, &c)) / 6.0;
            }
            areas.push(Soup::area(lp));
        }
        areas.sort_by(f64::total_cmp);
        (self.faces.len(), v.len(), edges.len(), vol.abs(), areas)
    }
}

fn close(a: &V3, b: &V3) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= TOL)
}

fn centroid(p: &[V3]) -> V3 {
    let n = p.len() as f64;
    let s = p
        .iter()
        .fold([0.0; 3], |s, x| [s[0] + x[0], s[1] + x[1], s[2] + x[2]]);
    [s[0] / n, s[1] / n, s[2] / n]
}

fn basis(n: &V3) -> (V3, V3) {
    let a = if n[0].abs() < 0.5 * dot(n, n).sqrt() {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = cross(n, &a);
    let e2 = cross(n, &e1);
    (e1, e2)
}

/// Drops consecutive duplicates and points on a straight line between their neighbours.
fn dedup_loop(q: Vec<V3>) -> Vec<V3> {
    let mut r: Vec<V3> = Vec::new();
    for p in q {
        if r.last().map(|x| close(x, &p)) != Some(true) {
            r.push(p);
        }
    }
    while r.len() > 1 && close(&r[0], &r[r.len() - 1]) {
        r.pop();
    }
    loop {
        let n = r.len();
        if n < 3 {
            return r;
        }
        let bad = (0..n).find(|&i| {
            let (a, b, c) = (r[(i + n - 1) % n], r[i], r[(i + 1) % n]);
            let x = cross(&sub(&b, &a), &sub(&c, &b));
            dot(&x, &x).sqrt() <= TOL
        });
        match bad {
            Some(i) => {
                r.remove(i);
            }
            None => return r,
        }
    }
}

/// The oracle: every cell of the `kind` lattice with `k` cells per side in the box `[0, 4k]³`
/// with walls (integer seeds), by clipping the box with bisectors in order of distance until the
/// security radius closes the cell. Returns per seed (in the library's seed order: i, j, l, then
/// the sub-lattice) its (F, V, E, volume, sorted face areas), all in units of 4k per side.
type Numbers = (usize, usize, usize, f64, Vec<f64>);
fn oracle_walls(kind: Lattice, k: usize) -> Vec<Numbers> {
    let offs = sublattice(kind);
    let mut seeds: Vec<V3> = Vec::new();
    for i in 0..k as i64 {
        for j in 0..k as i64 {
            for l in 0..k as i64 {
                for o in &offs {
                    seeds.push([
                        (4 * i + o[0]) as f64,
                        (4 * j + o[1]) as f64,
                        (4 * l + o[2]) as f64,
                    ]);
                }
            }
        }
    }
    let m = 4.0 * k as f64;
    seeds
        .iter()
        .map(|p| {
            let mut others: Vec<(f64, V3)> = seeds
                .iter()
                .filter(|q| *q != p)
                .map(|q| (dot(&sub(q, p), &sub(q, p)), *q))
                .collect();
            others.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut soup = Soup::cube(m);
            let mut r = soup.radius(p);
            for (i, (d2, q)) in others.iter().enumerate() {
                if d2.sqrt() > 2.0 * r + TOL {
                    break;
                }
                let n = sub(q, p);
                let d = 0.5 * (dot(q, q) - dot(p, p));
                soup.clip(&n, d, i as i64);
                r = soup.radius(p);
            }
            soup.numbers(p)
        })
        .collect()
}

/// Checks every cell of `Tessellation::lattice(kind, k, side, walls/periodic)`: closed forms
/// (periodic) or the oracle (walls, scaled), twin faces bit-identical, volume sum.
fn check_lattice(kind: Lattice, k: usize, side: f64, periodic: bool, oracle: Option<&[Numbers]>) {
    let d = if periodic {
        Domain::periodic([0.0; 3], [side; 3])
    } else {
        Domain::walls([0.0; 3], [side; 3])
    };
    let t = Tessellation::lattice(kind, k, d).unwrap();
    let tag = format!("{kind:?} K={k} side {side} periodic {periodic}");
    let rep = validate_tessellation(&t).unwrap_or_else(|e| panic!("{tag}: {e}"));
    let v = side * side * side;
    assert!(
        (rep.volume_sum - v).abs() <= 1e-12 * v,
        "{tag}: volume sum {}",
        rep.volume_sum
    );
    assert_eq!(rep.max_twin_area_rel_diff, 0.0, "{tag}: twin faces");
    let h = side / k as f64;
    let cells: Vec<Cell> = t.cells().map(|c| c.unwrap()).collect();
    let user = SeedSet::lattice(kind, k, &d.bounds).unwrap();
    assert_eq!(cells.len(), k * k * k * sublattice(kind).len());
    for c in &cells {
        let mut areas: Vec<f64> = c.faces.iter().map(|f| f.area).collect();
        areas.sort_by(f64::total_cmp);
        let (f, nv, e, vol, want_areas) = if periodic {
            let (f, nv, e, sizes, vol, a) = closed_form(kind, h);
            assert_eq!(face_sizes(c), sizes, "{tag}: cell {}", c.id);
            (f, nv, e, vol, a)
        } else {
            // Oracle numbers are in units of 4k per side: lengths scale by side / (4k).
            let o = &oracle.unwrap()[c.id as usize];
            let s = side / (4.0 * k as f64);
            (
                o.0,
                o.1,
                o.2,
                o.3 * s * s * s,
                o.4.iter().map(|a| a * s * s).collect(),
            )
        };
        assert_eq!(
            (c.n_faces(), c.n_vertices(), c.n_edges),
            (f, nv, e),
            "{tag}: cell {}",
            c.id
        );
        assert!(
            (c.volume - vol).abs() <= 1e-13 * vol,
            "{tag}: cell {} volume {} vs {vol}",
            c.id,
            c.volume
        );
        for (a, w) in areas.iter().zip(&want_areas) {
            assert!(
                (a - w).abs() <= 1e-12 * h * h,
                "{tag}: cell {} areas {areas:?} vs {want_areas:?}",
                c.id
            );
        }
        // The reported seed is the generator's (rounded) user coordinate.
        assert_eq!(c.seed, user.xyz[c.id as usize]);
    }
}

fn sweep(ks: &[usize]) {
    for kind in [Lattice::Sc, Lattice::Bcc, Lattice::Fcc] {
        for &k in ks {
            let oracle = oracle_walls(kind, k);
            for side in [1e-3, 1.0, 1e3] {
                check_lattice(kind, k, side, true, None);
                check_lattice(kind, k, side, false, Some(&oracle));
            }
        }
    }
    assert_eq!(exact_path_counters().2, 0);
}

#[test]
fn lattices_are_exact_at_any_k_and_side() {
    // Powers of two and not; the full range is the ignored sweep below.
    sweep(&[2, 3, 6]);
}

#[test]
#[ignore = "heavy: cargo test --release --test lattices -- --ignored"]
fn lattices_are_exact_k_2_to_12() {
    sweep(&(2..=12).collect::<Vec<_>>());
}

#[test]
fn boxes_with_exact_side_ratios_and_offsets() {
    // A stretched SC lattice (ratios 2 and 3, exact) gives boxes; an offset box as well.
    let d = Domain::walls([-1.0, 0.5, 2.0], [0.0, 2.5, 5.0]);
    let t = Tessellation::lattice(Lattice::Sc, 6, d).unwrap();
    for c in t.cells() {
        let c = c.unwrap();
        assert_eq!((c.n_faces(), c.n_vertices(), c.n_edges), (6, 8, 12));
        let want = (1.0 / 6.0) * (2.0 / 6.0) * (3.0 / 6.0);
        assert!((c.volume - want).abs() < 1e-15);
    }
    assert!(ExactLattice::new(Lattice::Fcc, 6, &d.bounds).unwrap().exact);
    // A ratio that is not an exact binary number has no exact frame: rounded coordinates.
    let b = Aabb::new([0.0; 3], [1.0, 1.1, 1.0]);
    let l = ExactLattice::new(Lattice::Fcc, 3, &b).unwrap();
    assert!(!l.exact && l.frame.is_identity());
    assert_eq!(l.seeds, SeedSet::lattice(Lattice::Fcc, 3, &b).unwrap());
}

#[test]
fn rounded_coordinates_are_a_perturbed_lattice() {
    // h/4 = 1/12 is not a binary number: the rounded lattice (as read from a file) is not
    // degenerate, and the cells carry real faces of area ~1e-33 where the exact lattice has
    // 4-valent vertices. The exact lattice of the same request has 12 faces.
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let s = SeedSet::lattice(Lattice::Fcc, 3, &d.bounds).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    validate_tessellation(&t).unwrap();
    let c = t.cell(0).unwrap();
    let tiny = c.faces.iter().filter(|f| f.area < 1e-20).count();
    assert!(tiny > 0 && c.n_faces() > 12);
    assert_eq!(c.faces.iter().filter(|f| f.area >= 1e-20).count(), 12);
    // Volume of the rhombic dodecahedron of the FCC cell with cube side h = 1/3: h³/4.
    assert!((c.volume - 1.0 / 108.0).abs() < 1e-15);
    let e = Tessellation::lattice(Lattice::Fcc, 3, d)
        .unwrap()
        .cell(0)
        .unwrap();
    assert_eq!((e.n_faces(), e.n_vertices()), (12, 14));
    assert_eq!(e.seed, c.seed);
}

#[test]
fn perturbed_lattices_at_all_scales() {
    for &side in &[1e-3, 1.0, 1e3] {
        for &amp in &[0.0, 1e-14, 1e-6] {
            for kind in [Lattice::Sc, Lattice::Bcc, Lattice::Fcc] {
                for periodic in [false, true] {
                    let b = Aabb::new([0.0; 3], [side; 3]);
                    let d = if periodic {
                        Domain::periodic(b.lo, b.hi)
                    } else {
                        Domain::walls(b.lo, b.hi)
                    };
                    // In user coordinates (the rounded lattice, perturbed) ...
                    let k = 3;
                    let s = SeedSet::lattice(kind, k, &b).unwrap();
                    let h = side / k as f64;
                    let s = s.perturbed(amp, [h; 3], &b, 99).unwrap();
                    let t = Tessellation::new(s, d).unwrap();
                    let rep = validate_tessellation(&t).unwrap_or_else(|e| {
                        panic!("{kind:?} side {side} amp {amp} periodic {periodic}: {e}")
                    });
                    let rel = (rep.volume_sum - rep.domain_volume).abs() / rep.domain_volume;
                    assert!(rel < 1e-12, "{kind:?} side {side} amp {amp}: {rel:e}");
                    // ... and in the exact frame (amplitude 0: the exact lattice).
                    let l = ExactLattice::new(kind, k, &b).unwrap();
                    let p = l.perturbed(amp, 99).unwrap();
                    let t = Tessellation::from_lattice(&p, d).unwrap();
                    let rep = validate_tessellation(&t).unwrap();
                    let rel = (rep.volume_sum - rep.domain_volume).abs() / rep.domain_volume;
                    assert!(rel < 1e-12, "{kind:?} side {side} amp {amp}: {rel:e}");
                    assert_eq!(rep.max_twin_area_rel_diff, 0.0);
                    let c = t.cell(13).unwrap();
                    assert_eq!(c.seed, p.frame.point_to_user(&p.seeds.xyz[13]));
                    if amp == 0.0 {
                        let (f, ..) = closed_form(kind, h);
                        if periodic {
                            assert_eq!(c.n_faces(), f);
                        }
                    }
                }
            }
        }
    }
    assert_eq!(exact_path_counters().2, 0);
}

#[test]
fn amplify_guard_sections_and_mesh_of_an_exact_lattice() {
    use vorocosm::io::mesh::{build_mesh, MeshSelection};
    use vorocosm::sections::plane::{section_planes, Plane};
    // FCC, K = 6, side 1 (frame unit 1/24, not a binary number) against the same lattice at
    // side 24 (frame = user coordinates: every number an integer): a similarity maps one onto
    // the other, so the sections must agree polygon for polygon. The plane z = 1/2 maps to the
    // frame plane 12 exactly; z = fl(1/3) maps to 8 by the one rounding of the frame map.
    let d = Domain::walls([0.0; 3], [1.0; 3]);
    let t = Tessellation::lattice(Lattice::Fcc, 6, d).unwrap();
    let big = Tessellation::lattice(Lattice::Fcc, 6, Domain::walls([0.0; 3], [24.0; 3])).unwrap();
    assert!(big.frame().is_identity() && !t.frame().is_identity());
    for (z, zbig) in [(0.5, 12.0), (1.0 / 3.0, 8.0), (0.3, 7.2)] {
        let polys = section_planes(&t, &[Plane::new([0.0, 0.0, 1.0], z).unwrap()]).unwrap();
        let pb = section_planes(&big, &[Plane::new([0.0, 0.0, 1.0], zbig).unwrap()]).unwrap();
        let a: f64 = polys.iter().map(|p| p.area).sum();
        assert!((a - 1.0).abs() < 1e-13, "{a}");
        assert_eq!(polys.len(), pb.len(), "z = {z}");
        for (p, q) in polys.iter().zip(&pb) {
            assert_eq!((p.cell, p.n_sides), (q.cell, q.n_sides), "z = {z}");
            assert!((p.area - q.area / 576.0).abs() < 1e-15);
        }
    }
    // The mesh welds combinatorially; an exact lattice has as many welded points as distinct
    // vertex positions (a rounded lattice would have more: its tiny edges).
    let m = build_mesh(&t, &MeshSelection::All, true).unwrap();
    let mut pos = HashSet::new();
    for c in t.cells() {
        for v in c.unwrap().vertices {
            pos.insert(v.map(f64::to_bits));
        }
    }
    assert_eq!(m.points.len(), pos.len());
    // Amplify guard: the lattice fills the enlarged box, cells of inner seeds are reported.
    let inner = Aabb::new([0.25; 3], [0.75; 3]);
    let t = Tessellation::lattice(Lattice::Bcc, 8, d)
        .unwrap()
        .with_inner(inner)
        .unwrap();
    let n = t.cells().count();
    assert_eq!(n, 2 * 4 * 4 * 4);
    for c in t.cells() {
        let c = c.unwrap();
        assert!(inner.contains(&c.seed));
        assert_eq!(c.n_faces(), 14);
    }
}

#[test]
fn command_line_gives_the_exact_lattice() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vorocosm"))
        .args([
            "cells",
            "--lattice",
            "fcc",
            "--per-side",
            "6",
            "--side",
            "1",
            "--periodic",
            "--summary",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["mean_faces"], 12.0);
    assert_eq!(v["var_faces"], 0.0);
    assert_eq!(v["mean_vertices"], 14.0);
    assert!((v["mean_volume"].as_f64().unwrap() - 1.0 / 864.0).abs() < 1e-17);
}

#[test]
fn wedge_along_exact_lattice_faces() {
    // Quadrant x > 1/2, y > 1/2 of the 6³ cubic lattice of the unit cube (frame unit 1/12, not
    // a binary number): the wedge planes contain faces, which are outside (points on a plane
    // are outside). Compared with the same lattice at side 12 (frame = user coordinates):
    // identical pieces.
    use vorocosm::sections::plane::Plane;
    use vorocosm::sections::wedge::{wedge_face_pieces, Wedge};
    let run = |side: f64| {
        let d = Domain::cube(side);
        let t = Tessellation::lattice(Lattice::Sc, 6, d).unwrap();
        let w = Wedge::new(
            Plane::axis(0, 0.5 * side).unwrap(),
            Plane::axis(1, 0.5 * side).unwrap(),
        );
        let mut pieces = Vec::new();
        for c in t.cells() {
            let c = c.unwrap();
            for p in wedge_face_pieces(&t, &c, &w).unwrap() {
                pieces.push((c.id, p.neighbor, p.area / (side * side)));
            }
        }
        pieces
    };
    let (a, b) = (run(1.0), run(12.0));
    assert_eq!(a.len(), b.len());
    // Cubes with x, y > 1/2: 3 × 3 × 6 = 54, each with its 6 faces minus those on the planes.
    let on_planes = 2 * 3 * 6; // the faces at x = 1/2 and y = 1/2 of the first row/column
    assert_eq!(a.len(), 54 * 6 - on_planes);
    for (p, q) in a.iter().zip(&b) {
        assert_eq!((p.0, p.1), (q.0, q.1));
        assert!((p.2 - 1.0 / 36.0).abs() < 1e-15 && (q.2 - 1.0 / 36.0).abs() < 1e-15);
    }
}
