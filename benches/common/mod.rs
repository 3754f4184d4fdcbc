//! Seed sets shared by the benches and `examples/throughput.rs`: the extreme clustered case of
//! issue 11 and the SDSS DR7 volume-limited sample.
#![allow(dead_code)]

use vorocosm::prelude::*;

/// `n` seeds in the unit box, 1 % uniform and 99 % in a box `1e-6` wide at its centre.
pub fn tight_cluster(n: usize, seed: u64) -> (SeedSet, Domain) {
    let d = Domain::walls([0.0; 3], [1.0; 3]);
    let m = (n / 100).max(1);
    let mut xyz = SeedSet::poisson(m, &d.bounds, seed).unwrap().xyz;
    let c = Aabb::new([0.5; 3], [0.5 + 1e-6; 3]);
    xyz.extend(SeedSet::poisson(n - m, &c, seed + 1).unwrap().xyz);
    (SeedSet::new(xyz), d)
}

/// The SDSS DR7 volume-limited sample (`../shared/data/sdss-dr7-vollim.fits`, or the file named
/// by `VOROCOSM_SDSS`) in Cartesian coordinates: `D = c z / H0` in Mpc/h (c = 299792.458 km/s,
/// H0 = 100 h km/s/Mpc), ra/dec in degrees; the box is the bounding box grown by 1 Mpc/h on
/// each side. `None` (with a message on stderr) when the file is absent.
pub fn sdss(periodic: bool) -> Option<(SeedSet, Domain)> {
    sdss_in(periodic, false)
}

/// The SDSS sample in its bounding box + 1 padded to a cube (as `scripts/bench_voropp.sh`
/// gives it to voro++): the survey fills ~31 % of the box.
pub fn sdss_cube(periodic: bool) -> Option<(SeedSet, Domain)> {
    sdss_in(periodic, true)
}

fn sdss_in(periodic: bool, cube: bool) -> Option<(SeedSet, Domain)> {
    let path = std::env::var("VOROCOSM_SDSS")
        .unwrap_or_else(|_| "../shared/data/sdss-dr7-vollim.fits".into());
    if !std::path::Path::new(&path).exists() {
        eprintln!("SDSS sample not found at {path}: its rows are skipped");
        return None;
    }
    let t = vorocosm::io::fits::read_bintable(&path).ok()?;
    let (z, ra, dec) = (
        t.scalar_column("z").ok()?,
        t.scalar_column("ra").ok()?,
        t.scalar_column("dec").ok()?,
    );
    let xyz: Vec<[f64; 3]> = (0..z.len())
        .map(|i| {
            let d = 299_792.458 * z[i] / 100.0;
            let (a, b) = (ra[i].to_radians(), dec[i].to_radians());
            [d * b.cos() * a.cos(), d * b.cos() * a.sin(), d * b.sin()]
        })
        .collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &xyz {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let (lo, mut hi) = (lo.map(|x| x - 1.0), hi.map(|x| x + 1.0));
    if cube {
        let side = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        hi = std::array::from_fn(|k| lo[k] + side);
    }
    let d = if periodic {
        Domain::periodic(lo, hi)
    } else {
        Domain::walls(lo, hi)
    };
    Some((SeedSet::new(xyz), d))
}
