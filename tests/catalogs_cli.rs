//! `vorocosm catalog`: reproducibility, input formats, output formats and bad input.

mod cli_common;
use cli_common::{bin, fails, run_json, tmp};
use std::path::Path;
use vorocosm::io::table::{read_table, Column, Dtype, Metadata, TableWriter};

fn run_ok(args: &[&str]) {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The data lines of a CSV table (metadata comments stripped: they name the command).
fn body(p: &Path) -> String {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn one_and_two_threads_give_identical_catalogs() {
    for extra in [
        vec!["--galaxies", "30000"],
        vec!["--density", "2", "--thick", "0.2"],
        vec!["--on", "edges", "--density", "1"],
        vec![
            "--survey",
            "rc3",
            "--zmax",
            "0.0015",
            "--density",
            "3",
            "--lf",
            "schechter",
            "--mag-max",
            "14",
        ],
    ] {
        let a = tmp("t1.csv");
        let b = tmp("t2.csv");
        let base = [
            "catalog",
            "--poisson",
            "3000",
            "--side",
            "10",
            "--seed",
            "5",
        ];
        for (p, th) in [(&a, "1"), (&b, "2")] {
            let mut args: Vec<&str> = base.to_vec();
            args.extend_from_slice(&extra);
            args.extend_from_slice(&["--threads", th, "--out", p.to_str().unwrap()]);
            run_ok(&args);
        }
        let (x, y) = (body(&a), body(&b));
        assert!(x.lines().count() > 10, "{extra:?}: catalog too small");
        assert_eq!(x, y, "{extra:?}");
    }
}

fn write_seed_tables(n: usize) -> (std::path::PathBuf, std::path::PathBuf, std::path::PathBuf) {
    // Seeds in [0, 10)^3 on a fine binary grid (exact in every format).
    let mut pts = Vec::new();
    let mut x = 0.3f64;
    for _ in 0..n {
        let mut p = [0.0; 3];
        for v in p.iter_mut() {
            x = 3.97 * x * (1.0 - x);
            *v = (x * 10.0 * 1024.0).floor() / 1024.0;
        }
        pts.push(p);
    }
    pts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    pts.dedup();
    let cols = vec![
        Column::new("px", Dtype::F64).unit("Mpc/h".to_string()),
        Column::new("py", Dtype::F64).unit("Mpc/h".to_string()),
        Column::new("pz", Dtype::F64).unit("Mpc/h".to_string()),
        Column::new("w", Dtype::I64),
    ];
    let meta = Metadata::default().with("origin", "test");
    let mut out = Vec::new();
    for name in ["seeds.csv", "seeds.ecsv", "seeds.fits"] {
        let p = tmp(name);
        let mut w = TableWriter::create(&p, None, &cols, &meta).unwrap();
        for q in &pts {
            w.row()
                .unwrap()
                .f64(q[0])
                .f64(q[1])
                .f64(q[2])
                .i64(1)
                .end_row();
        }
        w.finish().unwrap();
        out.push(p);
    }
    (out[0].clone(), out[1].clone(), out[2].clone())
}

#[test]
fn fits_ecsv_and_csv_seeds_give_the_same_catalog() {
    let (c, e, f) = write_seed_tables(800);
    let mut bodies = Vec::new();
    for (i, s) in [c, e, f].iter().enumerate() {
        let o = tmp(&format!("from{i}.csv"));
        run_ok(&[
            "catalog",
            "--seeds",
            s.to_str().unwrap(),
            "--columns",
            "px,py,pz",
            "--side",
            "10",
            "--galaxies",
            "5000",
            "--out",
            o.to_str().unwrap(),
        ]);
        bodies.push(body(&o));
    }
    assert_eq!(bodies[0], bodies[1]);
    assert_eq!(bodies[0], bodies[2]);
}

#[test]
fn catalog_cells_are_the_cells_of_the_same_seed_options() {
    let cells = tmp("cells.csv");
    run_ok(&[
        "cells",
        "--poisson",
        "500",
        "--side",
        "10",
        "--seed",
        "3",
        "--out",
        cells.to_str().unwrap(),
    ]);
    let vols = tmp("vols.csv");
    run_ok(&[
        "catalog",
        "--poisson",
        "500",
        "--side",
        "10",
        "--seed",
        "3",
        "--galaxies",
        "10",
        "--volumes",
        vols.to_str().unwrap(),
    ]);
    let read = |p: &Path, col: usize| -> Vec<String> {
        body(p)
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(col).unwrap().to_string())
            .collect()
    };
    // cells.csv: id,x,y,z,volume,...; vols.csv: id,x,y,z,volume,faces,boundary.
    assert_eq!(read(&cells, 0), read(&vols, 0));
    let a: Vec<f64> = read(&cells, 4).iter().map(|s| s.parse().unwrap()).collect();
    let b: Vec<f64> = read(&vols, 4).iter().map(|s| s.parse().unwrap()).collect();
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-12 * x.abs(), "{x} vs {y}");
    }
    // A box survey: the flagged cells are exactly those touching a wall.
    let flags: Vec<String> = read(&vols, 6);
    assert!(flags.iter().any(|f| f == "1") && flags.iter().any(|f| f == "0"));
}

