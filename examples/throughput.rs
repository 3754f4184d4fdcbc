//! Cells per second on Poisson seeds:
//! `cargo run --release --example throughput -- N [periodic|walls] [summary|cells|cells-id]`.
//!
//! `summary` runs the fast path (`visit_numbers`), `cells` the full [`Cell`] path (`visit`) in
//! spatial order, `cells-id` the full path in id order (what `cells --out` runs).
use std::time::Instant;
use vorocosm::cells::stats::{CellNumbers, CellStats};
use vorocosm::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let periodic = args.get(2).map(|s| s == "periodic").unwrap_or(false);
    let mode = args.get(3).map(String::as_str).unwrap_or("summary");
    let side = (n as f64).cbrt();
    let d = if periodic {
        Domain::periodic([0.0; 3], [side; 3])
    } else {
        Domain::walls([0.0; 3], [side; 3])
    };
    let s = SeedSet::poisson(n, &d.bounds, 1).unwrap();
    let t0 = Instant::now();
    let t = Tessellation::new(s, d).unwrap();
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
                |c| CellNumbers::from(c),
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
        "n={n} periodic={periodic} mode={mode} threads={} setup={tb:.3}s cells={:.3}s rate={:.0} cells/s volsum={} faces={:.4} counters={:?}",
        rayon::current_num_threads(),
        dt,
        n as f64 / dt,
        s.volume_sum,
        s.mean_faces,
        vorocosm::geom::predicates::exact_path_counters()
    );
}
