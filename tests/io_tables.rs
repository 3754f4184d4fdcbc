//! Tables: the streaming writer in CSV, ECSV and FITS read back bit for bit (by our readers and,
//! for FITS, by the independent `fitsrs`), the CSV cells table byte-compatible with the earlier
//! `{}`-formatted rows, metadata in every format, parallel encoders, and output errors.

use std::io::Write;
use std::path::PathBuf;
use vorocosm::io::cell_table::{cell_columns, encode_cell, encode_faces, face_columns};
use vorocosm::io::table::{
    read_table, Column, ColumnData, Dtype, Metadata, ReadOptions, TableFormat, TableWriter,
};
use vorocosm::prelude::*;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vorocosm-io-tables-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn tess() -> Tessellation {
    let d = Domain::walls([0.0, -1.0, 0.0], [2.0, 1.0, 1e-3]);
    Tessellation::new(SeedSet::poisson(300, &d.bounds, 11).unwrap(), d).unwrap()
}

fn meta(d: &Domain) -> Metadata {
    Metadata::new()
        .command("vorocosm cells --poisson 300 --out 'x y.fits'")
        .rng_seed(11)
        .domain(d)
        .amplify(Some(1.25))
        .length_unit("Mpc/h")
        .with("id_column", "galaxy_identifier")
        .with("long_note", "é".repeat(70))
}

fn write_cells(path: &PathBuf, t: &Tessellation, m: &Metadata) -> u64 {
    let mut w = TableWriter::create(path, None, &cell_columns(m), m).unwrap();
    for c in t.cells() {
        encode_cell(w.row().unwrap(), &c.unwrap(), None);
    }
    w.finish().unwrap()
}

#[test]
fn every_format_reads_back_bit_for_bit_with_units_and_metadata() {
    let t = tess();
    let m = meta(t.domain());
    let cells: Vec<Cell> = t.cells().map(|c| c.unwrap()).collect();
    for ext in ["csv", "ecsv", "fits"] {
        let p = tmp(&format!("cells.{ext}"));
        assert_eq!(write_cells(&p, &t, &m), 300);
        let r = read_table(&p, &ReadOptions::default()).unwrap();
        assert_eq!(r.nrows, 300, "{ext}");
        assert_eq!(
            r.names(),
            ["id", "x", "y", "z", "volume", "area", "faces", "vertices", "edges"]
        );
        let vol = r.f64_column("volume").unwrap();
        let z = r.f64_column("z").unwrap();
        let ids = r.i64_column("id").unwrap();
        let nf = r.i64_column("faces").unwrap();
        for (i, c) in cells.iter().enumerate() {
            assert_eq!(vol[i].to_bits(), c.volume.to_bits(), "{ext} row {i}");
            assert_eq!(z[i].to_bits(), c.seed[2].to_bits(), "{ext} row {i}");
            assert_eq!(ids[i], i as i64);
            assert_eq!(nf[i], c.n_faces() as i64);
        }
        if ext != "csv" {
            let unit = |n: &str| r.column(n).unwrap().unit.clone();
            assert_eq!(unit("x").as_deref(), Some("Mpc/h"), "{ext}");
            assert_eq!(unit("volume").as_deref(), Some("Mpc3 / h3"), "{ext}");
            assert_eq!(unit("area").as_deref(), Some("Mpc2 / h2"), "{ext}");
            assert_eq!(unit("faces"), None);
            assert_eq!(
                r.column("volume").unwrap().description.as_deref(),
                Some("cell volume")
            );
            let get = |k: &str| {
                r.meta
                    .iter()
                    .find(|(a, _)| a.eq_ignore_ascii_case(k))
                    .map(|x| x.1.clone())
                    .unwrap_or_else(|| panic!("{ext}: no {k} in {:?}", r.meta))
            };
            let (seed, unit_key, cmd) = if ext == "fits" {
                ("RNGSEED", "LENUNIT", "CMDLINE")
            } else {
                ("rng_seed", "length_unit", "command")
            };
            assert_eq!(get(seed), "11");
            assert_eq!(get(unit_key), "Mpc/h");
            assert_eq!(get(cmd), "vorocosm cells --poisson 300 --out 'x y.fits'");
            if ext == "ecsv" {
                assert_eq!(get("long_note"), "é".repeat(70));
                assert_eq!(get("domain_lo"), "[0.0, -1.0, 0.0]");
            } else {
                // FITS headers are ASCII: other characters are escaped; the long value continues.
                assert_eq!(get("LONG_NOTE"), "\\u{e9}".repeat(70));
                assert_eq!(get("DOMLO2").parse::<f64>().unwrap(), -1.0);
                assert_eq!(get("DOMHI3").parse::<f64>().unwrap(), 1e-3);
                assert_eq!(get("PERIODIC"), "F");
                assert_eq!(get("AMPLIFY"), "1.25");
            }
        }
    }
}

