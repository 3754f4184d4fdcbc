//! The reliability promises of the command line (docs/reliability.md), one test per class:
//! sizes checked before allocating, output errors, staged outputs, signals, distinct paths, no
//! silent empty or infinite answers, bounded options, clear one-line messages, and the accuracy
//! of the summary path. The wider sweep is `scripts/hostile_cli.py`.

mod cli_common;
use cli_common::{bin, fails, run_json, tmp};
use std::path::{Path, PathBuf};
use std::process::Stdio;

/// A fresh empty folder for one test.
fn folder(name: &str) -> PathBuf {
    let d = tmp(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn entries(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Exit 2, one stderr line containing `needle`, and nothing left in `dir`.
fn fails_clean(args: &[&str], needle: &str, dir: &Path) {
    fails(args, needle);
    assert!(entries(dir).is_empty(), "{args:?} left {:?}", entries(dir));
}

#[test]
fn sizes_are_checked_before_allocating() {
    // Beyond 32-bit ids, overflowing u64, negative, fractional: refused before any allocation.
    fails(
        &["cells", "--poisson", "5000000000", "--summary"],
        "at most 4294967295",
    );
    fails(
        &["cells", "--poisson", "18446744073709551616", "--summary"],
        "too large",
    );
    fails(&["cells", "--poisson", "-5", "--summary"], "≥ 2");
    fails(
        &[
            "section",
            "--poisson",
            "100",
            "--triples",
            "-1",
            "--summary",
        ],
        "≥ 1",
    );
    fails(&["cells", "--poisson", "1.5", "--summary"], "whole number");
    fails(
        &[
            "cells",
            "--lattice",
            "sc",
            "--per-side",
            "3000000",
            "--summary",
        ],
        "seeds (seed ids are 32-bit)",
    );
    // The memory estimate against an explicit limit: the message gives both.
    fails(
        &[
            "cells",
            "--poisson",
            "1e7",
            "--max-memory",
            "64M",
            "--summary",
        ],
        "needs about",
    );
    let out = bin()
        .args([
            "cells",
            "--poisson",
            "1e7",
            "--max-memory",
            "64M",
            "--summary",
        ])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("900.7 MB") && e.contains("67.1 MB") && e.contains("--max-memory"),
        "{e}"
    );
    fails(
        &[
            "section",
            "--poisson",
            "1000",
            "--triples",
            "9223372036854775807",
            "--summary",
        ],
        "needs about",
    );
    // Exponent forms are counts.
    let j = run_json(&["cells", "--poisson", "1e3", "--summary"]);
    assert_eq!(j["cells"], 1000);
}

#[test]
fn output_errors_are_errors_and_a_closed_stdout_ends_quietly() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = bin()
        .args(["curve", "--list"])
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("stdout") && e.contains("No space"), "{e}");
    // A reader that leaves at once (`| true`): exit 141, nothing on stderr.
    for args in [
        vec!["cells", "--poisson", "20000", "--summary"],
        vec!["cells", "--poisson", "2000", "--out", "-"],
        vec!["curve", "--list"],
        vec!["--help"],
    ] {
        // The read end is closed before the child starts (no race with small outputs).
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = bin().args(&args).stdout(writer).output().unwrap();
        assert_eq!(out.status.code(), Some(141), "{args:?}");
        assert!(
            out.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn a_failed_run_leaves_no_output_file() {
    let d = folder("staged");
    let c = d.join("cells.csv");
    // The second table fails: the first, already complete, is not left behind either.
    fails_clean(
        &[
            "cells",
            "--poisson",
            "500",
            "--out",
            c.to_str().unwrap(),
            "--faces",
            "/dev/full",
        ],
        "/dev/full",
        &d,
    );
    let s = d.join("s.csv");
    fails_clean(
        &[
            "section",
            "--poisson",
            "500",
            "--triples",
            "1",
            "--out",
            s.to_str().unwrap(),
            "--polygons",
            "/dev/full",
        ],
        "/dev/full",
        &d,
    );
    let st = d.join("st");
    fails_clean(
        &[
            "stereology",
            "--poisson",
            "300",
            "--triples",
            "1",
            "--bins",
            "90000",
            "--out-dir",
            st.to_str().unwrap(),
        ],
        "exceeds",
        &d,
    );
    // A run that succeeds replaces the file in one rename: no staging file remains.
    let j = run_json(&[
        "cells",
        "--poisson",
        "500",
        "--out",
        c.to_str().unwrap(),
        "--summary",
    ]);
    assert_eq!(j["cells"], 500);
    assert_eq!(entries(&d), vec!["cells.csv".to_string()]);
    assert_eq!(std::fs::read_to_string(&c).unwrap().lines().count(), 501);
}

#[test]
fn interrupted_runs_remove_unfinished_outputs() {
    for (sig, code) in [("INT", 130), ("TERM", 143)] {
        let d = folder(&format!("signal-{sig}"));
        let out = d.join("big.csv");
        let child = bin()
            .args(["cells", "--poisson", "3e6", "--out", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Wait for the staging file, then interrupt.
        let t0 = std::time::Instant::now();
        while entries(&d).is_empty() && t0.elapsed().as_secs() < 120 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        assert!(!entries(&d).is_empty(), "no staging file appeared");
        let k = std::process::Command::new("kill")
            .args([format!("-{sig}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(k.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "SIG{sig}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("interrupted"), "{e}");
        assert!(entries(&d).is_empty(), "SIG{sig} left {:?}", entries(&d));
    }
}

#[test]
fn the_same_path_twice_and_output_equal_input_are_refused() {
    let d = folder("paths");
    let x = d.join("x.csv");
    let x2 = d.join(".").join("x.csv");
    fails_clean(
        &[
            "cells",
            "--poisson",
            "100",
            "--out",
            x.to_str().unwrap(),
            "--faces",
            x2.to_str().unwrap(),
        ],
        "name the same output file",
        &d,
    );
    let seeds = d.join("seeds.csv");
    let text = "x,y,z\n0.1,0.2,0.3\n0.7,0.6,0.5\n0.4,0.9,0.2\n";
    std::fs::write(&seeds, text).unwrap();
    fails(
        &[
            "cells",
            "--seeds",
            seeds.to_str().unwrap(),
            "--side",
            "1",
            "--out",
            seeds.to_str().unwrap(),
        ],
        "would overwrite the input",
    );
    assert_eq!(std::fs::read_to_string(&seeds).unwrap(), text);
    fails(
        &["cells", "--poisson", "100", "--out", "-", "--summary"],
        "standard output",
    );
}

#[test]
fn no_silent_empty_or_infinite_answers() {
    fails(
        &[
            "cells",
            "--poisson",
            "1000",
            "--amplify",
            "1e6",
            "--summary",
        ],
        "no seed lies in the analysis box",
    );
    fails(
        &["lf", "completeness", "--mag-limit", "1e300", "--summary"],
        "not a magnitude",
    );
    let d = folder("reproduce-batches");
    let cfg = d.join("cfg.json");
    std::fs::write(&cfg, r#"{"statistics_seeds": 1000, "batches": 5000}"#).unwrap();
    let out = d.join("out");
    fails(
        &[
            "reproduce",
            "--config",
            cfg.to_str().unwrap(),
            "--out-dir",
            out.to_str().unwrap(),
        ],
        "batches",
    );
    assert!(!out.exists());
    // Values near 1e-300: scaled before the variance test.
    let tiny = d.join("tiny.csv");
    let body: String = (1..=400)
        .map(|i| format!("{:e}\n", (i as f64 / 100.0) * 1e-300))
        .collect();
    std::fs::write(&tiny, format!("v\n{body}")).unwrap();
    let j = run_json(&[
        "fit",
        "--data",
        tiny.to_str().unwrap(),
        "--column",
        "v",
        "--models",
        "exp",
    ]);
    let m = &j["models"][0];
    assert!(m["chi2"].as_f64().unwrap().is_finite(), "{m}");
    assert!(
        (m["parameters"]["b"].as_f64().unwrap() / 2.005e-300 - 1.0).abs() < 0.05,
        "{m}"
    );
    // The far tail of a DF is 1, not a singularity.
    let v = run_json(&[
        "curve",
        "pvt-section-radius-df",
        "--param",
        "b=2.29",
        "--at",
        "100",
    ]);
    assert_eq!(v[0]["value"].as_f64(), Some(1.0));
}

#[test]
fn options_are_bounded() {
    let out = bin()
        .args([
            "cells",
            "--poisson",
            "1000",
            "--threads",
            "20000",
            "--summary",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("capped") && e.lines().count() == 1, "{e}");
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(j["threads"].as_u64().unwrap() <= 4 * 64);
    fails(
        &["stereology", "--poisson", "3000", "--bins", "10000000"],
        "at most 100000",
    );
    fails(
        &[
            "lf",
            "nz",
            "--lf",
            "schechter",
            "--mag-bright",
            "15",
            "--mag-faint",
            "16",
            "--points",
            "1e7",
            "--summary",
        ],
        "at most 100000",
    );
}

#[test]
fn messages_are_one_bounded_line() {
    fails(&["cells", "--bogus"], "unexpected argument '--bogus'");
    fails(&[], "a sub-command is required");
    fails(&["lf", "nz"], "required");
    // A tiny box is blamed on the box, not on a seed the user never gave.
    let out = bin()
        .args(["cells", "--poisson", "100", "--side", "1e-39", "--summary"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("--side") && e.contains("too small"), "{e}");
    // A huge value in the input is not echoed in full.
    let d = folder("long");
    let f = d.join("long.csv");
    std::fs::write(&f, format!("x,y,z\n{},1,1\n", "9".repeat(100_000))).unwrap();
    let out = bin()
        .args([
            "cells",
            "--seeds",
            f.to_str().unwrap(),
            "--side",
            "1",
            "--summary",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.trim_end().lines().count() == 1 && e.chars().count() <= 301,
        "{}",
        e.len()
    );
    let cfg = d.join("array.json");
    std::fs::write(&cfg, "[1, 2]").unwrap();
    let o = d.join("rep");
    fails(
        &[
            "reproduce",
            "--config",
            cfg.to_str().unwrap(),
            "--out-dir",
            o.to_str().unwrap(),
        ],
        "expected a JSON object",
    );
    assert!(!o.exists());
}

#[test]
fn the_summary_path_is_exact_on_strongly_clustered_seeds() {
    // 10 clusters of 200 seeds with σ = 1e-9: nearly parallel bisectors, ill-conditioned
    // vertices. The summary (fast path) must sum the volumes as exactly as the table path.
    let d = folder("clustered");
    let f = d.join("clustered.csv");
    let mut s = String::from("x,y,z\n");
    let mut state = 12345u64;
    let mut unif = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..10 {
        let c = [0.1 + 0.8 * unif(), 0.1 + 0.8 * unif(), 0.1 + 0.8 * unif()];
        for _ in 0..200 {
            let p: Vec<String> = c
                .iter()
                .map(|ci| format!("{:?}", ci + 1e-9 * (unif() - 0.5)))
                .collect();
            s.push_str(&p.join(","));
            s.push('\n');
        }
    }
    std::fs::write(&f, s).unwrap();
    let table = d.join("cells.csv");
    let j = run_json(&[
        "cells",
        "--seeds",
        f.to_str().unwrap(),
        "--side",
        "1",
        "--summary",
    ]);
    run_json(&[
        "cells",
        "--seeds",
        f.to_str().unwrap(),
        "--side",
        "1",
        "--out",
        table.to_str().unwrap(),
        "--summary",
    ]);
    let v: Vec<f64> = std::fs::read_to_string(&table)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
        .collect();
    let table_sum: f64 = v.iter().sum();
    let fast = j["volume_sum"].as_f64().unwrap();
    assert!(
        (fast - 1.0).abs() < 1e-13,
        "fast path: volume sum − 1 = {:e}",
        fast - 1.0
    );
    assert!(
        (table_sum - 1.0).abs() < 1e-13,
        "table: {:e}",
        table_sum - 1.0
    );
}
