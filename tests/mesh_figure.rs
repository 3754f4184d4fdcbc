//! Regenerates the documentation figure `docs/figures/mesh_cells.png` (ignored by default):
//! `cargo test --release --test mesh_figure -- --ignored`.

use vorocosm::io::mesh::{build_mesh, MeshSelection};
use vorocosm::plot::faces::{render_mesh_png, View};
use vorocosm::prelude::*;

#[test]
#[ignore]
fn write_docs_figure() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(200, &d.bounds, 2026).unwrap(), d).unwrap();
    let sel = MeshSelection::Sphere {
        center: [0.5; 3],
        radius: 0.3,
    };
    let m = build_mesh(&t, &sel, false).unwrap();
    let title = format!(
        "{} Poisson-Voronoi cells (seeds within r = 0.3 of the centre; 200 seeds in [0,1]^3)",
        m.cells.len()
    );
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/figures/mesh_cells.png");
    render_mesh_png(&p, &m, &View::default(), Some(&title)).unwrap();
}
