//! The golden table of engine output: small fixed inputs (Poisson seeds with walls and periodic,
//! SC/BCC/FCC lattices with exact ties and merges) whose cells — face, vertex and edge counts,
//! neighbours, vertex keys and frames exactly, positions, volumes, areas, centroids and normals to
//! the bit — must not change silently. The table `tests/golden/golden_cells.txt` was written by
//! `cargo run --release --example golden_cells > tests/golden/golden_cells.txt` (same code,
//! `tests/golden/dump.rs`); a deliberate change of the engine's output regenerates it, and the
//! diff is reviewed. It was checked for the tessellation invariants (volume sums equal to the
//! box volume, twin faces with identical areas, Euler's formula: `tests/cells_invariants.rs`,
//! `tests/lattices.rs` on the same generators); an independent cross-check of its volumes
//! against voro++ or scipy has not been made yet.

use vorocosm::prelude::*;

include!("golden/dump.rs");

#[test]
fn engine_output_matches_the_golden_table() {
    let want = include_str!("golden/golden_cells.txt");
    let got = golden(false);
    if got != want {
        let (a, b): (Vec<&str>, Vec<&str>) = (got.lines().collect(), want.lines().collect());
        let first = (0..a.len().max(b.len()))
            .find(|&i| a.get(i) != b.get(i))
            .unwrap_or(0);
        panic!(
            "engine output differs from the golden table at line {}:\n got:  {:?}\n want: {:?}",
            first + 1,
            a.get(first),
            b.get(first)
        );
    }
}
