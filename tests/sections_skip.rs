//! Sections build only the cells they cut: the streaming visitors skip finishing the cells whose
//! certified ball misses every plane / sphere / slice. Their results must be identical, bit for
//! bit, to sectioning every cell.

use vorocosm::cells::{Order, Selection};
use vorocosm::prelude::*;
use vorocosm::sections::plane::{
    random_triples, section_cell_into, visit_sections_flat, with_scratch, CellSections,
};
use vorocosm::sections::slice::{owns_face, slice_face_pieces, visit_slice, Slice};
use vorocosm::sections::sphere::{sphere_cell_all, visit_sphere_sections, Sphere};
use vorocosm::sections::Plane;

fn tessellations() -> Vec<Tessellation> {
    let walls = Domain::walls([0.0; 3], [4.0; 3]);
    let per = Domain::periodic([0.0; 3], [4.0; 3]);
    let mut v = Vec::new();
    for d in [walls, per] {
        let s = SeedSet::poisson(600, &d.bounds, 21).unwrap();
        v.push(Tessellation::new(s, d).unwrap());
    }
    let d = Domain::walls([0.0; 3], [4.0; 3]);
    let a = d.amplified(1.2).unwrap();
    let s = SeedSet::poisson(800, &a.bounds, 22).unwrap();
    v.push(
        Tessellation::new(s, a)
            .unwrap()
            .with_inner(d.bounds)
            .unwrap(),
    );
    // A lattice: planes through vertices and faces exactly.
    let d = Domain::periodic([0.0; 3], [4.0; 3]);
    let s = SeedSet::lattice(Lattice::Bcc, 4, &d.bounds).unwrap();
    v.push(Tessellation::new(s, d).unwrap());
    // Exact lattices computed in their integer frame (filters and cells in user units), with
    // walls and periodic, at a side that is not a binary number; and a guarded Poisson domain.
    for d in [
        Domain::walls([10.0; 3], [13.0; 3]),
        Domain::periodic([-7.0; 3], [-4.0; 3]),
    ] {
        v.push(Tessellation::lattice(Lattice::Fcc, 5, d).unwrap());
    }
    let g = Domain::walls([0.0; 3], [3.0; 3])
        .with_amplify(vorocosm::cells::Amplify::volume(1.3))
        .unwrap();
    let s = SeedSet::poisson(700, &g.bounds, 23).unwrap();
    v.push(Tessellation::new(s, g).unwrap());
    v
}

fn bits(x: f64) -> u64 {
    x.to_bits()
}

fn record_bits(c: &CellSections) -> Vec<u64> {
    let mut out = Vec::new();
    for (m, vs, _) in c.iter() {
        out.extend([
            m.plane as u64,
            m.cell as u64,
            m.n_sides as u64,
            m.boundary as u64,
            bits(m.area),
            bits(m.perimeter),
        ]);
        out.extend(m.shift.iter().map(|&s| s as u64));
        out.extend(vs.iter().flat_map(|v| v.iter().map(|&x| bits(x))));
    }
    out
}

