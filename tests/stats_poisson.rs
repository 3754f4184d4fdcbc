//! Statistics of large periodic Poisson–Voronoi tessellations against exact values.
//!
//! The 10^6-seed run is `#[ignore]` (about a minute on 2 cores):
//! `cargo test --release --test stats_poisson -- --ignored`.
//! The default test uses 10^5 seeds and 5-sigma bounds.

use vorocosm::cells::stats::CellStats;
use vorocosm::prelude::*;

struct Moments {
    n: f64,
    faces: f64,
    faces_se: f64,
    vertices: f64,
    vertices_se: f64,
    edges: f64,
    vvar: f64,
    vvar_se: f64,
}

fn run(n: usize, seed: u64) -> Moments {
    let side = (n as f64).cbrt();
    let d = Domain::periodic([0.0; 3], [side; 3]);
    let s = SeedSet::poisson(n, &d.bounds, seed).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    let nb = 25;
    let per = n.div_ceil(nb);
    let mut b = vec![CellStats::default(); nb];
    let mut all = CellStats::default();
    let mut i = 0;
    t.visit_numbers(&Selection::All, Order::Id, |c| {
        all.add(&c);
        b[(i / per).min(nb - 1)].add(&c);
        i += 1;
        Ok(())
    })
    .unwrap();
    let s = all.summary();
    assert!((s.volume_sum - side.powi(3)).abs() / side.powi(3) < 1e-12);
    let se = |f: &dyn Fn(&vorocosm::cells::stats::CellSummary) -> f64| {
        let v: Vec<f64> = b.iter().map(|x| f(&x.summary())).collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / ((v.len() - 1) * v.len()) as f64).sqrt()
    };
    Moments {
        n: n as f64,
        faces: s.mean_faces,
        faces_se: se(&|x| x.mean_faces),
        vertices: s.mean_vertices,
        vertices_se: se(&|x| x.mean_vertices),
        edges: s.mean_edges,
        vvar: s.var_volume_normalized,
        vvar_se: se(&|x| x.var_volume_normalized),
    }
}

fn check(m: &Moments, nsigma: f64) {
    let pi2 = std::f64::consts::PI.powi(2);
    let f = 2.0 + 48.0 * pi2 / 35.0;
    let v = 96.0 * pi2 / 35.0;
    let e = 144.0 * pi2 / 35.0;
    println!(
        "n={} faces {:.4}±{:.4} (exact {f:.4}) vertices {:.4}±{:.4} (exact {v:.4}) edges {:.4} (exact {e:.4}) var(V)/<V>² {:.5}±{:.5} (0.1790)",
        m.n, m.faces, m.faces_se, m.vertices, m.vertices_se, m.edges, m.vvar, m.vvar_se
    );
    assert!((m.faces - f).abs() < nsigma * m.faces_se, "faces");
    assert!((m.vertices - v).abs() < nsigma * m.vertices_se, "vertices");
    // In a simple polyhedron E = 3V/2 and F = 2 + V/2 exactly (Poisson cells are simple).
    assert!((m.edges - 1.5 * m.vertices).abs() < 1e-9);
    assert!((m.faces - (2.0 + 0.5 * m.vertices)).abs() < 1e-9);
    assert!(
        (m.vvar - 0.1790).abs() < nsigma * m.vvar_se + 0.0003,
        "volume variance"
    );
}

#[test]
fn poisson_1e5_cell_statistics() {
    check(&run(100_000, 2026), 5.0);
}

#[test]
#[ignore]
fn poisson_1e6_cell_statistics() {
    check(&run(1_000_000, 2027), 4.0);
}
