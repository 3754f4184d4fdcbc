//! The `reproduce` phase "correlation functions" on a small configuration: the files it
//! writes, the SDSS step saying it was skipped when the file is absent, and the physics that
//! must come out whatever the seed: galaxies on thin faces (sheets) have ξ ∝ r^−γ with γ near 1
//! well below the cell size and edges (lines) near 2; the vertex pair correlation of a
//! Poisson–Voronoi tessellation is a damped oscillation (negative near one seed spacing,
//! positive near 1.5); bad configurations are refused before anything runs.

use vorocosm::clustering::voronoi::StructureXiConfig;
use vorocosm::reproduce::clustering::{report_md, run_clustering, ClusteringConfig};

fn small() -> ClusteringConfig {
    ClusteringConfig {
        structures: StructureXiConfig {
            galaxies: 8000,
            realisations: 2,
            fit: (0.5, 4.0),
            ..StructureXiConfig::default()
        },
        vertex_seeds: 4000,
        vertex_rmax: 2.5,
        vertex_bins: 25,
        sdss_random_factor: 1.0,
        lattice_pixels: vec![40],
    }
}

#[test]
fn small_run_writes_its_files_and_skips_absent_sdss() {
    let out = std::env::temp_dir().join(format!("vorocosm-clustering-rep-{}", std::process::id()));
    let cfg = small();
    cfg.validate().unwrap();
    let missing = out.join("no-such-sdss.fits");
    let o = run_clustering(&cfg, 7, &out, Some(&missing)).unwrap();
    for f in [
        "structures_xi.csv",
        "structures_xi.png",
        "structures_xi.svg",
        "vertex_xi.csv",
    ] {
        assert!(out.join("clustering").join(f).is_file(), "{f} missing");
    }
    assert!(out.join("clustering/lattice_xi.csv").is_file());
    let why = o.sdss.as_ref().unwrap_err();
    assert!(
        why.starts_with("skipped") && why.contains("no-such-sdss.fits"),
        "{why}"
    );
    assert!(report_md(&o).contains("skipped"));
    // Sheets and lines well below the cell size (seed spacing 42 Mpc).
    let thin = &o.structures[0];
    let edges = &o.structures[2];
    assert_eq!(thin.fitted, (2, 2));
    assert!(
        (0.8..1.3).contains(&thin.gamma.0),
        "thin faces γ = {:?}",
        thin.gamma
    );
    assert!(
        (1.6..2.2).contains(&edges.gamma.0),
        "edges γ = {:?}",
        edges.gamma
    );
    // The vertex pair correlation: a damped oscillation.
    let (r, xi, _) = &o.vertex_xi;
    let at = |lo: f64, hi: f64| -> Vec<f64> {
        r.iter()
            .zip(xi)
            .filter(|(r, _)| **r >= lo && **r <= hi)
            .map(|(_, x)| *x)
            .collect()
    };
    assert!(at(0.0, 0.3).iter().all(|&x| x > 0.5));
    assert!(
        at(0.7, 0.95).iter().all(|&x| x < -0.05),
        "{:?}",
        at(0.7, 0.95)
    );
    assert!(
        at(1.45, 1.7).iter().all(|&x| x > 0.02),
        "{:?}",
        at(1.45, 1.7)
    );
    // The lattice comparison ran and found face pixels.
    assert_eq!(o.lattice.len(), 1);
    assert!(o.lattice[0].face_pixels > 1000.0);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn bad_configurations_are_refused() {
    let mut c = small();
    c.structures.bins = (0.5, 60.0, 12); // rmax beyond half the 96.24 Mpc box
    assert!(c.validate().is_err());
    let mut c = small();
    c.vertex_rmax = 100.0;
    assert!(c.validate().is_err());
    let mut c = small();
    c.lattice_pixels = vec![1];
    assert!(c.validate().is_err());
    let mut c = small();
    c.structures.realisations = 0;
    assert!(c.validate().is_err());
}
