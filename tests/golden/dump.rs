// Shared by `examples/golden_cells.rs` (which writes `tests/golden/golden_cells.txt`) and
// `tests/cells_golden.rs` (which checks it): the engine's output on small fixed inputs as text,
// integer fields exactly and every `f64` as its bit pattern.

fn hex(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

fn dump(out: &mut String, name: &str, t: &Tessellation) {
    out.push_str(&format!("config {name} seeds={}\n", t.len()));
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
            out.push_str(&s);
            Ok(())
        },
    )
    .expect("tessellation");
}


/// The small fixed inputs of the golden table (`big`: a larger set, not committed, for
/// comparing two versions of the engine).
fn golden(big: bool) -> String {
    let mut out = String::new();
    let (np, nl) = if big { (3000, 4) } else { (10, 2) };
    let walls = Domain::walls([0.0; 3], [1.0; 3]);
    let per = Domain::periodic([0.0; 3], [1.0; 3]);
    for (dn, d) in [("walls", &walls), ("periodic", &per)] {
        let s = SeedSet::poisson(np, &d.bounds, 3).unwrap();
        dump(&mut out, &format!("poisson-{dn}"), &Tessellation::new(s, *d).unwrap());
        if big {
            let s = SeedSet::clustered(np, (np / 8).max(1), 0.02, &d.bounds, 5).unwrap();
            dump(&mut out, &format!("clustered-{dn}"), &Tessellation::new(s, *d).unwrap());
        }
    }
    // Lattices as explicit seeds (binary coordinates: exactly degenerate), not through the
    // lattice generators, so that the table tests the engine alone.
    let lattice = |offs: &[[f64; 3]], k: usize| -> SeedSet {
        let mut xyz = Vec::new();
        for i in 0..k {
            for j in 0..k {
                for l in 0..k {
                    for o in offs {
                        let c = [i as f64 + o[0], j as f64 + o[1], l as f64 + o[2]];
                        xyz.push(c.map(|x| x / k as f64));
                    }
                }
            }
        }
        SeedSet::new(xyz)
    };
    let sc: &[[f64; 3]] = &[[0.5; 3]];
    let bcc: &[[f64; 3]] = &[[0.25; 3], [0.75; 3]];
    let fcc: &[[f64; 3]] = &[
        [0.25, 0.25, 0.25],
        [0.75, 0.75, 0.25],
        [0.75, 0.25, 0.75],
        [0.25, 0.75, 0.75],
    ];
    for (ln, offs) in [("sc", sc), ("bcc", bcc), ("fcc", fcc)] {
        let s = lattice(offs, nl);
        dump(&mut out, &format!("{ln}{nl}-periodic"), &Tessellation::new(s, per).unwrap());
    }
    let s = lattice(bcc, nl);
    dump(&mut out, &format!("bcc{nl}-walls"), &Tessellation::new(s, walls).unwrap());
    if big {
        let d = Domain::periodic([-3.7, 10.1, 0.3], [1.3, 13.3, 2.9]);
        let s = SeedSet::poisson(2000, &d.bounds, 9).unwrap();
        dump(&mut out, "poisson-shifted-periodic", &Tessellation::new(s, d).unwrap());
        let d = Domain::walls([0.0; 3], [10.0; 3]);
        let a = d.amplified(1.2).unwrap();
        let s = SeedSet::poisson(2000, &a.bounds, 4).unwrap();
        let t = Tessellation::new(s, a).unwrap().with_inner(d.bounds).unwrap();
        dump(&mut out, "poisson-amplify", &t);
        let s = lattice(fcc, 3).perturbed(1e-9, [1.0 / 3.0; 3], &walls.bounds, 2).unwrap();
        dump(&mut out, "fcc3-perturbed-walls", &Tessellation::new(s, walls).unwrap());
    }
    out
}
