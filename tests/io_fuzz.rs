//! The FITS and text-table readers never panic, hang or over-allocate, whatever the bytes:
//! named regressions for every hostile header met so far (non-ASCII cards, TFIELDS = 1e18,
//! overflowing TFORM repeats, no END, absurd NAXIS…), the committed corpus in `fuzz/corpus/`,
//! and property tests on random and mutated files (proptest; failures are kept in
//! `tests/io_fuzz.proptest-regressions`).
//!
//! Heavier runs: `PROPTEST_CASES=20000 cargo test --release --test io_fuzz`.
//! Regenerate the corpus files: `VOROCOSM_WRITE_CORPUS=1 cargo test --release --test io_fuzz`.

use proptest::prelude::*;
use std::path::{Path, PathBuf};
use vorocosm::io::csv::read_text_from;
use vorocosm::io::fits::parse_bintable;
use vorocosm::io::table::{Column, Dtype, Metadata, ReadOptions, TableFormat, TableWriter};

fn card(s: &str) -> Vec<u8> {
    let mut b = s.as_bytes().to_vec();
    b.resize(80, b' ');
    b
}

fn block(cards: &[Vec<u8>], end: bool) -> Vec<u8> {
    let mut b: Vec<u8> = cards.concat();
    if end {
        b.extend(card("END"));
    }
    let n = b.len().div_ceil(2880) * 2880;
    b.resize(n, b' ');
    b
}

fn primary() -> Vec<u8> {
    block(
        &[
            card("SIMPLE  =                    T"),
            card("BITPIX  =                    8"),
            card("NAXIS   =                    0"),
            card("EXTEND  =                    T"),
        ],
        true,
    )
}

/// A BINTABLE header with the given overrides, followed by `data` bytes.
fn table(over: &[(&str, &str)], end: bool, data: usize) -> Vec<u8> {
    let mut base: Vec<(String, String)> = [
        ("XTENSION", "'BINTABLE'"),
        ("BITPIX", "8"),
        ("NAXIS", "2"),
        ("NAXIS1", "8"),
        ("NAXIS2", "2"),
        ("PCOUNT", "0"),
        ("GCOUNT", "1"),
        ("TFIELDS", "1"),
        ("TTYPE1", "'x'"),
        ("TFORM1", "'D'"),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    for (k, v) in over {
        match base.iter_mut().find(|(a, _)| a == k) {
            Some(e) => e.1 = v.to_string(),
            None => base.push((k.to_string(), v.to_string())),
        }
    }
    let cards: Vec<Vec<u8>> = base
        .iter()
        .map(|(k, v)| card(&format!("{k:<8}= {v:>20}")))
        .collect();
    let mut b = primary();
    b.extend(block(&cards, end));
    b.extend(vec![0u8; data]);
    b
}

/// The hostile inputs, each with a fragment its error message must contain.
fn regressions() -> Vec<(&'static str, Vec<u8>, &'static str)> {
    let mut non_ascii = table(&[], true, 2880);
    // "é" straddling the key/value boundary of the TTYPE1 card (bytes 7..9): a char-boundary
    // slice panicked here.
    let ttype = 2880 + 8 * 80;
    non_ascii[ttype + 7] = 0xc3;
    non_ascii[ttype + 8] = 0xa9;
    let mut bad_first = table(&[], true, 2880);
    bad_first[9] = 0xff;
    vec![
        ("non_ascii_card", non_ascii, "byte 0xc3"),
        ("non_ascii_primary", bad_first, "byte 0xff"),
        (
            "tfields_1e18",
            table(&[("TFIELDS", "1000000000000000000")], true, 2880),
            "TFIELDS",
        ),
        (
            "tfields_real",
            table(&[("TFIELDS", "1E18")], true, 2880),
            "TFIELDS",
        ),
        (
            "tfields_negative",
            table(&[("TFIELDS", "-3")], true, 2880),
            "TFIELDS",
        ),
        (
            "tform_repeat_overflow",
            table(&[("TFORM1", "'99999999999999999999999D'")], true, 2880),
            "TFORM1",
        ),
        (
            "tform_width_overflow",
            table(&[("TFORM1", "'4611686018427387904D'")], true, 2880),
            "TFORM1",
        ),
        (
            "tform_sum_overflow",
            table(
                &[
                    ("TFIELDS", "2"),
                    ("TFORM1", "'18446744073709551615A'"),
                    ("TFORM2", "'18446744073709551615A'"),
                ],
                true,
                2880,
            ),
            "exceed NAXIS1",
        ),
        ("no_end", table(&[], false, 0), "no END card"),
        (
            "naxis_huge",
            table(&[("NAXIS", "1000000000")], true, 2880),
            "NAXIS",
        ),
        (
            "naxis2_huge",
            table(&[("NAXIS2", "9223372036854775807")], true, 2880),
            "overflows",
        ),
        (
            "zero_width_rows",
            table(
                &[
                    ("NAXIS1", "0"),
                    ("TFIELDS", "0"),
                    ("NAXIS2", "1000000000000"),
                ],
                true,
                0,
            ),
            "rows without bytes",
        ),
        (
            "bitpix_min",
            table(&[("BITPIX", "-9223372036854775808")], true, 2880),
            "BITPIX",
        ),
        (
            "gcount_negative",
            table(&[("GCOUNT", "-1")], true, 2880),
            "BINTABLE",
        ),
        (
            "truncated",
            table(&[("NAXIS2", "1000")], true, 16),
            "truncated",
        ),
        (
            "naxis1_mismatch",
            table(&[("NAXIS1", "9")], true, 2880),
            "NAXIS1",
        ),
        ("not_fits", b"SIMPLE".to_vec(), "not a FITS file"),
        (
            "primary_naxis_overflow",
            {
                let mut b = block(
                    &[
                        card("SIMPLE  =                    T"),
                        card("BITPIX  =                  -64"),
                        card("NAXIS   =                    2"),
                        card("NAXIS1  =  9223372036854775807"),
                        card("NAXIS2  =  9223372036854775807"),
                    ],
                    true,
                );
                b.extend(vec![0u8; 2880]);
                b
            },
            "overflows",
        ),
    ]
}

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/fits")
}