#[test]
fn plane_sections_skip_is_bitwise_identical() {
    for t in tessellations() {
        // Fixed planes placed relative to the box (the lattices' boxes are elsewhere); on the
        // lattices the axis planes at a quarter and half the side pass through faces/vertices.
        let b = t.domain().bounds;
        let at = |k: usize, f: f64| b.lo[k] + f * (b.hi[k] - b.lo[k]);
        let n = [0.3, -0.5, 0.8];
        let c: [f64; 3] = std::array::from_fn(|k| at(k, 0.45));
        let mut planes = vec![
            Plane::axis(2, at(2, 0.325)).unwrap(),
            Plane::axis(0, at(0, 0.5)).unwrap(),
            Plane::new(n, n[0] * c[0] + n[1] * c[1] + n[2] * c[2]).unwrap(),
        ];
        planes.extend(random_triples(2, &vorocosm::sections::plane::analysis_box(&t), 5).unwrap());
        let mut fast: Vec<Vec<u64>> = Vec::new();
        let mut nonempty = 0usize;
        visit_sections_flat(&t, &planes, Order::Id, |c| {
            nonempty += !c.meta.is_empty() as usize;
            fast.push(record_bits(&c));
            Ok(())
        })
        .unwrap();
        let mut full: Vec<Vec<u64>> = Vec::new();
        t.visit(
            &Selection::All,
            Order::Id,
            |c| {
                with_scratch(|s| {
                    let mut out = CellSections::default();
                    section_cell_into(&t, c, &planes, s, &mut out).unwrap();
                    record_bits(&out)
                })
            },
            |r| {
                full.push(r);
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(fast.len(), full.len());
        assert!(nonempty > 0);
        assert_eq!(fast, full);
    }
}

fn sphere_bits(v: &[vorocosm::sections::sphere::SphereRegion]) -> Vec<u64> {
    let mut out = Vec::new();
    for r in v {
        out.extend([
            r.sphere as u64,
            r.cell as u64,
            bits(r.solid_angle),
            bits(r.area),
        ]);
        out.extend(r.shift.iter().map(|&s| s as u64));
        for l in &r.loops {
            out.push(l.len() as u64);
            for a in l {
                out.extend(a.center.iter().map(|&x| bits(x)));
                out.push(bits(a.radius));
            }
        }
    }
    out
}

#[test]
fn sphere_sections_skip_is_bitwise_identical() {
    for t in tessellations() {
        let b = vorocosm::sections::plane::analysis_box(&t);
        let c: [f64; 3] = std::array::from_fn(|k| 0.5 * (b.lo[k] + b.hi[k]));
        let spheres = vec![
            Sphere::new(c, 1.1).unwrap(),
            Sphere::new([c[0] + 0.4, c[1] - 0.3, c[2]], 0.5).unwrap(),
        ];
        let mut fast = Vec::new();
        visit_sphere_sections(&t, &spheres, Order::Id, |v| {
            fast.push(sphere_bits(&v));
            Ok(())
        })
        .unwrap();
        let mut full = Vec::new();
        t.visit(
            &Selection::SeedsIn(t.domain().bounds),
            Order::Id,
            |c| sphere_bits(&sphere_cell_all(&t, c, &spheres).unwrap()),
            |r| {
                full.push(r);
                Ok(())
            },
        )
        .unwrap();
        assert!(fast.iter().any(|v| !v.is_empty()));
        assert_eq!(fast, full);
    }
}

#[test]
fn slice_skip_is_bitwise_identical() {
    let d = Domain::walls([0.0; 3], [4.0; 3]);
    let s = SeedSet::poisson(1500, &d.bounds, 31).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    let slices = [
        Slice::equatorial([2.0, 2.0, 2.0], 10.0, 75.0, 3.0, (0.2, 1.9)).unwrap(),
        Slice::equatorial([0.1, 0.2, 1.9], 40.0, 60.0, 6.0, (0.0, 3.5)).unwrap(),
        Slice::new([2.0, 2.1, 0.5], (-0.4, 1.2), (0.3, 1.1), (0.5, 2.5)).unwrap(),
    ];
    for sl in &slices {
        let key = |v: &[vorocosm::sections::slice::SlicePiece]| -> Vec<u64> {
            v.iter()
                .flat_map(|p| {
                    let mut o = vec![p.cell as u64, p.face as u64, p.neighbor as u64];
                    o.extend([bits(p.area), bits(p.area_error)]);
                    o.extend(
                        p.wedge_piece
                            .iter()
                            .flat_map(|v| v.iter().map(|&x| bits(x))),
                    );
                    o
                })
                .collect()
        };
        let mut fast = Vec::new();
        visit_slice(&t, sl, 0.05, 0.4, Order::Id, |v| {
            fast.push(key(&v));
            Ok(())
        })
        .unwrap();
        let mut full = Vec::new();
        t.visit(
            &Selection::SeedsIn(t.domain().bounds),
            Order::Id,
            |c| {
                let mut v = slice_face_pieces(&t, c, sl, 0.05, 0.4).unwrap();
                v.retain(|p| owns_face(c, p.face));
                key(&v)
            },
            |r| {
                full.push(r);
                Ok(())
            },
        )
        .unwrap();
        let hits = fast.iter().filter(|v| !v.is_empty()).count();
        assert!(hits > 0 && hits < fast.len());
        assert_eq!(fast, full);
    }
}

/// The skeleton cells of `visit_where_skeleton` (what plane sections use) have the full cells'
/// combinatorics, keys and vertex positions bit for bit; their measures are NaN.
#[test]
fn skeleton_cells_equal_full_cells_but_for_measures() {
    fn skeleton_bits(c: &Cell) -> Vec<u64> {
        let mut out = vec![c.id as u64, c.n_edges as u64, c.touches_wall as u64];
        out.extend(c.seed.iter().map(|&x| bits(x)));
        out.extend(c.vertices.iter().flat_map(|v| v.iter().map(|&x| bits(x))));
        out.extend(c.vkey_start.iter().map(|&x| x as u64));
        for k in &c.vkeys {
            for g in &k.0 {
                out.push(g.0 as u64);
                out.extend(g.1.iter().map(|&s| s as u64));
            }
        }
        out.extend(c.vframe.iter().flat_map(|s| s.iter().map(|&x| x as u64)));
        for f in &c.faces {
            out.push(f.neighbor as u64);
            out.extend(f.shift.iter().map(|&s| s as u64));
        }
        out.extend(c.face_start.iter().map(|&x| x as u64));
        out.extend(c.face_verts.iter().map(|&x| x as u64));
        out
    }
    for t in tessellations() {
        let mut full = Vec::new();
        t.visit(&Selection::All, Order::Id, skeleton_bits, |r| {
            full.push(r);
            Ok(())
        })
        .unwrap();
        let mut lean = Vec::new();
        t.visit_where_skeleton(
            &Selection::All,
            Order::Id,
            |_, _| true,
            |c| {
                assert!(c.volume.is_nan() && c.area.is_nan());
                assert!(c.faces.iter().all(|f| f.area.is_nan()));
                skeleton_bits(c)
            },
            |r| {
                lean.push(r.expect("every cell kept"));
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(full.len(), lean.len());
        assert_eq!(full, lean);
    }
}