#[test]
fn ecsv_and_fits_outputs_read_back() {
    let base = [
        "catalog",
        "--poisson",
        "400",
        "--side",
        "10",
        "--galaxies",
        "700",
    ];
    let csv = tmp("o.csv");
    let ecsv = tmp("o.ecsv");
    let fits = tmp("o.fits");
    for p in [&csv, &ecsv, &fits] {
        let mut a = base.to_vec();
        a.extend_from_slice(&["--out", p.to_str().unwrap()]);
        run_ok(&a);
    }
    let t = vorocosm::io::fits::read_bintable(&fits).unwrap();
    assert_eq!(t.nrows, 700);
    let e = read_table(&ecsv, &Default::default()).unwrap();
    let c = read_table(&csv, &Default::default()).unwrap();
    for name in ["x", "ra", "redshift", "cell", "neighbor"] {
        let fc = t.scalar_column(name).unwrap();
        assert_eq!(fc, c.f64_column(name).unwrap(), "{name}");
        assert_eq!(
            e.f64_column(name).unwrap(),
            c.f64_column(name).unwrap(),
            "{name}"
        );
    }
    // The metadata of the run is in the ECSV and FITS headers.
    assert!(e.meta.iter().any(|(k, v)| k == "survey" && v == "box"));
    assert!(e
        .meta
        .iter()
        .any(|(k, v)| k == "length_unit" && v == "Mpc/h"));
    let head = std::fs::read_to_string(&ecsv).unwrap();
    assert!(head.starts_with("# %ECSV 1.0") && head.contains("unit: deg"));
    // astropy, when installed (scripts and CI's venv), reads both with units.
    let py = std::env::var("VOROCOSM_PYTHON").unwrap_or_else(|_| "python3".into());
    let probe = std::process::Command::new(&py)
        .args(["-c", "import astropy"])
        .output();
    if probe.map(|o| o.status.success()).unwrap_or(false) {
        let code = format!(
            "from astropy.table import Table\n\
             a=Table.read('{}', format='ascii.ecsv'); b=Table.read('{}')\n\
             assert len(a)==700 and len(b)==700\n\
             assert str(a['ra'].unit)=='deg' and str(b['ra'].unit)=='deg'\n\
             assert (a['x']==b['x']).all() and (a['cell']==b['cell']).all()\n\
             assert a.meta['survey']=='box'\n",
            ecsv.display(),
            fits.display()
        );
        let o = std::process::Command::new(&py)
            .args(["-c", &code])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "astropy: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    } else {
        eprintln!("astropy not installed: skipped the astropy read-back");
    }
}

