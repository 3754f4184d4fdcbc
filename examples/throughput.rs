//! Cells per second:
//! `cargo run --release --example throughput -- N [periodic|walls] [summary|cells|cells-id] [poisson|tight|thomas|sdss] [auto|kd|grid]`.
//!
//! `summary` runs the fast path (`visit_numbers`), `cells` the full [`Cell`] path (`visit`) in
//! spatial order, `cells-id` the full path in id order (what `cells --out` runs). Seeds: Poisson
//! in a box of side `N^(1/3)`, `tight` (99 % of `N` in a box 10⁻⁶ of the unit box's side, walls),
//! `thomas` (the Thomas process of `benches/cells.rs`' clustered rows),
//! or `sdss` (the SDSS DR7 sample, `N` ignored; see `benches/common/mod.rs`). The last argument
//! forces the neighbour search (`kd`: the k-d tree, `grid`: the uniform grid; default: automatic).
use std::time::Instant;
use vorocosm::cells::stats::{CellNumbers, CellStats};
use vorocosm::prelude::*;

#[path = "../benches/common/mod.rs"]
mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let periodic = args.get(2).map(|s| s == "periodic").unwrap_or(false);
    let mode = args.get(3).map(String::as_str).unwrap_or("summary");
    let kind = args.get(4).map(String::as_str).unwrap_or("poisson");
    let (s, d) = match kind {
        "tight" => common::tight_cluster(n, 1),
        "thomas" => {
            // As benches/cells.rs' `clustered` rows: n/20 parents, σ = 0.3 mean parent spacings.
            let side = (n as f64).cbrt();
            let d = if periodic {
                Domain::periodic([0.0; 3], [side; 3])
            } else {
                Domain::walls([0.0; 3], [side; 3])
            };
            let sigma = 0.3 * side / (n as f64 / 20.0).cbrt();
            (
                SeedSet::clustered(n, n / 20, sigma, &d.bounds, 7).unwrap(),
                d,
            )
        }
        "sdss" => match common::sdss(periodic) {
            Some(x) => x,
            None => return,
        },
        _ => {
            let side = (n as f64).cbrt();
            let d = if periodic {
                Domain::periodic([0.0; 3], [side; 3])
            } else {
                Domain::walls([0.0; 3], [side; 3])
            };
            (SeedSet::poisson(n, &d.bounds, 1).unwrap(), d)
        }
    };
    let n = s.len();
    let t0 = Instant::now();
    let t = match args.get(5).map(String::as_str) {
        Some("kd") => Tessellation::new_kd(s, d).unwrap(),
        Some("grid") => Tessellation::new_grid(s, d).unwrap(),
        _ => Tessellation::new(s, d).unwrap(),
    };
    let tb = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut st = CellStats::default();
    match mode {
        "summary" => t
            .visit_numbers(&Selection::All, Order::Spatial, |c| {
                st.add(&c);
                Ok(())
            })
            .unwrap(),
        "cells" | "cells-id" => {
            let order = if mode == "cells" {
                Order::Spatial
            } else {
                Order::Id
            };
            t.visit(
                &Selection::All,
                order,
                |c: &Cell| CellNumbers::from(c),
                |c| {
                    st.add(&c);
                    Ok(())
                },
            )
            .unwrap()
        }
        m => panic!("unknown mode {m}"),
    }
    let dt = t1.elapsed().as_secs_f64();
    let s = st.summary();
    println!(
        "n={n} seeds={kind} periodic={periodic} mode={mode} kd_tree={} far_tree={} threads={} setup={tb:.3}s cells={:.3}s rate={:.0} cells/s volsum={} faces={:.4} counters={:?}",
        t.uses_kd_tree(),
        t.uses_far_tree(),
        rayon::current_num_threads(),
        dt,
        n as f64 / dt,
        s.volume_sum,
        s.mean_faces,
        vorocosm::geom::predicates::exact_path_counters()
    );
}