#[test]
fn hostile_headers_are_clear_errors() {
    let write = std::env::var_os("VOROCOSM_WRITE_CORPUS").is_some();
    for (name, bytes, needle) in regressions() {
        let e = match parse_bintable(&bytes, Path::new("x.fits")) {
            Ok(t) => panic!("{name}: accepted ({} rows)", t.nrows),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(needle), "{name}: '{e}' lacks '{needle}'");
        assert!(e.len() < 300, "{name}: {e}");
        if write {
            std::fs::create_dir_all(corpus_dir()).unwrap();
            std::fs::write(corpus_dir().join(format!("{name}.fits")), &bytes).unwrap();
        }
    }
}

#[test]
fn the_committed_corpus_never_panics() {
    let d = corpus_dir();
    let mut n = 0;
    for e in std::fs::read_dir(&d).unwrap() {
        let p = e.unwrap().path();
        let bytes = std::fs::read(&p).unwrap();
        let _ = parse_bintable(&bytes, &p);
        let _ = read_text_from(&bytes[..], &p, TableFormat::Csv, &ReadOptions::default());
        n += 1;
    }
    assert!(n >= 18, "corpus at {} has {n} files", d.display());
}

/// A valid table written by our writer (the seed of the mutations).
fn valid_fits() -> Vec<u8> {
    let p = std::env::temp_dir().join(format!("vorocosm-io-fuzz-{}.fits", std::process::id()));
    let cols = [
        Column::new("id", Dtype::I64),
        Column::new("x", Dtype::F64).unit(Some("Mpc".to_string())),
        Column::new("n", Dtype::U32),
        Column::new("ok", Dtype::Bool),
        Column::new("name", Dtype::Str(5)),
    ];
    let m = Metadata::default()
        .command("x".repeat(150))
        .with("a_long_key_name", 1.5);
    let mut w = TableWriter::create(&p, None, &cols, &m).unwrap();
    for i in 0..40 {
        w.row()
            .unwrap()
            .i64(i)
            .f64(i as f64 / 3.0)
            .u32(i as u32)
            .bool(i % 2 == 0)
            .str("ab")
            .end_row();
    }
    w.finish().unwrap();
    let b = std::fs::read(&p).unwrap();
    std::fs::remove_file(&p).unwrap();
    b
}

/// Cases per property: 384, or `PROPTEST_CASES` for heavier runs.
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(384)
}

fn numbers() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|x| x.to_string()),
        any::<u64>().prop_map(|x| x.to_string()),
        any::<f64>().prop_map(|x| format!("{x:E}")),
        (0u32..30).prop_map(|k| format!("1{}", "0".repeat(k as usize))),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("'99999999999999999999D'".to_string()),
        "'[0-9]{0,25}[A-Z]'",
        "[ -~]{0,70}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..6000)) {
        let _ = parse_bintable(&bytes, Path::new("r.fits"));
        let mut simple = b"SIMPLE  =".to_vec();
        simple.extend_from_slice(&bytes);
        let _ = parse_bintable(&simple, Path::new("r.fits"));
        let _ = read_text_from(&bytes[..], Path::new("r.csv"), TableFormat::Csv, &ReadOptions::default());
    }

    #[test]
    fn mutated_tables_never_panic(
        card_ix in 0usize..72,
        value in numbers(),
        flips in proptest::collection::vec((0usize..9000, any::<u8>()), 0..6),
        cut in proptest::option::of(0usize..9000),
    ) {
        let mut b = valid_fits();
        // Replace the value field of one card of the table header (blocks 2..).
        let at = 2880 + card_ix * 80;
        if at + 80 <= b.len() {
            let key = String::from_utf8_lossy(&b[at..at + 8]).into_owned();
            let c = card(&format!("{key}= {value:>20}"));
            b[at..at + 80].copy_from_slice(&c[..80]);
        }
        for (i, v) in flips {
            if i < b.len() {
                b[i] = v;
            }
        }
        if let Some(c) = cut {
            b.truncate(c);
        }
        let _ = parse_bintable(&b, Path::new("m.fits"));
    }

    #[test]
    fn mutated_csv_never_panics(
        rows in proptest::collection::vec(proptest::collection::vec("[ -~\t\"]{0,12}", 0..6), 0..20),
        sep in prop_oneof![Just(","), Just("\t"), Just(" "), Just(";"), Just("\r")],
        eol in prop_oneof![Just("\n"), Just("\r\n"), Just("\r")],
        junk in proptest::collection::vec(any::<u8>(), 0..4),
    ) {
        let mut text = String::from("x,y,z");
        text.push_str(eol);
        for r in &rows {
            text.push_str(&r.join(sep));
            text.push_str(eol);
        }
        let mut b = text.into_bytes();
        b.extend_from_slice(&junk);
        if let Ok(t) = read_text_from(&b[..], Path::new("m.csv"), TableFormat::Csv, &ReadOptions::default()) {
            let _ = vorocosm::io::points::points_from_table(t, &Default::default());
        }
    }
}
