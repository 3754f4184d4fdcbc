//! The full per-cell arrays of `vorocosm.cells` built in Rust alone: the baseline of the Python
//! package's speed (`python/bench/bench_cells.py` runs both in one run).
//!
//! `cargo run --release --example cells_arrays -- N [SEED] [THREADS]`: N Poisson seeds in the unit
//! cube (the command line's `--poisson N --seed SEED`), then, timed, the tessellation (validation
//! and grid) and one visit of every cell in id order collecting what `vorocosm.cells` returns:
//! volume, area, centroid, face/vertex/edge counts, the wall flag, and the face table (neighbour,
//! area, normal, vertex count) in CSR form. Prints one JSON line.

use std::time::Instant;
use vorocosm::prelude::*;

/// The per-cell columns and the CSR face table (the layout of the Python `Cells`).
#[derive(Default)]
struct Arrays {
    ids: Vec<i64>,
    volumes: Vec<f64>,
    areas: Vec<f64>,
    centroids: Vec<[f64; 3]>,
    counts: Vec<[i32; 3]>,
    wall: Vec<bool>,
    face_offsets: Vec<i64>,
    face_neighbors: Vec<i64>,
    face_areas: Vec<f64>,
    face_normals: Vec<[f64; 3]>,
    face_n_vertices: Vec<i32>,
}

impl Arrays {
    /// Bytes of the arrays (as numpy would hold them).
    fn bytes(&self) -> usize {
        fn b<T>(v: &[T]) -> usize {
            std::mem::size_of_val(v)
        }
        b(&self.ids)
            + b(&self.volumes)
            + b(&self.areas)
            + b(&self.centroids)
            + b(&self.counts)
            + b(&self.wall)
            + b(&self.face_offsets)
            + b(&self.face_neighbors)
            + b(&self.face_areas)
            + b(&self.face_normals)
            + b(&self.face_n_vertices)
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let seed: u64 = args
        .get(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(vorocosm::config::DEFAULT_RNG_SEED);
    let threads: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let d = Domain::cube(1.0);
    let seeds = SeedSet::poisson(n, &d.bounds, seed).expect("seeds");
    let (a, build, visit) = pool.install(|| {
        let t0 = Instant::now();
        let t = Tessellation::from_points(&seeds.xyz, d).expect("tessellation");
        let build = t0.elapsed().as_secs_f64();
        let mut a = Arrays {
            face_offsets: vec![0],
            ..Arrays::default()
        };
        t.visit(
            &Selection::All,
            Order::Id,
            |c| {
                let faces: Vec<(i64, f64, [f64; 3], i32)> = c
                    .faces
                    .iter()
                    .enumerate()
                    .map(|(i, f)| {
                        (
                            f.neighbor,
                            f.area,
                            f.normal,
                            c.face_vertices(i).len() as i32,
                        )
                    })
                    .collect();
                (
                    c.id,
                    c.volume,
                    c.area,
                    c.centroid,
                    [c.n_faces() as i32, c.n_vertices() as i32, c.n_edges as i32],
                    c.touches_wall,
                    faces,
                )
            },
            |(id, v, ar, cen, cnt, w, faces)| {
                a.ids.push(i64::from(id));
                a.volumes.push(v);
                a.areas.push(ar);
                a.centroids.push(cen);
                a.counts.push(cnt);
                a.wall.push(w);
                for (nb, fa, nor, nv) in faces {
                    a.face_neighbors.push(nb);
                    a.face_areas.push(fa);
                    a.face_normals.push(nor);
                    a.face_n_vertices.push(nv);
                }
                a.face_offsets.push(a.face_neighbors.len() as i64);
                Ok(())
            },
        )
        .expect("visit");
        (a, build, t0.elapsed().as_secs_f64() - build)
    });
    let vsum: f64 = a.volumes.iter().sum();
    println!(
        "{{\"n\": {n}, \"seed\": {seed}, \"threads\": {}, \"build_seconds\": {build:.4}, \"visit_seconds\": {visit:.4}, \"seconds\": {:.4}, \"faces\": {}, \"volume_sum\": {vsum}, \"array_bytes\": {}}}",
        pool.current_num_threads(),
        build + visit,
        a.face_neighbors.len(),
        a.bytes()
    );
}