#[test]
fn fits_output_is_read_by_fitsrs_too() {
    // fitsrs (an independent parser) reads our BINTABLE: every volume (column 5, `D`) equals the
    // engine's bit for bit, and every row is there.
    let t = tess();
    let m = meta(t.domain());
    let p = tmp("cells_fitsrs.fits");
    write_cells(&p, &t, &m);
    let bytes = std::fs::read(&p).unwrap();
    assert_eq!(bytes.len() % 2880, 0);
    let cells: Vec<Cell> = t.cells().map(|c| c.unwrap()).collect();
    let mut hdus = fitsrs::Fits::from_reader(std::io::Cursor::new(&bytes[..]));
    let mut seen = 0;
    while let Some(Ok(hdu)) = hdus.next() {
        if let fitsrs::HDU::XBinaryTable(hdu) = hdu {
            for (i, row) in hdus.get_data(&hdu).row_iter().enumerate() {
                let v: Vec<_> = row.iter().collect();
                match v[4] {
                    fitsrs::DataValue::Double { value, .. } => {
                        assert_eq!(value.to_bits(), cells[i].volume.to_bits(), "row {i}")
                    }
                    other => panic!("volume decoded as {other:?}"),
                }
                seen += 1;
            }
        }
    }
    assert_eq!(seen, 300);
}

#[test]
fn csv_cells_table_keeps_the_earlier_bytes() {
    // The earlier writer formatted with `{}` (Rust's shortest round-trip, fixed notation); the
    // new one agrees wherever fixed notation is short (here all but tiny normal components).
    let t = tess();
    let p = tmp("compat.csv");
    write_cells(&p, &t, &Metadata::default());
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), vorocosm::io::csv::CELLS_HEADER);
    for (l, c) in lines.zip(t.cells()) {
        let c = c.unwrap();
        let old = format!(
            "{},{},{},{},{},{},{},{},{}",
            c.id,
            c.seed[0],
            c.seed[1],
            c.seed[2],
            c.volume,
            c.area,
            c.n_faces(),
            c.n_vertices(),
            c.n_edges
        );
        if [c.seed[0], c.seed[1], c.seed[2], c.volume, c.area]
            .iter()
            .all(|x| *x == 0.0 || (1e-5..1e16).contains(&x.abs()))
        {
            assert_eq!(l, old);
        }
    }
}

#[test]
fn faces_table_and_parallel_encoders_give_the_same_file() {
    let t = tess();
    let m = Metadata::default();
    let (a, b) = (tmp("faces_a.ecsv"), tmp("faces_b.ecsv"));
    let mut w = TableWriter::create(&a, None, &face_columns(&m), &m).unwrap();
    for c in t.cells() {
        encode_faces(w.row().unwrap(), &c.unwrap(), None);
    }
    let n = w.finish().unwrap();
    let mut w = TableWriter::create(&b, None, &face_columns(&m), &m).unwrap();
    let proto = w.encoder();
    t.visit(
        &Selection::All,
        Order::Id,
        |c| {
            let mut e = proto.clone();
            encode_faces(&mut e, c, None);
            e
        },
        |mut e| {
            w.write_encoded(&mut e).unwrap();
            Ok(())
        },
    )
    .unwrap();
    assert_eq!(w.finish().unwrap(), n);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let r = read_table(&a, &ReadOptions::default()).unwrap();
    let nb = r.i64_column("neighbor").unwrap();
    assert!(nb.contains(&-6) && nb.iter().all(|&x| x >= -6));
}

#[test]
fn ids_are_carried_into_both_tables() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(20, &d.bounds, 2).unwrap(), d).unwrap();
    let ids: Vec<i64> = (0..20).map(|i| 1_000_000_000_000 + 7 * i).collect();
    let m = Metadata::default();
    let p = tmp("ids.fits");
    let mut w = TableWriter::create(&p, None, &face_columns(&m), &m).unwrap();
    for c in t.cells() {
        encode_faces(w.row().unwrap(), &c.unwrap(), Some(&ids));
    }
    w.finish().unwrap();
    let r = read_table(&p, &ReadOptions::default()).unwrap();
    let cell = r.i64_column("cell").unwrap();
    let nb = r.i64_column("neighbor").unwrap();
    assert!(cell.iter().all(|c| ids.contains(c)));
    assert!(nb.iter().all(|c| *c < 0 || ids.contains(c)));
    assert!(nb.iter().any(|c| *c >= 0));
}

