//! FITS BINTABLE reading: a small file written byte by byte here (every supported TFORM with
//! repeat counts, TSCAL/TZERO, a character column), error cases, and the real SDSS DR7 sample
//! when it is present.

use std::io::Write;
use std::path::{Path, PathBuf};
use vorocosm::io::fits::read_bintable;

fn card(s: &str) -> String {
    assert!(s.len() <= 80, "card too long: {s}");
    format!("{s:<80}")
}

fn header_block(cards: &[String]) -> Vec<u8> {
    let mut h: String = cards.concat();
    h.push_str(&card("END"));
    while !h.len().is_multiple_of(2880) {
        h.push(' ');
    }
    h.into_bytes()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vorocosm-fits-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Writes a 3-row table with columns:
/// FLAG 2L (T/F/undefined), BYTE B, BITS 10X, SHORT I, USHORT I (TZERO 32768), INT J (TNULL), LONG K,
/// VEC 3E, DBL D (TSCAL 0.5, TZERO 10), NAME 4A.
fn write_test_file(path: &Path) {
    let cols = [
        ("FLAG", "2L"),
        ("BYTE", "B"),
        ("BITS", "10X"),
        ("SHORT", "I"),
        ("USHORT", "I"),
        ("INT", "J"),
        ("LONG", "K"),
        ("VEC", "3E"),
        ("DBL", "D"),
        ("NAME", "4A"),
    ];
    let row_len = 2 + 1 + 2 + 2 + 2 + 4 + 8 + 12 + 8 + 4;
    let mut cards = vec![
        card("XTENSION= 'BINTABLE'           / binary table extension"),
        card("BITPIX  =                    8"),
        card("NAXIS   =                    2"),
        card(&format!("NAXIS1  = {row_len:>20}")),
        card(&format!("NAXIS2  = {:>20}", 3)),
        card("PCOUNT  =                    0"),
        card("GCOUNT  =                    1"),
        card(&format!("TFIELDS = {:>20}", cols.len())),
    ];
    for (i, (n, f)) in cols.iter().enumerate() {
        let k = i + 1;
        cards.push(card(&format!("TTYPE{k:<3}= '{n:<8}'")));
        cards.push(card(&format!("TFORM{k:<3}= '{f:<8}'")));
    }
    cards.push(card("TZERO5  =                32768"));
    cards.push(card(
        "TNULL6  =          -1999999999 / row 1 of INT is null",
    ));
    cards.push(card("TSCAL9  =                  0.5"));
    cards.push(card("TZERO9  =                 10.0"));
    cards.push(card("TUNIT9  = 'Mpc     '"));
    let primary = header_block(&[
        card("SIMPLE  =                    T"),
        card("BITPIX  =                    8"),
        card("NAXIS   =                    0"),
        card("EXTEND  =                    T"),
    ]);
    let mut data = Vec::new();
    for r in 0..3i64 {
        data.push(if r % 2 == 0 { b'T' } else { b'F' });
        data.push([b'F', b'T', 0][r as usize]); // 0 = undefined logical
        data.push(200 + r as u8);
        data.extend_from_slice(&[0xAB, 0xC0]); // 10 bits in 2 bytes
        data.extend_from_slice(&(-1234i16 + r as i16).to_be_bytes());
        data.extend_from_slice(&((60000u16 - r as u16) as i32 - 32768).to_be_bytes()[2..]);
        data.extend_from_slice(&(-2_000_000_000i32 + r as i32).to_be_bytes());
        data.extend_from_slice(&(9_000_000_000_000i64 * (r + 1)).to_be_bytes());
        for e in 0..3 {
            data.extend_from_slice(&(0.25f32 * (r * 3 + e) as f32 - 1.5).to_be_bytes());
        }
        data.extend_from_slice(&(std::f64::consts::PI * (r + 1) as f64).to_be_bytes());
        data.extend_from_slice(b"ab  ");
    }
    assert_eq!(data.len(), 3 * row_len);
    while data.len() % 2880 != 0 {
        data.push(0);
    }
    let mut f = std::fs::File::create(path).unwrap();
    f.write_all(&primary).unwrap();
    f.write_all(&header_block(&cards)).unwrap();
    f.write_all(&data).unwrap();
}

#[test]
fn reads_every_numeric_tform_with_repeats_and_scaling() {
    let p = tmp("all_types.fits");
    write_test_file(&p);
    let t = read_bintable(&p).unwrap();
    assert_eq!(t.nrows, 3);
    assert_eq!(
        t.names,
        ["FLAG", "BYTE", "BITS", "SHORT", "USHORT", "INT", "LONG", "VEC", "DBL", "NAME"]
    );
    assert_eq!(t.repeats, [2, 1, 10, 1, 1, 1, 1, 3, 1, 4]);
    assert!(t.column("BITS").is_err());
    let flag = t.column("flag").unwrap();
    assert_eq!(flag[..5], [1.0, 0.0, 0.0, 1.0, 1.0]);
    assert!(flag[5].is_nan());
    assert_eq!(t.scalar_column("BYTE").unwrap(), [200.0, 201.0, 202.0]);
    assert_eq!(
        t.scalar_column("SHORT").unwrap(),
        [-1234.0, -1233.0, -1232.0]
    );
    assert_eq!(
        t.scalar_column("USHORT").unwrap(),
        [60000.0, 59999.0, 59998.0]
    );
    let int = t.scalar_column("INT").unwrap();
    assert_eq!((int[0], int[2]), (-2e9, -2e9 + 2.0));
    assert!(int[1].is_nan());
    assert_eq!(t.scalar_column("LONG").unwrap(), [9e12, 1.8e13, 2.7e13]);
    let v = t.column("VEC").unwrap();
    let want: Vec<f64> = (0..9).map(|i| 0.25 * i as f64 - 1.5).collect();
    assert_eq!(v, want.as_slice());
    let d = t.scalar_column("DBL").unwrap();
    for (r, x) in d.iter().enumerate() {
        assert_eq!(*x, 10.0 + 0.5 * std::f64::consts::PI * (r + 1) as f64);
    }
    assert_eq!(t.units[8].as_deref(), Some("Mpc"));
    assert!(t.column("NAME").is_err());
    assert!(t.scalar_column("VEC").is_err());
    let e = t.column("ra").unwrap_err().to_string();
    assert!(
        e.contains("missing column 'ra'") && e.contains("FLAG"),
        "{e}"
    );
}

#[test]
fn rejects_non_fits_and_missing_files() {
    let p = tmp("not_fits.txt");
    std::fs::write(&p, "z,ra,dec\n0.1,2,3\n").unwrap();
    assert!(read_bintable(&p)
        .unwrap_err()
        .to_string()
        .contains("not a FITS file"));
    assert!(read_bintable(tmp("absent.fits")).is_err());
    // A primary HDU only: no table.
    let q = tmp("primary_only.fits");
    std::fs::write(
        &q,
        header_block(&[
            card("SIMPLE  =                    T"),
            card("BITPIX  =                    8"),
            card("NAXIS   =                    0"),
        ]),
    )
    .unwrap();
    assert!(read_bintable(&q).is_err());
    // A truncated table and a table whose TFORMs disagree with NAXIS1.
    let full = tmp("full.fits");
    write_test_file(&full);
    let bytes = std::fs::read(&full).unwrap();
    let cut = tmp("cut.fits");
    std::fs::write(&cut, &bytes[..2 * 2880 + 50]).unwrap();
    assert!(read_bintable(&cut)
        .unwrap_err()
        .to_string()
        .contains("truncated"));
    let text = String::from_utf8_lossy(&bytes[2880..2 * 2880]).replace(
        "NAXIS1  =                   45",
        "NAXIS1  =                   46",
    );
    assert!(text.contains("NAXIS1  =                   46"));
    let mut bad = bytes[..2880].to_vec();
    bad.extend_from_slice(text.as_bytes());
    bad.extend_from_slice(&bytes[2 * 2880..]);
    let badp = tmp("bad_naxis1.fits");
    std::fs::write(&badp, &bad).unwrap();
    assert!(read_bintable(&badp)
        .unwrap_err()
        .to_string()
        .contains("NAXIS1"));
}

/// The SDSS DR7 volume-limited sample, found as ../shared/data relative to the working
/// directory (cargo runs tests in the crate root) or through VOROCOSM_SDSS.
fn sdss_path() -> Option<PathBuf> {
    let p = std::env::var_os("VOROCOSM_SDSS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/data/sdss-dr7-vollim.fits"));
    p.exists().then_some(p)
}

