//! Real catalogs in: the SDSS DR7 volume-limited sample (FITS, sky columns) tessellated
//! directly, with the cells touching the survey boundary flagged. Skipped (with a message) when
//! `../shared/data/sdss-dr7-vollim.fits` is absent. The default test takes a 40° × 25° patch;
//! the whole sample: `cargo test --release --test catalogs_real -- --ignored`.

use std::path::Path;
use vorocosm::catalogs::real::{cell_on_boundary, padded_bounds, read_table};
use vorocosm::catalogs::sky::{cartesian_from_redshifts, SkyCosmology};
use vorocosm::catalogs::Survey;
use vorocosm::cells::{Domain, Tessellation};
use vorocosm::seeds::SeedSet;

fn data() -> Option<std::path::PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/sdss-dr7-vollim.fits");
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipped: {} is absent", p.display());
        None
    }
}

fn run(patch: Option<((f64, f64), (f64, f64))>) {
    let Some(p) = data() else { return };
    let t = read_table(&p).unwrap();
    let (ra, dec, z) = (
        t.column("ra").unwrap(),
        t.column("dec").unwrap(),
        t.column("z").unwrap(),
    );
    let keep: Vec<usize> = (0..ra.len())
        .filter(|&i| match patch {
            Some(((a0, a1), (d0, d1))) => ra[i] >= a0 && ra[i] < a1 && dec[i] >= d0 && dec[i] < d1,
            None => true,
        })
        .collect();
    let pick = |c: &[f64]| -> Vec<f64> { keep.iter().map(|&i| c[i]).collect() };
    let (ra, dec, z) = (pick(ra), pick(dec), pick(z));
    assert_eq!(t.len(), 120_606);
    let c = SkyCosmology::euclidean(1.0).unwrap();
    let pts = cartesian_from_redshifts(&ra, &dec, &z, &c, &[0.0; 3]).unwrap();
    let b = padded_bounds(&pts);
    let survey = Survey::sdss([0.0; 3], b, &ra, &dec, &z, &c).unwrap();
    let tess = Tessellation::new(SeedSet::new(pts.clone()), Domain::walls(b.lo, b.hi)).unwrap();
    let mut flagged = 0usize;
    let mut vol = 0.0;
    let mut n = 0usize;
    for cell in tess.cells() {
        let cell = cell.unwrap();
        n += 1;
        vol += cell.volume;
        assert!(cell.volume > 0.0);
        let f = cell_on_boundary(&cell, &survey);
        if f {
            flagged += 1;
        } else {
            // An unflagged cell lies wholly in the survey: no wall, every vertex inside.
            assert!(!cell.touches_wall);
            assert!(cell.vertices.iter().all(|v| survey.contains(v)));
        }
    }
    assert_eq!(n, pts.len());
    assert!((vol - b.volume()).abs() < 1e-9 * b.volume());
    let frac = flagged as f64 / n as f64;
    eprintln!(
        "{n} cells, {flagged} on the survey boundary ({:.1} %)",
        100.0 * frac
    );
    assert!(frac > 0.01 && frac < 0.6, "{frac}");
}

#[test]
fn sdss_patch_tessellates_with_boundary_flags() {
    run(Some(((150.0, 190.0), (5.0, 30.0))));
}

#[test]
#[ignore = "the whole SDSS DR7 sample: minutes on 2 loaded cores"]
fn sdss_whole_sample_tessellates_with_boundary_flags() {
    run(None);
}