#[test]
fn every_dtype_round_trips() {
    let cols = [
        Column::new("f", Dtype::F64),
        Column::new("i", Dtype::I64),
        Column::new("u", Dtype::U32),
        Column::new("b", Dtype::Bool),
        Column::new("s", Dtype::Str(12)),
    ];
    let m = Metadata::default();
    let vals: [(f64, i64, u32, bool, &str); 4] = [
        (1e-300, i64::MIN, u32::MAX, true, "plain"),
        (-0.0, i64::MAX, 0, false, "a, \"q\""),
        (f64::MAX, -1, 1 << 31, true, ""),
        (0.1, 9_007_199_254_740_993, 7, false, "x#y"),
    ];
    for fmt in [TableFormat::Csv, TableFormat::Ecsv, TableFormat::Fits] {
        let p = tmp(&format!("types.{}", fmt.extension()));
        let mut w = TableWriter::create(&p, Some(fmt), &cols, &m).unwrap();
        for v in &vals {
            w.row()
                .unwrap()
                .f64(v.0)
                .i64(v.1)
                .u32(v.2)
                .bool(v.3)
                .str(v.4)
                .end_row();
        }
        w.finish().unwrap();
        let r = read_table(&p, &ReadOptions::default()).unwrap();
        let f = r.f64_column("f").unwrap();
        for (k, v) in vals.iter().enumerate() {
            assert_eq!(f[k].to_bits(), v.0.to_bits(), "{fmt:?}");
        }
        assert_eq!(r.i64_column("i").unwrap(), vals.map(|v| v.1), "{fmt:?}");
        assert_eq!(
            r.i64_column("u").unwrap(),
            vals.map(|v| i64::from(v.2)),
            "{fmt:?}"
        );
        assert_eq!(r.str_column("s").unwrap(), vals.map(|v| v.4), "{fmt:?}");
        match (&r.column("b").unwrap().data, fmt) {
            (ColumnData::Bool(b), _) => assert_eq!(b, &vals.map(|v| v.3)),
            (ColumnData::Str(s), TableFormat::Csv) => assert_eq!(s[0], "True"),
            (other, _) => panic!("{fmt:?}: {other:?}"),
        }
    }
}

#[test]
fn bad_rows_and_formats_are_errors() {
    let cols = [
        Column::new("s", Dtype::Str(3)),
        Column::new("x", Dtype::F64),
    ];
    let m = Metadata::default();
    let p = tmp("bad.fits");
    let mut w = TableWriter::create(&p, None, &cols, &m).unwrap();
    w.row().unwrap().str("toolong").f64(1.0).end_row();
    let e = w.finish().unwrap_err().to_string();
    assert!(e.contains("does not fit"), "{e}");
    assert!(!p.exists(), "no file left behind");
    let mut w = TableWriter::create(tmp("bad2.csv"), None, &cols, &m).unwrap();
    w.row().unwrap().f64(1.0).end_row();
    assert!(matches!(w.finish(), Err(Error::Internal(_))));
    assert!(TableWriter::create("-", Some(TableFormat::Fits), &cols, &m).is_err());
    assert!(TableWriter::create(tmp("x.parquet"), None, &cols, &m).is_err());
    let dup = [Column::new("a", Dtype::F64), Column::new("a", Dtype::F64)];
    assert!(TableWriter::create(tmp("dup.csv"), None, &dup, &m).is_err());
}

#[test]
fn a_full_disk_is_an_error_naming_the_file() {
    if !std::path::Path::new("/dev/full").exists() {
        eprintln!("skipped: no /dev/full");
        return;
    }
    let m = Metadata::default();
    for fmt in [TableFormat::Csv, TableFormat::Ecsv, TableFormat::Fits] {
        let r = (|| -> Result<u64> {
            let mut w = TableWriter::create("/dev/full", Some(fmt), &cell_columns(&m), &m)?;
            for c in tess().cells() {
                encode_cell(w.row()?, &c?, None);
            }
            w.finish()
        })();
        let e = r.unwrap_err();
        let s = e.to_string();
        assert!(
            s.starts_with("/dev/full: ") && s.contains("No space left"),
            "{fmt:?}: {s}"
        );
        assert!(matches!(e, Error::Io { .. }));
    }
    // The error also shows for a tiny table that fits in the buffer (at commit).
    let mut f = vorocosm::io::output::AtomicFile::create("/dev/full").unwrap();
    f.write_all(b"x").unwrap();
    assert!(f
        .commit()
        .unwrap_err()
        .to_string()
        .contains("No space left"));
}
