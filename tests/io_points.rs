//! Seed input: the same seeds written in every input format users have (CSV with quoted
//! headers, TSV, whitespace, voro++ `id x y z`, numpy.savetxt with a `#` header, CRLF and CR
//! line ends, a BOM, ECSV, FITS) read back to identical coordinates, ids and cells; named
//! columns and id columns; catalogue columns of the SDSS sample.

use std::fmt::Write as _;
use std::path::PathBuf;
use vorocosm::io::points::{read_points, IdColumn, PointColumns};
use vorocosm::io::table::{read_table, Column, Dtype, Metadata, ReadOptions, TableWriter};
use vorocosm::prelude::*;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vorocosm-io-points-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn seeds() -> SeedSet {
    SeedSet::poisson(200, &Aabb::new([0.0; 3], [1.0; 3]), 5).unwrap()
}

fn ids() -> Vec<i64> {
    (0..200).map(|i| 9_007_199_254_740_993 + 3 * i).collect()
}

/// Text files in many dialects; `{x}` formatting is the shortest round trip, so values are exact.
fn text_files(s: &SeedSet) -> Vec<(String, String, bool)> {
    let ids = ids();
    let mut out = Vec::new();
    let mut add =
        |name: &str, with_ids: bool, f: &dyn Fn(usize, [f64; 3], i64) -> String, head: &str| {
            let mut t = head.to_string();
            for (i, p) in s.xyz.iter().enumerate() {
                t.push_str(&f(i, *p, ids[i]));
            }
            out.push((name.to_string(), t, with_ids));
        };
    add(
        "plain.csv",
        false,
        &|_, p, _| format!("{},{},{}\n", p[0], p[1], p[2]),
        "x,y,z\n",
    );
    add(
        "r.csv",
        true,
        &|_, p, id| format!("\"{id}\",{},{},{},\"a, b\"\r\n", p[0], p[1], p[2]),
        "\u{feff}\"id\",\"x\",\"y\",\"z\",\"name\"\r\n",
    );
    add(
        "tabs.tsv",
        true,
        &|_, p, id| format!("{}\t{}\t{}\t{id}\n", p[0], p[1], p[2]),
        "X\tY\tZ\tID\n",
    );
    add(
        "voro.txt",
        true,
        &|_, p, id| format!("{id} {} {} {}\n", p[0], p[1], p[2]),
        "",
    );
    add(
        "savetxt.txt",
        false,
        &|_, p, _| format!("{:e} {:e} {:e}\n", p[0], p[1], p[2]),
        "# x y z\n",
    );
    add(
        "old_mac.csv",
        false,
        &|_, p, _| format!("{},{},{}\r", p[0], p[1], p[2]),
        "# comment\rx,y,z\r",
    );
    add(
        "blanks.dat",
        false,
        &|i, p, _| {
            let mut l = String::new();
            if i % 10 == 0 {
                l.push_str("# a comment\n\n");
            }
            writeln!(l, "  {}   {}\t{}  ", p[0], p[1], p[2]).unwrap();
            l
        },
        "x y z\n",
    );
    out
}

fn cells_of(s: SeedSet) -> Vec<(u64, usize)> {
    let t = Tessellation::new(s, Domain::cube(1.0)).unwrap();
    t.cells()
        .map(|c| {
            let c = c.unwrap();
            (c.volume.to_bits(), c.n_faces())
        })
        .collect()
}

#[test]
fn every_input_format_gives_identical_cells() {
    let s = seeds();
    let want = cells_of(s.clone());
    let mut files = Vec::new();
    for (name, text, with_ids) in text_files(&s) {
        let p = tmp(&name);
        std::fs::write(&p, text).unwrap();
        files.push((p, with_ids));
    }
    let m = Metadata::default().length_unit("Mpc/h");
    let cols = [
        Column::new("id", Dtype::I64),
        Column::new("x", Dtype::F64).unit(m.unit_length()),
        Column::new("y", Dtype::F64).unit(m.unit_length()),
        Column::new("z", Dtype::F64).unit(m.unit_length()),
    ];
    for ext in ["ecsv", "fits"] {
        let p = tmp(&format!("seeds.{ext}"));
        let mut w = TableWriter::create(&p, None, &cols, &m).unwrap();
        for (i, q) in s.xyz.iter().enumerate() {
            w.row()
                .unwrap()
                .i64(ids()[i])
                .f64(q[0])
                .f64(q[1])
                .f64(q[2])
                .end_row();
        }
        w.finish().unwrap();
        files.push((p, true));
    }
    for (p, with_ids) in files {
        let pts = read_points(&p, &PointColumns::default())
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(pts.seeds, s, "{}", p.display());
        if with_ids {
            assert_eq!(pts.ids, Some(ids()), "{}", p.display());
        } else {
            assert_eq!(pts.ids, None, "{}", p.display());
        }
        assert_eq!(cells_of(pts.seeds), want, "{}", p.display());
    }
    let e = tmp("seeds.ecsv");
    let pts = read_points(&e, &PointColumns::default()).unwrap();
    assert_eq!(pts.units[0].as_deref(), Some("Mpc/h"));
    // The legacy entry point reads every format too.
    assert_eq!(
        vorocosm::io::csv::read_seeds(&tmp("seeds.fits")).unwrap(),
        s
    );
}

#[test]
fn named_columns_and_explicit_ids() {
    let p = tmp("catalog.csv");
    std::fs::write(&p, "gal,RA,Dec,dist,w\n100,1,2,3,0.5\n7,4,5,6,1\n").unwrap();
    let spec = PointColumns::default()
        .with_columns("ra,dec,dist")
        .unwrap()
        .with_id_column("gal");
    let pts = read_points(&p, &spec).unwrap();
    assert_eq!(pts.seeds.xyz, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
    assert_eq!(pts.ids, Some(vec![100, 7]));
    assert_eq!(pts.columns, ["RA", "Dec", "dist"]);
    let e = read_points(
        &p,
        &PointColumns {
            id: IdColumn::Named("nope".into()),
            ..PointColumns::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("missing column 'nope'") && e.contains("gal, RA, Dec, dist, w"),
        "{e}"
    );
}

#[test]
fn sdss_catalogue_columns_are_generic() {
    let p = PathBuf::from("../shared/data/sdss-dr7-vollim.fits");
    if !p.exists() {
        eprintln!("skipped: {} absent", p.display());
        return;
    }
    let t = read_table(&p, &ReadOptions::default()).unwrap();
    assert_eq!(t.nrows, 120_606);
    for c in ["ra", "dec", "z", "weight"] {
        let v = t.f64_column(c).unwrap();
        assert_eq!(v.len(), 120_606);
        assert!(v.iter().all(|x| x.is_finite()), "{c}");
    }
    let z = t.f64_column("z").unwrap();
    // float32 in the file: the bounds of NOTES.md as float32 values.
    let (lo, hi) = (f64::from(0.0001f32), f64::from(0.107f32));
    assert!(z.iter().all(|&x| (lo..=hi).contains(&x)));
}
