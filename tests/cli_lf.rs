//! The `vorocosm lf` command line: exact interface, outputs and error handling.

mod cli_common;
use cli_common::{bin, run_json, tmp};

use std::path::PathBuf;
use vorocosm::cosmo::lf::LuminosityFunction;
use vorocosm::cosmo::nz;
use vorocosm::cosmo::photometry::flux_from_apparent;
use vorocosm::cosmo::Cosmology;

fn reference() -> serde_json::Value {
    serde_json::from_str(include_str!("../fixtures/cosmo/reference.json")).unwrap()
}

#[test]
fn nz_prints_the_maximum_and_writes_the_curve() {
    let csv = tmp("nz.csv");
    let j = run_json(&[
        "lf",
        "nz",
        "--lf",
        "schechter",
        "--mag-bright",
        "15.27",
        "--mag-faint",
        "15.65",
        "--hubble-h",
        "0.623",
        "--points",
        "200",
        "--zmax",
        "0.2",
        "--out",
        csv.to_str().unwrap(),
        "--summary",
    ]);
    let want = reference()["zmax_band"][0]["z_pos_max"].as_f64().unwrap(); // Schechter 15.27–15.65
    let zn = j["z_pos_max_numeric"].as_f64().unwrap();
    assert!((zn / want - 1.0).abs() < 1e-8, "{zn} vs {want}");
    let za = j["z_pos_max_analytic"].as_f64().unwrap();
    assert!(j["z_pos_max_analytic_at_flux_max"].as_f64().unwrap() < zn);
    assert!(zn < j["z_pos_max_analytic_at_flux_min"].as_f64().unwrap());
    assert!((za / zn - 1.0).abs() < 0.01);
    let fmin = j["flux_min"].as_f64().unwrap();
    let fmax = j["flux_max"].as_f64().unwrap();
    assert!((fmin / flux_from_apparent(15.65, 5.33) - 1.0).abs() < 1e-14);
    assert!((fmax / flux_from_apparent(15.27, 5.33) - 1.0).abs() < 1e-14);
    // The CSV: header z,n, 200 rows, values equal to the closed form of N(z).
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("z,n"));
    let lf = LuminosityFunction::schechter_2dfgrs();
    let c = Cosmology::euclidean(1.0).unwrap();
    let mut rows = 0;
    for l in lines {
        let (z, n) = l.split_once(',').unwrap();
        let (z, n): (f64, f64) = (z.parse().unwrap(), n.parse().unwrap());
        let e = nz::n_z_closed_form(&lf, z, fmin, fmax, &c).unwrap();
        assert!((n / e - 1.0).abs() < 1e-8, "z={z}: {n} vs {e}");
        rows += 1;
    }
    assert_eq!(rows, 200);
}

#[test]
fn nz_of_all_three_lfs_and_overrides() {
    for lf in ["schechter", "ml", "gengamma"] {
        let j = run_json(&[
            "lf",
            "nz",
            "--lf",
            lf,
            "--mag-bright",
            "15.02",
            "--mag-faint",
            "15.31",
            "--summary",
        ]);
        let zn = j["z_pos_max_numeric"].as_f64().unwrap();
        assert!(zn > 0.02 && zn < 0.04, "{lf}: {zn}");
    }
    // ml and gengamma with k = 1/a coincide.
    let a = run_json(&[
        "lf",
        "nz",
        "--lf",
        "ml",
        "--mag-bright",
        "15",
        "--mag-faint",
        "16",
        "--exponent-a",
        "1.5",
        "--shape-c",
        "0.3",
        "--summary",
    ]);
    let b = run_json(&[
        "lf",
        "nz",
        "--lf",
        "gengamma",
        "--mag-bright",
        "15",
        "--mag-faint",
        "16",
        "--shape-k",
        "2/3",
        "--shape-c",
        "0.3",
        "--summary",
    ]);
    let (za, zb) = (
        a["z_pos_max_numeric"].as_f64().unwrap(),
        b["z_pos_max_numeric"].as_f64().unwrap(),
    );
    assert!((za / zb - 1.0).abs() < 1e-9, "{za} {zb}");
    // Overrides are honoured: a brighter M* moves the maximum outwards by 10^{0.2 ΔM}.
    let s0 = run_json(&[
        "lf",
        "nz",
        "--lf",
        "schechter",
        "--mag-bright",
        "15",
        "--mag-faint",
        "15.001",
        "--summary",
    ]);
    let s1 = run_json(&[
        "lf",
        "nz",
        "--lf",
        "schechter",
        "--mag-bright",
        "15",
        "--mag-faint",
        "15.001",
        "--abs-mag-star",
        "-20.79",
        "--summary",
    ]);
    let r = s1["z_pos_max_analytic"].as_f64().unwrap() / s0["z_pos_max_analytic"].as_f64().unwrap();
    assert!((r - 10f64.powf(0.2)).abs() < 1e-12);
}

