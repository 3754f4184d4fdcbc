//! The `vorocosm cells` command: interface, determinism across thread counts, bad input.

mod cli_common;
use cli_common::{bin, tmp};

#[test]
fn tables_have_the_documented_headers_and_rows() {
    let c = tmp("c.csv");
    let f = tmp("f.csv");
    let out = bin()
        .args([
            "cells",
            "--poisson",
            "500",
            "--side",
            "2",
            "--seed",
            "3",
            "--out",
        ])
        .arg(&c)
        .arg("--faces")
        .arg(&f)
        .arg("--summary")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cells = std::fs::read_to_string(&c).unwrap();
    let mut lines = cells.lines();
    assert_eq!(
        lines.next().unwrap(),
        "id,x,y,z,volume,area,faces,vertices,edges"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 500);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0] as usize, i, "rows in id order");
        // Euler: V - E + F = 2.
        assert_eq!(r[7] - r[8] + r[6], 2.0);
    }
    let vol: f64 = rows.iter().map(|r| r[4]).sum();
    assert!((vol - 8.0).abs() < 1e-11);
    let faces = std::fs::read_to_string(&f).unwrap();
    assert_eq!(
        faces.lines().next().unwrap(),
        "cell,neighbor,area,vertices,nx,ny,nz"
    );
    let nf: f64 = rows.iter().map(|r| r[6]).sum();
    assert_eq!(faces.lines().count() - 1, nf as usize);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "cells",
        "box_volume",
        "volume_sum",
        "mean_volume",
        "var_volume",
        "mean_faces",
        "mean_vertices",
        "mean_edges",
        "mean_area",
        "seconds",
        "threads",
    ] {
        assert!(j.get(k).is_some(), "summary lacks {k}");
    }
    assert_eq!(j["cells"], 500);
    assert_eq!(j["box_volume"], 8.0);
}

#[test]
fn output_is_identical_for_any_thread_count() {
    let mut outs = Vec::new();
    for t in ["1", "2", "3"] {
        let c = tmp(&format!("t{t}.csv"));
        let f = tmp(&format!("tf{t}.csv"));
        let st = bin()
            .args([
                "cells",
                "--poisson",
                "3000",
                "--periodic",
                "--side",
                "3",
                "--threads",
                t,
                "--out",
            ])
            .arg(&c)
            .arg("--faces")
            .arg(&f)
            .status()
            .unwrap();
        assert!(st.success());
        outs.push((std::fs::read(&c).unwrap(), std::fs::read(&f).unwrap()));
    }
    assert!(
        outs.windows(2).all(|w| w[0] == w[1]),
        "tables differ between thread counts"
    );
}

#[test]
fn bad_input_gives_one_line_and_exit_code_2() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--poisson".into(), "1".into()], "≥ 2"),
        (
            vec![
                "--poisson".into(),
                "10".into(),
                "--side".into(),
                "-1".into(),
            ],
            "positive",
        ),
        (
            vec!["--poisson".into(), "10".into(), "--side".into(), "0".into()],
            "positive",
        ),
        (
            vec![
                "--poisson".into(),
                "10".into(),
                "--box".into(),
                "0,0,0,1,1,0".into(),
            ],
            "extent",
        ),
        (
            vec![
                "--poisson".into(),
                "10".into(),
                "--box".into(),
                "0,0,0,1,1".into(),
            ],
            "6 numbers",
        ),
        (vec!["--lattice".into(), "sc".into()], "per-side"),
        (vec![], "no seeds"),
        (
            vec![
                "--seeds".into(),
                write("nan.csv", "x,y,z\nnan,0.1,0.1\n0.2,0.2,0.2\n")
                    .display()
                    .to_string(),
                "--side".into(),
                "1".into(),
            ],
            "not a finite",
        ),
        (
            vec![
                "--seeds".into(),
                write("dup.csv", "x,y,z\n0.1,0.1,0.1\n0.1,0.1,0.1\n")
                    .display()
                    .to_string(),
                "--side".into(),
                "1".into(),
            ],
            "identical",
        ),
        (
            vec![
                "--seeds".into(),
                write("out.csv", "x,y,z\n0.1,0.1,0.1\n1.5,0.1,0.1\n")
                    .display()
                    .to_string(),
                "--side".into(),
                "1".into(),
            ],
            "outside",
        ),
        (
            vec![
                "--seeds".into(),
                write("empty.csv", "").display().to_string(),
                "--side".into(),
                "1".into(),
            ],
            "empty",
        ),
        (
            vec![
                "--seeds".into(),
                write("cols.csv", "a,b\n1,2\n").display().to_string(),
                "--side".into(),
                "1".into(),
            ],
            "missing column",
        ),
        (
            vec![
                "--seeds".into(),
                write("bad.csv", "x,y,z\n1,2\n").display().to_string(),
                "--side".into(),
                "1".into(),
            ],
            "columns",
        ),
        (
            vec![
                "--seeds".into(),
                write("one.csv", "x,y,z\n0.5,0.5,0.5\n")
                    .display()
                    .to_string(),
                "--side".into(),
                "1".into(),
            ],
            "at least 2",
        ),
        (
            vec![
                "--seeds".into(),
                dir.join("missing.csv").display().to_string(),
                "--side".into(),
                "1".into(),
            ],
            "No such file",
        ),
        (
            vec![
                "--poisson".into(),
                "10".into(),
                "--amplify".into(),
                "0.5".into(),
            ],
            "amplify",
        ),
        (
            vec![
                "--poisson".into(),
                "10".into(),
                "--threads".into(),
                "0".into(),
            ],
            "threads",
        ),
    ];
    for (args, needle) in cases {
        let out = bin()
            .arg("cells")
            .args(&args)
            .arg("--summary")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "args {args:?}: {err}");
        assert!(
            err.contains(needle),
            "args {args:?}: message '{err}' lacks '{needle}'"
        );
        assert!(!err.contains("panicked"), "args {args:?} panicked: {err}");
        assert!(
            out.stdout.is_empty(),
            "args {args:?} printed a summary despite the error"
        );
    }
}

#[test]
fn amplify_reports_inner_cells_only() {
    let out = bin()
        .args([
            "cells",
            "--poisson",
            "2000",
            "--amplify",
            "1.2",
            "--amplify-of",
            "side",
            "--summary",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cells = j["cells"].as_u64().unwrap();
    // Seeds fill a box of volume 1.2^3 = 1.728; about 2000/1.728 ≈ 1157 lie in the unit box.
    assert!((1050..1270).contains(&cells), "{cells}");
    assert_eq!(j["box_volume"], 1.0);
}
