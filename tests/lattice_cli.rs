//! `vorocosm lattice`: modes, outputs, and bad input (one line, exit 2, no partial output).

#[path = "cli_common/mod.rs"]
mod cli_common;
use cli_common::{bin, fails, run_json, tmp};

#[test]
fn plane_comparison_reports_errors_and_convergence() {
    let j = run_json(&[
        "lattice",
        "--poisson",
        "3000",
        "--amplify",
        "1.2",
        "--pixels",
        "50,100,200",
        "--plane",
        "0,0,1,0.5",
        "--plane",
        "1,1,0,1",
        "--compare",
        "--summary",
    ]);
    assert_eq!(j["amplify_of"], "volume");
    assert_eq!(j["pixels"], 200);
    let c = &j["compare"];
    for k in ["errors", "distribution", "lattice_seconds", "exact_seconds"] {
        assert!(c.get(k).is_some(), "missing {k}");
    }
    let d = &c["distribution"];
    assert!(d["exact"]["n"].as_u64().unwrap() > 100);
    assert_eq!(d["merged"], 0);
    let order = j["convergence"]["order_mean_abs_over_mean"]
        .as_f64()
        .unwrap();
    assert!(order > 1.0 && order < 2.2, "{order}");
    assert_eq!(j["convergence"]["runs"].as_array().unwrap().len(), 3);
}

#[test]
fn the_amplify_readings_put_different_seed_fractions_inside() {
    // Volume reading: 1/1.2 of the seeds inside; side reading: 1/1.728.
    for (of, lo, hi) in [("volume", 1580, 1750), ("side", 1090, 1230)] {
        let j = run_json(&[
            "cells",
            "--poisson",
            "2000",
            "--amplify",
            "1.2",
            "--amplify-of",
            of,
            "--summary",
        ]);
        let n = j["cells"].as_u64().unwrap();
        assert!((lo..hi).contains(&n), "{of}: {n}");
        assert_eq!(j["amplify_of"], of);
    }
}

#[test]
fn volume_mode_writes_face_pixels_and_tables() {
    let dir = tmp("lattice-out");
    let faces = tmp("faces.csv");
    let out = bin()
        .args([
            "lattice",
            "--poisson",
            "300",
            "--pixels",
            "30",
            "--compare",
            "--out-dir",
        ])
        .arg(&dir)
        .arg("--faces-out")
        .arg(&faces)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty(), "no --summary: nothing on stdout");
    let text = std::fs::read_to_string(&faces).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,y,z,i,j,k,cell,distance"));
    let n = lines.count();
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["volume"]["face_pixels"].as_u64().unwrap() as usize, n);
    assert!(s["volume"]["displacement"]["max"].as_f64().unwrap() <= 1.0 + 1e-9);
}

#[test]
fn slice_sphere_and_thick_modes_run() {
    let j = run_json(&[
        "lattice",
        "--poisson",
        "2000",
        "--amplify",
        "1.2",
        "--pixels",
        "80",
        "--slice",
        "0,75,3",
        "--galaxies",
        "100",
        "--summary",
    ]);
    assert_eq!(j["slice"]["galaxies"], 100);
    assert!(j["slice"]["face_pixels"].as_u64().unwrap() > 100);
    // More galaxies than face pixels: one clear line, not a silently smaller sample.
    fails(
        &[
            "lattice",
            "--poisson",
            "200",
            "--pixels",
            "30",
            "--slice",
            "0,75,3",
            "--galaxies",
            "1000000",
            "--summary",
        ],
        "face pixels",
    );
    let j = run_json(&[
        "lattice",
        "--poisson",
        "500",
        "--pixels",
        "60",
        "--sphere",
        "0.5,0.5,0.5,0.3",
        "--summary",
    ]);
    assert!(
        j["compare"]["total_solid_angle_error"]
            .as_f64()
            .unwrap()
            .abs()
            < 1e-9
    );
    let j = run_json(&[
        "lattice",
        "--poisson",
        "12",
        "--amplify",
        "1.2",
        "--pixels",
        "40",
        "--thick",
        "0.02",
        "--summary",
    ]);
    let t = &j["thick"];
    assert!(t["mean_p_paper"].as_f64().unwrap() > 0.0);
    assert!(t["rms_difference"].as_f64().unwrap() < 1.0);
}

#[test]
fn bad_input_exits_2_with_one_line_and_no_files() {
    let base = ["lattice", "--poisson", "100"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--pixels", "1"], "pixels"),
        (vec!["--pixels", "2.5"], "pixels"),
        (vec!["--pixels", "abc"], "pixels"),
        (vec!["--pixels", "50", "--plane", "0,0,1,7"], "does not cut"),
        (vec!["--pixels", "50", "--plane", "0,0,1"], "4 numbers"),
        (
            vec!["--pixels", "50", "--sphere", "0.5,0.5,0.5,0.9"],
            "sphere",
        ),
        (vec!["--pixels", "50,60"], "several --pixels"),
        (
            vec!["--pixels", "2000", "--thick", "0.1", "--max-memory", "1G"],
            "GB",
        ),
        (vec!["--pixels", "100000", "--max-memory", "512M"], "GB"),
        (vec!["--pixels", "50", "--thick", "-1"], "sigma"),
        (vec!["--pixels", "50", "--galaxies", "5"], "--slice"),
        // A billion random triples: refused by the memory check (it aborted on allocation).
        (
            vec!["--pixels", "50", "--triples", "1000000000", "--compare"],
            "planes",
        ),
    ];
    let dir = tmp("bad-out");
    for (extra, needle) in cases {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra);
        let d = dir.display().to_string();
        args.extend(["--out-dir", d.as_str()]);
        fails(&args, needle);
        assert!(!dir.exists(), "{args:?} left {}", dir.display());
    }
}
