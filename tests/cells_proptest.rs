//! Property tests: random, clustered and near-cospherical seed sets, walls and periodic.
//!
//! Coordinates are drawn on integer grids scaled by 2^-k, so exact degeneracies (cospherical
//! and coplanar seeds, seeds on walls) are generated on purpose.

use proptest::prelude::*;
use vorocosm::cells::validate::validate_tessellation;
use vorocosm::prelude::*;

fn check(xyz: Vec<[f64; 3]>, periodic: bool) -> std::result::Result<(), TestCaseError> {
    let mut uniq = xyz.clone();
    uniq.sort_by(|a, b| a.partial_cmp(b).unwrap());
    uniq.dedup();
    prop_assume!(uniq.len() >= 2);
    let d = if periodic {
        Domain::periodic([0.0; 3], [1.0; 3])
    } else {
        Domain::cube(1.0)
    };
    let t =
        Tessellation::new(SeedSet::new(uniq), d).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let r = match validate_tessellation(&t) {
        Ok(r) => r,
        // The documented refusal: a tiny periodic box where cells touch several images of the
        // same seeds exactly degenerately. A refusal is an error, never a wrong answer.
        Err(Error::UnresolvedDegeneracy { .. }) if periodic => return Ok(()),
        Err(e) => return Err(TestCaseError::fail(e.to_string())),
    };
    let rel = (r.volume_sum - 1.0).abs();
    prop_assert!(rel < 1e-12, "volume sum {}", r.volume_sum);
    prop_assert_eq!(r.max_twin_area_rel_diff, 0.0);
    Ok(())
}

/// Points on a grid of 2^bits per side in [0, 1) (walls included for bits small).
fn grid_points(bits: u32, max: usize) -> impl Strategy<Value = Vec<[f64; 3]>> {
    let m = 1u32 << bits;
    prop::collection::vec((0..m, 0..m, 0..m), 2..max).prop_map(move |v| {
        v.into_iter()
            .map(|(a, b, c)| {
                [
                    a as f64 / m as f64,
                    b as f64 / m as f64,
                    c as f64 / m as f64,
                ]
            })
            .collect()
    })
}

fn uniform_points(max: usize) -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec((0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64), 2..max)
        .prop_map(|v| v.into_iter().map(|(a, b, c)| [a, b, c]).collect())
}

/// Points clustered around a few centres with tiny spreads (near-duplicates).
fn clustered_points() -> impl Strategy<Value = Vec<[f64; 3]>> {
    (
        prop::collection::vec((0.1..0.9f64, 0.1..0.9f64, 0.1..0.9f64), 1..4),
        prop::collection::vec((0usize..4, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), 2..30),
        -12i32..-3,
    )
        .prop_map(|(c, pts, e)| {
            let s = 2f64.powi(e);
            pts.into_iter()
                .map(|(k, a, b, d)| {
                    let o = c[k % c.len()];
                    [o.0 + a * s, o.1 + b * s, o.2 + d * s]
                })
                .collect()
        })
}

/// Points on a sphere-ish lattice: integer points with the same |p - c|² (exactly cospherical).
fn cospherical_points() -> impl Strategy<Value = Vec<[f64; 3]>> {
    (
        prop::sample::subsequence(
            vec![
                [1, 2, 2],
                [2, 1, 2],
                [2, 2, 1],
                [-1, 2, 2],
                [1, -2, 2],
                [1, 2, -2],
                [3, 0, 0],
                [0, 3, 0],
                [0, 0, 3],
                [-3, 0, 0],
                [0, -3, 0],
                [0, 0, -3],
                [-2, -2, 1],
                [2, -1, -2],
                [-2, 1, -2],
            ],
            5..15,
        ),
        prop::bool::ANY,
    )
        .prop_map(|(v, centre)| {
            let mut out: Vec<[f64; 3]> = v
                .into_iter()
                .map(|p: [i32; 3]| {
                    [
                        0.5 + p[0] as f64 / 8.0,
                        0.5 + p[1] as f64 / 8.0,
                        0.5 + p[2] as f64 / 8.0,
                    ]
                })
                .collect();
            if centre {
                out.push([0.5, 0.5, 0.5]);
            }
            out
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn grid_walls(p in grid_points(3, 40)) { check(p, false)?; }

    #[test]
    fn grid_periodic(p in grid_points(3, 40)) { check(p, true)?; }

    #[test]
    fn coarse_grid_heavy_degeneracy(p in grid_points(1, 9), periodic in prop::bool::ANY) { check(p, periodic)?; }

    #[test]
    fn uniform_walls(p in uniform_points(60)) { check(p, false)?; }

    #[test]
    fn uniform_periodic(p in uniform_points(60)) { check(p, true)?; }

    #[test]
    fn clustered(p in clustered_points(), periodic in prop::bool::ANY) { check(p, periodic)?; }

    #[test]
    fn cospherical(p in cospherical_points(), periodic in prop::bool::ANY) { check(p, periodic)?; }
}

#[test]
fn walls_never_leave_ties_unresolved() {
    // With walls every plane has a distinct generator, so every tie is resolved: an unresolved
    // one would make validate_tessellation return UnresolvedDegeneracy. Seeds on walls included.
    for bits in 1..4u32 {
        let m = 1u32 << bits;
        let mut pts = Vec::new();
        for a in 0..m {
            for b in 0..m {
                for c in 0..m {
                    pts.push([
                        a as f64 / m as f64,
                        b as f64 / m as f64,
                        c as f64 / m as f64,
                    ]);
                }
            }
        }
        let t = Tessellation::new(SeedSet::new(pts), Domain::cube(1.0)).unwrap();
        let r = validate_tessellation(&t).unwrap();
        assert!((r.volume_sum - 1.0).abs() < 1e-12);
    }
}

/// Regression (proptest, grid_walls): a seed exactly at a box corner; its wall faces contain the
/// seed, which the outward-normal check must accept.
#[test]
fn grid_walls_proptest_1_seed_on_corner() {
    check(vec![[0.0, 0.0, 0.0], [0.0, 0.0, 0.125]], false).unwrap();
}

/// Regression (proptest, clustered): four seeds within 3e-4 of each other and nearly coplanar;
/// ill-conditioned vertices must still give volumes summing to the box to 1e-12.
#[test]
fn clustered_proptest_1_ill_conditioned_vertices() {
    let mut p = vec![
        [0.46935989919390103, 0.10394902327787803, 0.1],
        [0.4693241637531675, 0.10426201241954562, 0.1],
        [0.46908823429603935, 0.10412219803874286, 0.1],
        [0.4693241637531675, 0.10412219803874286, 0.09983870514589185],
        [0.1, 0.1, 0.5717647525394927],
    ];
    p.sort_by(|a, b| a.partial_cmp(b).unwrap());
    check(p, false).unwrap();
}

/// Regression (proptest, grid_periodic): two seeds in a unit periodic box on a 1/8 grid: cells
/// touch several images of the same two seeds exactly degenerately; the engine must refuse
/// with `UnresolvedDegeneracy` rather than return inconsistent cells.
#[test]
fn grid_periodic_proptest_1_two_seeds_refused() {
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let t = Tessellation::new(
        SeedSet::new(vec![[0.625, 0.0, 0.375], [0.5, 0.375, 0.25]]),
        d,
    )
    .unwrap();
    let r = validate_tessellation(&t);
    assert!(
        matches!(r, Err(Error::UnresolvedDegeneracy { .. })),
        "{r:?}"
    );
}
