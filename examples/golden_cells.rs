//! Writes the engine's output on small fixed inputs as a text table: integer fields exactly and
//! every `f64` (positions, volumes, areas, normals) as its bit pattern, so that any silent change
//! of the engine's output shows in a diff. `tests/golden/golden_cells.txt` was made by
//! `cargo run --release --example golden_cells > tests/golden/golden_cells.txt` and is checked by
//! `tests/cells_golden.rs`.
//!
//! `cargo run --release --example golden_cells -- big` writes a larger set (not committed; used
//! to compare two versions of the engine).
use vorocosm::prelude::*;

include!("../tests/golden/dump.rs");

fn main() {
    let big = std::env::args().nth(1).as_deref() == Some("big");
    print!("{}", golden(big));
}
