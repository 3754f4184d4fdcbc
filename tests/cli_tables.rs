//! The tables of `cells`, `section`, `lf` and `lattice` go through the io layer's writer:
//! CSV / ECSV / FITS by extension or `--format`, the run's metadata in the header, column units,
//! the input's ids (`--id-column`) carried to every seed column, and bad table options refused
//! with one line and no file.

mod cli_common;
use cli_common::{bin, fails, run_json, tmp};
use std::path::{Path, PathBuf};
use vorocosm::io::table::{read_table, Table};

fn ok(args: &[&str]) -> std::process::Output {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn read(p: &Path) -> Table {
    read_table(p, &Default::default()).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn meta<'a>(t: &'a Table, key: &str) -> Option<&'a str> {
    t.meta
        .iter()
        .find(|(k, _)| k.eq_ignore_ascii_case(key))
        .map(|(_, v)| v.as_str())
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// 60 seeds (a deterministic scatter, no duplicates) with ids 1000 + 7 i in a column `objid`.
fn seeds_with_ids() -> PathBuf {
    let p = tmp("seeds-ids.csv");
    let mut text = String::from("px,objid,py,pz\n");
    let mut x = 0.3f64;
    for i in 0..60 {
        let mut c = [0.0; 3];
        for v in c.iter_mut() {
            x = 3.9 * x * (1.0 - x);
            *v = x;
        }
        text.push_str(&format!("{},{},{},{}\n", c[0], 1000 + 7 * i, c[1], c[2]));
    }
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn cells_tables_in_every_format_hold_the_same_values_and_the_metadata() {
    let base = [
        "cells",
        "--poisson",
        "300",
        "--side",
        "2",
        "--seed",
        "17",
        "--length-unit",
        "Mpc/h",
    ];
    let mut tables = Vec::new();
    for name in ["c.csv", "c.ecsv", "c.fits"] {
        let (c, f) = (tmp(name), tmp(&format!("faces-{name}")));
        let mut a = base.to_vec();
        a.extend(["--out", s(&c), "--faces", s(&f)]);
        ok(&a);
        tables.push((read(&c), read(&f)));
    }
    // The CSV default keeps its columns (and its header line).
    let csv = std::fs::read_to_string(tmp("c.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "id,x,y,z,volume,area,faces,vertices,edges"
    );
    let fcsv = std::fs::read_to_string(tmp("faces-c.csv")).unwrap();
    assert_eq!(
        fcsv.lines().next().unwrap(),
        "cell,neighbor,area,vertices,nx,ny,nz"
    );
    let (c0, f0) = &tables[0];
    assert_eq!(c0.nrows, 300);
    let vsum: f64 = c0.f64_column("volume").unwrap().iter().sum();
    assert!((vsum - 8.0).abs() < 1e-12, "{vsum}");
    for (c, f) in &tables[1..] {
        for col in ["id", "x", "volume", "area", "faces"] {
            assert_eq!(
                c.f64_column(col).unwrap(),
                c0.f64_column(col).unwrap(),
                "{col}"
            );
        }
        for col in ["cell", "neighbor", "area", "nz"] {
            assert_eq!(
                f.f64_column(col).unwrap(),
                f0.f64_column(col).unwrap(),
                "{col}"
            );
        }
        assert_eq!(
            c.column("volume").unwrap().unit.as_deref(),
            Some("Mpc3 / h3")
        );
        assert_eq!(f.column("area").unwrap().unit.as_deref(), Some("Mpc2 / h2"));
        assert_eq!(meta(c, "rng_seed").or(meta(c, "RNGSEED")), Some("17"));
        let lu = meta(c, "length_unit").or(meta(c, "LENUNIT")).unwrap();
        assert!(lu.contains("Mpc/h"), "{lu}");
    }
    // --format overrides the extension.
    let p = tmp("c-fits-named.dat");
    let mut a = base.to_vec();
    a.extend(["--out", s(&p), "--format", "fits"]);
    ok(&a);
    assert!(std::fs::read(&p).unwrap().starts_with(b"SIMPLE  ="));
}

#[test]
fn the_id_column_is_carried_to_cells_faces_sections_and_polygons() {
    let seeds = seeds_with_ids();
    let (c, f, sec, pol) = (
        tmp("ids-cells.ecsv"),
        tmp("ids-faces.csv"),
        tmp("ids-sections.fits"),
        tmp("ids-polygons.csv"),
    );
    let sd = [
        "--seeds",
        s(&seeds),
        "--columns",
        "px,py,pz",
        "--id-column",
        "objid",
        "--side",
        "1",
    ];
    let mut a = vec!["cells"];
    a.extend(sd);
    a.extend(["--out", s(&c), "--faces", s(&f)]);
    ok(&a);
    let mut a = vec!["section"];
    a.extend(sd);
    a.extend([
        "--plane",
        "0,0,1,0.5",
        "--out",
        s(&sec),
        "--polygons",
        s(&pol),
    ]);
    ok(&a);
    let ids: Vec<i64> = (0..60).map(|i| 1000 + 7 * i).collect();
    let ct = read(&c);
    assert_eq!(ct.i64_column("id").unwrap(), ids);
    assert_eq!(meta(&ct, "id_column"), Some("objid"));
    let is_id = |v: i64| ids.contains(&v);
    let ft = read(&f);
    assert!(ft.i64_column("cell").unwrap().into_iter().all(is_id));
    // Neighbours are ids too, walls stay −1 … −6.
    assert!(ft
        .i64_column("neighbor")
        .unwrap()
        .into_iter()
        .all(|n| is_id(n) || (-6..=-1).contains(&n)));
    let st = read(&sec);
    let cells = st.i64_column("cell").unwrap();
    assert!(!cells.is_empty() && cells.iter().all(|&v| is_id(v)));
    let total: f64 = st.f64_column("area").unwrap().iter().sum();
    assert!((total - 1.0).abs() < 1e-12, "{total}");
    assert!(read(&pol)
        .i64_column("cell")
        .unwrap()
        .into_iter()
        .all(is_id));
    // Without --id-column the row numbers are used (no `id` column in the file).
    let c2 = tmp("rows-cells.csv");
    ok(&[
        "cells",
        "--seeds",
        s(&seeds),
        "--columns",
        "px,py,pz",
        "--side",
        "1",
        "--out",
        s(&c2),
    ]);
    assert_eq!(
        read(&c2).i64_column("id").unwrap(),
        (0..60).collect::<Vec<i64>>()
    );
}

#[test]
fn sphere_lf_and_lattice_tables_are_self_describing() {
    let sph = tmp("sph.ecsv");
    ok(&[
        "section",
        "--poisson",
        "500",
        "--periodic",
        "--sphere",
        "0.5,0.5,0.5,0.3",
        "--out",
        s(&sph),
    ]);
    let t = read(&sph);
    let omega: f64 = t.f64_column("solid_angle").unwrap().iter().sum();
    assert!((omega - 4.0 * std::f64::consts::PI).abs() < 1e-9, "{omega}");
    assert_eq!(t.column("solid_angle").unwrap().unit.as_deref(), Some("sr"));
    let nz = tmp("nz.fits");
    ok(&[
        "lf",
        "nz",
        "--lf",
        "schechter",
        "--mag-bright",
        "15.27",
        "--mag-faint",
        "15.65",
        "--points",
        "50",
        "--out",
        s(&nz),
    ]);
    let t = read(&nz);
    assert_eq!(t.nrows, 50);
    assert!(meta(&t, "CREATOR").unwrap().starts_with("vorocosm "));
    let eps = tmp("eps.ecsv");
    ok(&[
        "lf",
        "completeness",
        "--mag-limit",
        "19.61",
        "--points",
        "20",
        "--out",
        s(&eps),
    ]);
    let t = read(&eps);
    assert_eq!(
        t.column("epsilon").unwrap().unit.as_deref(),
        Some("percent")
    );
    assert_eq!(meta(&t, "mag_limit"), Some("19.61"));
    // lattice: the face pixels and the per-cell table, JSON only with --summary.
    let dir = tmp("lat-dir");
    let faces = tmp("lat-faces.ecsv");
    let out = ok(&[
        "lattice",
        "--poisson",
        "300",
        "--pixels",
        "30",
        "--compare",
        "--faces-out",
        s(&faces),
        "--out-dir",
        s(&dir),
    ]);
    assert!(out.stdout.is_empty(), "no --summary: nothing on stdout");
    let t = read(&faces);
    assert!(t.nrows > 100);
    assert_eq!(
        t.names(),
        ["x", "y", "z", "i", "j", "k", "cell", "distance"]
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(j["meta"]["length_unit"], "unit");
    assert_eq!(
        j["volume"]["face_pixels"].as_u64().unwrap() as usize,
        t.nrows
    );
    let dir2 = tmp("lat-planes");
    ok(&[
        "lattice",
        "--poisson",
        "500",
        "--pixels",
        "40",
        "--triples",
        "1",
        "--compare",
        "--format",
        "fits",
        "--out-dir",
        s(&dir2),
    ]);
    let t = read(&dir2.join("cells.fits"));
    assert!(t.nrows > 10);
    assert!(t.has_column("exact_area") && t.has_column("rel_error"));
}

#[test]
fn value_commands_carry_meta() {
    let j = run_json(&["curve", "kiang-pdf", "--at", "1", "--param", "c=4"]);
    assert!(j["meta"]["command"].as_str().unwrap().contains("curve"));
    let j = run_json(&["meijer-g", "--order", "1,0", "--lower", "0", "--at", "1"]);
    assert!((j["points"][0]["value"].as_f64().unwrap() - (-1f64).exp()).abs() < 1e-15);
    assert!(j["meta"]["version"].as_str().is_some());
}

#[test]
fn bad_table_options_exit_2_without_files() {
    let seeds = seeds_with_ids();
    let out = tmp("bad.fits");
    let o = s(&out);
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["cells", "--poisson", "50", "--out", o, "--format", "xls"],
            "format",
        ),
        (
            vec!["cells", "--poisson", "50", "--out", "-", "--format", "fits"],
            "standard output",
        ),
        (
            vec!["cells", "--poisson", "50", "--out", "x.parquet"],
            "extension",
        ),
        (
            vec![
                "cells",
                "--poisson",
                "50",
                "--id-column",
                "objid",
                "--out",
                o,
            ],
            "--id-column",
        ),
        (
            vec![
                "cells",
                "--seeds",
                s(&seeds),
                "--columns",
                "px,py,pz",
                "--id-column",
                "nope",
                "--side",
                "1",
                "--out",
                o,
            ],
            "nope",
        ),
        (
            vec![
                "cells",
                "--seeds",
                s(&seeds),
                "--columns",
                "px,py,pz",
                "--id-column",
                "px",
                "--side",
                "1",
                "--out",
                o,
            ],
            "px",
        ),
        (
            vec!["lattice", "--poisson", "50", "--pixels", "20"],
            "nothing to write",
        ),
        (
            vec![
                "lattice",
                "--poisson",
                "50",
                "--pixels",
                "20",
                "--faces-out",
                "f.xls",
                "--summary",
            ],
            "extension",
        ),
    ];
    for (args, needle) in cases {
        fails(&args, needle);
        assert!(!out.exists(), "{args:?} left {o}");
    }
    assert!(!Path::new("x.parquet").exists() && !Path::new("f.xls").exists());
}
