//! A walk through the engine: ten seeds in a unit box, their cells, one cell in detail.
//! `cargo run --release --example basic`
use vorocosm::prelude::*;

fn main() -> vorocosm::Result<()> {
    let domain = Domain::cube(1.0);
    let seeds = SeedSet::poisson(10, &domain.bounds, 42)?;
    let t = Tessellation::new(seeds, domain)?;
    let mut total = 0.0;
    for c in t.cells() {
        let c = c?;
        total += c.volume;
        println!(
            "cell {:2}: volume {:.6}  area {:.6}  faces {:2}  vertices {:2}  edges {:2}",
            c.id,
            c.volume,
            c.area,
            c.n_faces(),
            c.n_vertices(),
            c.n_edges
        );
    }
    println!("sum of volumes = {total} (box volume 1)");
    let c = t.cell(0)?;
    println!("\ncell 0 around seed {:?}:", c.seed);
    for (f, face) in c.faces.iter().enumerate() {
        let who = if face.neighbor >= 0 {
            format!("seed {}", face.neighbor)
        } else {
            format!("wall {}", vorocosm::cells::wall_name(face.neighbor))
        };
        println!(
            "  face with {who:10} area {:.6}  {} vertices",
            face.area,
            c.face_vertices(f).len()
        );
    }
    Ok(())
}