#[test]
fn reads_the_sdss_dr7_sample_when_present() {
    let Some(p) = sdss_path() else {
        println!("skipped: ../shared/data/sdss-dr7-vollim.fits not found");
        return;
    };
    let r: serde_json::Value =
        serde_json::from_str(include_str!("../fixtures/cosmo/sdss_reference.json")).unwrap();
    let t = read_bintable(&p).unwrap();
    assert_eq!(t.nrows as u64, r["nrows"].as_u64().unwrap());
    assert_eq!(t.names, ["z", "ra", "dec", "weight"]);
    // serde_json's default float parsing may be off by an ulp or two: compare to 1e-14.
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * a.abs().max(b.abs()).max(1e-300);
    for name in ["z", "ra", "dec", "weight"] {
        let c = t.scalar_column(name).unwrap();
        let s: f64 = c.iter().sum();
        let rs = &r["columns"][name];
        assert!(close(s, rs["sum"].as_f64().unwrap()), "{name} sum {s}");
        assert!(close(c[0], rs["first"].as_f64().unwrap()), "{name}");
        assert!(
            close(c[c.len() - 1], rs["last"].as_f64().unwrap()),
            "{name}"
        );
        let mn = c.iter().copied().fold(f64::INFINITY, f64::min);
        let mx = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(close(mn, rs["min"].as_f64().unwrap()), "{name} min {mn}");
        assert!(close(mx, rs["max"].as_f64().unwrap()), "{name} max {mx}");
    }
    // Cross-check every value against the fitsrs crate (an independent parser).
    let f = std::fs::File::open(&p).unwrap();
    let mut hdus = fitsrs::Fits::from_reader(std::io::BufReader::new(f));
    let cols: Vec<Vec<f64>> = ["z", "ra", "dec", "weight"]
        .iter()
        .map(|n| t.scalar_column(n).unwrap())
        .collect();
    let mut seen = 0usize;
    while let Some(Ok(hdu)) = hdus.next() {
        if let fitsrs::HDU::XBinaryTable(hdu) = hdu {
            for (i, row) in hdus.get_data(&hdu).row_iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    let fitsrs::DataValue::Float { value, .. } = v else {
                        panic!("unexpected value {v:?}");
                    };
                    assert_eq!(cols[j][i], f64::from(*value), "row {i} col {j}");
                }
                seen += 1;
            }
        }
    }
    assert_eq!(seen, t.nrows);
}