#[test]
fn completeness_prints_z_complete_and_writes_the_curve() {
    let csv = tmp("eps.csv");
    let j = run_json(&[
        "lf",
        "completeness",
        "--mag-limit",
        "19.61",
        "--out",
        csv.to_str().unwrap(),
        "--summary",
    ]);
    let want = reference()["z_complete_2dfgrs_mmax_minus16"]
        .as_f64()
        .unwrap();
    assert!((j["z_complete"].as_f64().unwrap() / want - 1.0).abs() < 1e-13);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("z,epsilon"));
    let vals: Vec<(f64, f64)> = lines
        .map(|l| {
            let (a, b) = l.split_once(',').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect();
    assert_eq!(vals.len(), 300);
    for (z, e) in &vals {
        assert!((0.0..=100.0).contains(e));
        if *z <= want {
            assert_eq!(*e, 100.0);
        } else {
            assert!(*e < 100.0);
        }
    }
    // h does not change the completeness redshift.
    let k = run_json(&[
        "lf",
        "completeness",
        "--mag-limit",
        "19.61",
        "--hubble-h",
        "0.623",
        "--summary",
    ]);
    assert!((k["z_complete"].as_f64().unwrap() / want - 1.0).abs() < 1e-12);
}

#[test]
fn bad_input_exits_with_code_2_and_one_line() {
    let cases: &[&[&str]] = &[
        &[
            "lf",
            "nz",
            "--lf",
            "schechter",
            "--mag-bright",
            "15.65",
            "--mag-faint",
            "15.27",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "schechter",
            "--mag-bright",
            "15",
            "--mag-faint",
            "15",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "schechter",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--hubble-h",
            "0",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "schechter",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--hubble-h",
            "-0.7",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "schechter",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--alpha",
            "-2.2",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "schechter",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--phistar",
            "0",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "ml",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--exponent-a",
            "0",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "ml",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--shape-c",
            "-1",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "gengamma",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--shape-k",
            "-0.5",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "gengamma",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--alpha",
            "-1",
        ],
        &[
            "lf",
            "nz",
            "--lf",
            "schechter",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--zmax",
            "0.001",
        ],
        &[
            "lf",
            "completeness",
            "--mag-limit",
            "19.61",
            "--abs-mag-bright",
            "-16",
            "--abs-mag-faint",
            "-22",
        ],
        &[
            "lf",
            "completeness",
            "--mag-limit",
            "19.61",
            "--hubble-h",
            "0",
        ],
    ];
    for args in cases {
        let out = bin().args(*args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error"), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn sample_nz_reads_the_sdss_sample_when_present() {
    let data = PathBuf::from("../shared/data/sdss-dr7-vollim.fits");
    if !data.exists() {
        println!("skipped: ../shared/data/sdss-dr7-vollim.fits not found");
        return;
    }
    let (png, svg, csv) = (tmp("s.png"), tmp("s.svg"), tmp("s.csv"));
    let j = run_json(&[
        "lf",
        "sample-nz",
        "--figure",
        png.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
        "--summary",
    ]);
    assert_eq!(j["n"].as_u64(), Some(120_606));
    assert!((j["z_max"].as_f64().unwrap() - 0.107).abs() < 1e-6);
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    // The histogram written equals the one computed independently in Python (50 bins, [0, max z],
    // same double-precision bin arithmetic).
    let r: serde_json::Value =
        serde_json::from_str(include_str!("../fixtures/cosmo/sdss_reference.json")).unwrap();
    let want: Vec<u64> = r["z_hist_50_0_zmax"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    let got: Vec<u64> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert_eq!(got.iter().sum::<u64>(), 120_606);
    assert_eq!(got, want);
}

#[test]
fn nz_figure_draws_the_presets() {
    let (png, svg) = (tmp("f.png"), tmp("f.svg"));
    let j = run_json(&[
        "lf",
        "nz-figure",
        "--mag-bright",
        "15.27",
        "--mag-faint",
        "15.65",
        "--lfs",
        "schechter,ml,gengamma",
        "--figure",
        png.to_str().unwrap(),
        "--summary",
    ]);
    let c = j["curves"].as_array().unwrap();
    assert_eq!(c.len(), 3);
    let want = reference()["zmax_band"][0]["z_pos_max"].as_f64().unwrap();
    assert!((c[0]["z_pos_max_numeric"].as_f64().unwrap() / want - 1.0).abs() < 1e-8);
    // M–L and its generalized-gamma twin have the same maximum.
    let (a, b) = (
        c[1]["z_pos_max_numeric"].as_f64().unwrap(),
        c[2]["z_pos_max_numeric"].as_f64().unwrap(),
    );
    assert!((a / b - 1.0).abs() < 1e-9);
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    let out = bin()
        .args([
            "lf",
            "nz-figure",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--lfs",
            "foo",
        ])
        .args(["--figure", png.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