#[test]
fn bad_input_exits_2_without_output() {
    let out = tmp("bad.csv");
    let o = out.to_str().unwrap();
    let base = ["catalog", "--poisson", "300", "--side", "10"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--density", "1", "--thick", "-1"], "--thick"),
        (vec!["--density", "0"], "--density"),
        (vec!["--density", "-3"], "--density"),
        (vec!["--density", "1", "--observer", "20,5,5"], "observer"),
        (vec!["--density", "1", "--survey", "lsst"], "unknown survey"),
        (
            vec![
                "--density",
                "1",
                "--lf",
                "schechter",
                "--mag-min",
                "17",
                "--mag-max",
                "16",
            ],
            "flux range is empty",
        ),
        (vec!["--density", "1", "--survey", "rc3"], "survey reaches"),
        (vec!["--density", "1", "--cosmology", "flat:om=3"], "Ω_m"),
        // Huge counts: refused before anything is allocated or written (they aborted on an
        // allocation of ~1 TB before), naming the memory limit.
        (vec!["--galaxies", "1e12"], "fit (the memory limit"),
        (vec!["--density", "1e12"], "fit (the memory limit"),
        (
            vec![
                "--max-memory",
                "120M",
                "--galaxies",
                "2e6",
                "--select",
                "paper",
                "--lf",
                "schechter",
                "--mag-max",
                "20",
                "--target",
                "10",
            ],
            "fit (the memory limit",
        ),
        (vec!["--galaxies", "-5"], "whole number"),
    ];
    for (extra, needle) in cases {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(&extra);
        a.extend_from_slice(&["--out", o]);
        fails(&a, needle);
        assert!(!out.exists(), "{extra:?} left {o}");
    }
    // Unreadable and malformed inputs.
    let junk = tmp("junk.fits");
    std::fs::write(&junk, b"this is not a FITS file at all").unwrap();
    fails(
        &[
            "catalog",
            "--seeds",
            junk.to_str().unwrap(),
            "--side",
            "10",
            "--density",
            "1",
            "--out",
            o,
        ],
        "junk.fits",
    );
    // A broken ECSV header (the io reader detects ECSV by its `# %ECSV` line).
    let e = tmp("bad.ecsv");
    std::fs::write(
        &e,
        "# %ECSV 1.0\n# ---\n# datatype:\n# - {name: x, datatype: float64\nx y z\n1 2 3\n4 5 6\n",
    )
    .unwrap();
    fails(
        &[
            "catalog",
            "--seeds",
            e.to_str().unwrap(),
            "--side",
            "10",
            "--density",
            "1",
            "--out",
            o,
        ],
        "ECSV",
    );
    let (c, _, _) = write_seed_tables(50);
    fails(
        &[
            "catalog",
            "--seeds",
            c.to_str().unwrap(),
            "--columns",
            "px,qq,pz",
            "--side",
            "10",
            "--density",
            "1",
            "--out",
            o,
        ],
        "qq",
    );
    fails(
        &[
            "catalog",
            "--seeds",
            "/nonexistent/s.fits",
            "--side",
            "10",
            "--density",
            "1",
            "--out",
            o,
        ],
        "s.fits",
    );
    assert!(!out.exists());
}

#[test]
fn summary_counts_and_surveys() {
    let j = run_json(&[
        "catalog",
        "--poisson",
        "2000",
        "--side",
        "100",
        "--survey",
        "2dfgrs",
        "--zmax",
        "0.015",
        "--density",
        "5",
        "--summary",
    ]);
    let k = j["kept"].as_u64().unwrap();
    assert!(k > 0 && k == j["in_footprint"].as_u64().unwrap());
    assert!(j["redshifts"]["z_max"].as_f64().unwrap() <= 0.015 + 1e-12);
    // Expected in the slices: ρ_area × (area per volume) × slice volume; only a sanity bound.
    assert!((j["solid_angle_sr"].as_f64().unwrap() - 0.137).abs() < 1e-3);
}

/// The magnitude flags also take the spelling of `vorocosm lf` (`--mag-bright/--mag-faint`,
/// `--abs-mag-bright/--abs-mag-faint`): the same catalog as `--mag-min/--mag-max`,
/// `--abs-min/--abs-max`.
#[test]
fn magnitude_flags_accept_the_lf_spelling() {
    let base = [
        "catalog",
        "--poisson",
        "2000",
        "--side",
        "10",
        "--survey",
        "rc3",
        "--zmax",
        "0.0015",
        "--density",
        "3",
        "--lf",
        "schechter",
    ];
    let a = tmp("mag_issue.csv");
    let b = tmp("mag_lf.csv");
    for (p, flags) in [
        (
            &a,
            [
                "--mag-min",
                "2",
                "--mag-max",
                "14",
                "--abs-min",
                "-23",
                "--abs-max",
                "-15",
            ],
        ),
        (
            &b,
            [
                "--mag-bright",
                "2",
                "--mag-faint",
                "14",
                "--abs-mag-bright",
                "-23",
                "--abs-mag-faint",
                "-15",
            ],
        ),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        args.extend_from_slice(&flags);
        args.extend_from_slice(&["--out", p.to_str().unwrap()]);
        run_ok(&args);
    }
    let (x, y) = (body(&a), body(&b));
    assert!(x.lines().count() > 10, "catalog too small");
    assert_eq!(x, y);
}