/// Why io::fits does not delegate to fitsrs 0.4.1: it decodes a logical field as `byte != 0`,
/// so 'F' (0x46) reads as true. (If a later fitsrs fixes this, this test says so.)
#[test]
fn fitsrs_reads_logical_false_as_true() {
    // A one-column table FLAG 2L with rows T F / F T / T <undefined>.
    let p = tmp("logical.fits");
    let mut bytes = header_block(&[
        card("SIMPLE  =                    T"),
        card("BITPIX  =                    8"),
        card("NAXIS   =                    0"),
        card("EXTEND  =                    T"),
    ]);
    bytes.extend_from_slice(&header_block(&[
        card("XTENSION= 'BINTABLE'"),
        card("BITPIX  =                    8"),
        card("NAXIS   =                    2"),
        card("NAXIS1  =                    2"),
        card("NAXIS2  =                    3"),
        card("PCOUNT  =                    0"),
        card("GCOUNT  =                    1"),
        card("TFIELDS =                    1"),
        card("TTYPE1  = 'FLAG    '"),
        card("TFORM1  = '2L      '"),
    ]));
    let mut data = b"TFFTT\0".to_vec();
    data.resize(2880, 0);
    bytes.extend_from_slice(&data);
    std::fs::write(&p, &bytes).unwrap();
    let f = std::fs::File::open(&p).unwrap();
    let mut hdus = fitsrs::Fits::from_reader(std::io::BufReader::new(f));
    let mut flags = Vec::new();
    while let Some(Ok(hdu)) = hdus.next() {
        if let fitsrs::HDU::XBinaryTable(hdu) = hdu {
            for row in hdus.get_data(&hdu).row_iter() {
                for v in row.iter() {
                    if let fitsrs::DataValue::Logical { value, .. } = v {
                        flags.push(*value);
                    }
                }
            }
        }
    }
    // fitsrs reports T T / T T / T F.
    assert_eq!(flags, [true, true, true, true, true, false]);
    let ours = read_bintable(&p).unwrap();
    let f = ours.column("FLAG").unwrap();
    assert_eq!(f[..5], [1.0, 0.0, 0.0, 1.0, 1.0]);
    assert!(f[5].is_nan());
}

#[test]
fn skips_an_image_extension_before_the_table() {
    let p = tmp("table_only.fits");
    write_test_file(&p);
    let bytes = std::fs::read(&p).unwrap();
    let mut out = bytes[..2880].to_vec(); // primary header
    out.extend_from_slice(&header_block(&[
        card("XTENSION= 'IMAGE   '"),
        card("BITPIX  =                   16"),
        card("NAXIS   =                    2"),
        card("NAXIS1  =                    3"),
        card("NAXIS2  =                    5"),
        card("PCOUNT  =                    0"),
        card("GCOUNT  =                    1"),
    ]));
    let mut img = vec![0x7fu8; 30];
    img.resize(2880, 0);
    out.extend_from_slice(&img);
    out.extend_from_slice(&bytes[2880..]);
    let q = tmp("image_then_table.fits");
    std::fs::write(&q, &out).unwrap();
    let t = read_bintable(&q).unwrap();
    assert_eq!(t.scalar_column("BYTE").unwrap(), [200.0, 201.0, 202.0]);
}
