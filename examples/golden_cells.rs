//! Writes the engine's output on small fixed inputs as a text table: integer fields exactly and
//! every `f64` (positions, volumes, areas, normals) as its bit pattern, so that any silent change
//! of the engine's output shows in a diff. `tests/data/golden_cells.txt` was made by
//! `cargo run --release --example golden_cells > tests/data/golden_cells.txt` and is checked by
//! `tests/cells_golden.rs`.
//!
//! `cargo run --release --example golden_cells -- big` writes a larger set (not committed; used
//! to compare two versions of the engine).
use vorocosm::prelude::*;

fn hex(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

fn dump(name: &str, t: &Tessellation) {
    println!("config {name} seeds={}", t.len());
    t.visit(
        &Selection::All,
        Order::Id,
        |c| {
            let mut s = format!(
                "cell {} faces={} vertices={} edges={} wall={} volume={} area={} centroid={} {} {}\n",
                c.id,
                c.n_faces(),
                c.n_vertices(),
                c.n_edges,
                c.touches_wall,
                hex(c.volume),
                hex(c.area),
                hex(c.centroid[0]),
                hex(c.centroid[1]),
                hex(c.centroid[2])
            );
            for (k, v) in c.vertices.iter().enumerate() {
                let keys: Vec<String> = c
                    .vertex_keys(k)
                    .iter()
                    .map(|key| {
                        key.0
                            .iter()
                            .map(|g| format!("{}:{},{},{}", g.0, g.1[0], g.1[1], g.1[2]))
                            .collect::<Vec<_>>()
                            .join("/")
                    })
                    .collect();
                s += &format!(
                    " v{k} {} {} {} frame={:?} keys={}\n",
                    hex(v[0]),
                    hex(v[1]),
                    hex(v[2]),
                    c.vframe[k],
                    keys.join(";")
                );
            }
            for (i, f) in c.faces.iter().enumerate() {
                s += &format!(
                    " f{i} nb={} shift={:?} area={} n={} {} {} loop={:?}\n",
                    f.neighbor,
                    f.shift,
                    hex(f.area),
                    hex(f.normal[0]),
                    hex(f.normal[1]),
                    hex(f.normal[2]),
                    c.face_vertices(i)
                );
            }
            s
        },
        |s| {
            print!("{s}");
            Ok(())
        },
    )
    .expect("tessellation");
}

fn main() {
    let big = std::env::args().nth(1).as_deref() == Some("big");
    let (np, nl) = if big { (3000, 4) } else { (24, 2) };
    let walls = Domain::walls([0.0; 3], [1.0; 3]);
    let per = Domain::periodic([0.0; 3], [1.0; 3]);
    for (dn, d) in [("walls", &walls), ("periodic", &per)] {
        let s = SeedSet::poisson(np, &d.bounds, 3).unwrap();
        dump(&format!("poisson-{dn}"), &Tessellation::new(s, *d).unwrap());
        let s = SeedSet::clustered(np, (np / 8).max(1), 0.02, &d.bounds, 5).unwrap();
        dump(
            &format!("clustered-{dn}"),
            &Tessellation::new(s, *d).unwrap(),
        );
        for (ln, l) in [
            ("sc", Lattice::Sc),
            ("bcc", Lattice::Bcc),
            ("fcc", Lattice::Fcc),
        ] {
            let s = SeedSet::lattice(l, nl, &d.bounds).unwrap();
            dump(
                &format!("{ln}{nl}-{dn}"),
                &Tessellation::new(s, *d).unwrap(),
            );
        }
    }
    if big {
        // Shifted box with awkward coordinates, and an amplify guard.
        let d = Domain::periodic([-3.7, 10.1, 0.3], [1.3, 13.3, 2.9]);
        let s = SeedSet::poisson(2000, &d.bounds, 9).unwrap();
        dump(
            "poisson-shifted-periodic",
            &Tessellation::new(s, d).unwrap(),
        );
        let d = Domain::walls([0.0; 3], [10.0; 3]);
        let a = d.amplified(1.2).unwrap();
        let s = SeedSet::poisson(2000, &a.bounds, 4).unwrap();
        let t = Tessellation::new(s, a)
            .unwrap()
            .with_inner(d.bounds)
            .unwrap();
        dump("poisson-amplify", &t);
        let s = SeedSet::lattice(Lattice::Fcc, 3, &walls.bounds).unwrap();
        let s = s.perturbed(1e-9, [1.0 / 3.0; 3], &walls.bounds, 2).unwrap();
        dump(
            "fcc3-perturbed-walls",
            &Tessellation::new(s, walls).unwrap(),
        );
    }
}
