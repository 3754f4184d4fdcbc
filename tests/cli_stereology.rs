//! `vorocosm stereology` on exact sections: interface and bad input.

mod cli_common;
use cli_common::bin;

#[test]
fn small_run_reports_the_documented_keys_and_files() {
    let dir = std::env::temp_dir().join(format!("vorocosm-stereo-{}", std::process::id()));
    let out = bin()
        .args([
            "stereology",
            "--poisson",
            "4000",
            "--amplify",
            "1.2",
            // The side reading: a guard of 0.1 side per face. The volume reading's guard
            // (0.031 side per face, half a seed spacing for 4,000 seeds) lets the walls cut the
            // boundary cells, which biases `mean_sides_all` low (5.92).
            "--amplify-of",
            "side",
            "--triples",
            "3",
            "--bins",
            "20",
            "--summary",
            "--out-dir",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "polygons",
        "ks_dmax_area",
        "models",
        "mean_sides_all",
        "mean_sides_interior",
    ] {
        assert!(j.get(k).is_some(), "missing {k}");
    }
    let n = j["polygons"].as_u64().unwrap();
    assert!(n > 1000, "{n}");
    let d = j["ks_dmax_area"].as_f64().unwrap();
    assert!(d > 0.0 && d < 1.0);
    // Mean number of sides of all sections is 6 exactly in expectation.
    let s = j["mean_sides_all"].as_f64().unwrap();
    assert!((s - 6.0).abs() < 0.05, "{s}");
    assert!(!j["models"].as_array().unwrap().is_empty());
    for f in [
        "summary.json",
        "moments.csv",
        "chi2.csv",
        "hist_area.png",
        "hist_area.svg",
    ] {
        assert!(dir.join(f).exists(), "missing {f}");
    }
}

#[test]
fn tables_in_ecsv_and_fits_carry_the_run_and_equal_the_csv() {
    let base = std::env::temp_dir().join(format!("vorocosm-stereo-fmt-{}", std::process::id()));
    let run = |fmt: &str| {
        let dir = base.join(fmt);
        let out = bin()
            .args([
                "stereology",
                "--poisson",
                "3000",
                "--amplify",
                "1.2",
                "--triples",
                "2",
                "--bins",
                "10",
                "--format",
                fmt,
                "--out-dir",
            ])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    };
    let (c, e, f) = (run("csv"), run("ecsv"), run("fits"));
    for stem in [
        "moments",
        "chi2",
        "hist_area",
        "hist_normalized_area",
        "df_area",
    ] {
        let csv = std::fs::read_to_string(c.join(format!("{stem}.csv"))).unwrap();
        let ecsv = std::fs::read_to_string(e.join(format!("{stem}.ecsv"))).unwrap();
        assert!(ecsv.starts_with("# %ECSV 1.0"), "{stem}");
        assert!(ecsv.contains("- {triples: 2}") && ecsv.contains("seed_source: poisson 3000"));
        // The ECSV body is the CSV table (same header, same shortest round-trip numbers).
        let body: Vec<&str> = ecsv.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(body, csv.lines().collect::<Vec<_>>(), "{stem}");
        let fits = std::fs::read(f.join(format!("{stem}.fits"))).unwrap();
        assert!(
            fits.starts_with(b"SIMPLE  =                    T"),
            "{stem}"
        );
        assert_eq!(fits.len() % 2880, 0, "{stem}");
    }
    assert!(!c.join("moments.ecsv").exists() && !e.join("moments.csv").exists());
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn bad_parameters_exit_2() {
    for args in [
        vec!["stereology", "--poisson", "100", "--triples", "0"],
        vec!["stereology", "--poisson", "100", "--bins", "1"],
        vec!["stereology", "--poisson", "1"],
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error:") && !err.contains("panicked"),
            "{err}"
        );
    }
}
