//! Reading FITS binary tables (BINTABLE extensions) into numeric columns.
//!
//! A small, careful reader of the FITS 4.0 standard's BINTABLE layout: headers are 2880-byte
//! blocks of 80-character cards ending with `END`; a table row is NAXIS1 bytes, its fields laid
//! out in TFORMn order, big-endian, `r` elements each for a repeat count `r`. Supported numeric
//! codes: L (logical), B (u8), I (i16), J (i32), K (i64), E (f32), D (f64), with repeat counts,
//! TSCALn/TZEROn scaling and TNULLn (integer nulls → NaN). Columns of type A, X, C, M, P, Q are
//! skipped over correctly (their widths are known) but carry no numeric values.
//!
//! Why not `fitsrs` (in Cargo.toml)? fitsrs 0.4.1 reads the SDSS sample's E columns correctly,
//! and `tests/fits_bintable.rs` uses it as an independent cross-check, but it decodes logical
//! (L) fields as `byte != 0`, so 'F' (0x46) reads as true; and it has no TSCAL/TZERO/TNULL
//! handling. This reader is ~200 lines, reads the whole file at once (catalogs of a few 10⁵
//! rows) and reports malformed input as [`Error::Format`].

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Size of a FITS block (bytes).
pub const FITS_BLOCK: usize = 2880;
/// Size of a header card (bytes).
pub const FITS_CARD: usize = 80;

/// The numeric content of one BINTABLE extension.
///
/// `values[j]` holds column j in row-major order: `nrows × repeats[j]` numbers, element e of
/// row i at `i * repeats[j] + e`. Logical values are 1.0 (T), 0.0 (F) and NaN (undefined, byte 0);
/// integer values equal to TNULLn are NaN.
#[derive(Debug, Clone)]
pub struct FitsTable {
    /// The file the table was read from.
    pub path: PathBuf,
    /// Column names (TTYPEn, trailing blanks removed; `colN` when absent), in file order.
    pub names: Vec<String>,
    /// Units (TUNITn) when given.
    pub units: Vec<Option<String>>,
    /// TFORM data-type letter of each column.
    pub types: Vec<char>,
    /// Repeat count of each column (elements per row).
    pub repeats: Vec<usize>,
    /// Number of rows (NAXIS2).
    pub nrows: usize,
    values: Vec<Option<Vec<f64>>>,
}

impl FitsTable {
    /// Index of a column by case-insensitive name.
    ///
    /// # Errors
    /// [`Error::MissingColumn`] listing the columns present.
    pub fn column_index(&self, name: &str) -> Result<usize> {
        self.names
            .iter()
            .position(|n| n.eq_ignore_ascii_case(name.trim()))
            .ok_or_else(|| Error::MissingColumn {
                path: self.path.clone(),
                name: name.to_string(),
                found: self.names.join(", "),
            })
    }

    /// All values of a column (row-major, `nrows × repeat`), scaled by TSCALn/TZEROn.
    ///
    /// # Errors
    /// [`Error::MissingColumn`] if absent; [`Error::Format`] if the column is not numeric.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        let j = self.column_index(name)?;
        self.values[j].as_deref().ok_or_else(|| Error::Format {
            path: self.path.clone(),
            line: 0,
            msg: format!(
                "column '{}' (TFORM {}) is not numeric",
                self.names[j], self.types[j]
            ),
        })
    }

    /// A scalar column (repeat count 1) as a vector of `nrows` values.
    ///
    /// # Errors
    /// As [`Self::column`]; [`Error::Format`] if the repeat count is not 1.
    pub fn scalar_column(&self, name: &str) -> Result<Vec<f64>> {
        let j = self.column_index(name)?;
        if self.repeats[j] != 1 {
            return Err(Error::Format {
                path: self.path.clone(),
                line: 0,
                msg: format!(
                    "column '{}' has {} elements per row; expected a scalar",
                    self.names[j], self.repeats[j]
                ),
            });
        }
        Ok(self.column(name)?.to_vec())
    }
}

fn format_err(path: &Path, msg: impl Into<String>) -> Error {
    Error::Format {
        path: path.to_path_buf(),
        line: 0,
        msg: msg.into(),
    }
}

/// A header value: string, logical, integer or real (FITS 4.0 §4.2).
#[derive(Debug, Clone, PartialEq)]
enum CardValue {
    Str(String),
    Logical(bool),
    Int(i64),
    Real(f64),
}

impl CardValue {
    fn as_f64(&self) -> Option<f64> {
        match self {
            CardValue::Int(i) => Some(*i as f64),
            CardValue::Real(x) => Some(*x),
            _ => None,
        }
    }
    fn as_i64(&self) -> Option<i64> {
        match self {
            CardValue::Int(i) => Some(*i),
            _ => None,
        }
    }
}

fn parse_value(field: &str) -> Option<CardValue> {
    let t = field.trim_start();
    if let Some(rest) = t.strip_prefix('\'') {
        // Quoted string; '' is an escaped quote. Trailing blanks are not significant.
        let mut out = String::new();
        let mut chars = rest.chars().peekable();
        while let Some(c) = chars.next() {
            if c == '\'' {
                if chars.peek() == Some(&'\'') {
                    out.push('\'');
                    chars.next();
                } else {
                    return Some(CardValue::Str(out.trim_end().to_string()));
                }
            } else {
                out.push(c);
            }
        }
        return None; // unterminated
    }
    let v = t.split('/').next().unwrap_or("").trim();
    match v {
        "" => None,
        "T" => Some(CardValue::Logical(true)),
        "F" => Some(CardValue::Logical(false)),
        _ => v.parse::<i64>().map(CardValue::Int).ok().or_else(|| {
            v.replace(['D', 'd'], "E")
                .parse::<f64>()
                .ok()
                .map(CardValue::Real)
        }),
    }
}

/// Parses one header starting at `pos`; returns the cards and the offset after the header.
fn parse_header(
    bytes: &[u8],
    pos: usize,
    path: &Path,
) -> Result<(Vec<(String, CardValue)>, usize)> {
    let mut cards = Vec::new();
    let mut p = pos;
    loop {
        let card = bytes
            .get(p..p + FITS_CARD)
            .ok_or_else(|| format_err(path, format!("header at byte {pos} has no END card")))?;
        p += FITS_CARD;
        let text = std::str::from_utf8(card).map_err(|_| {
            format_err(
                path,
                format!("non-ASCII header card at byte {}", p - FITS_CARD),
            )
        })?;
        let key = text[..8].trim_end();
        if key == "END" {
            break;
        }
        if &text[8..10] == "= " {
            if let Some(v) = parse_value(&text[10..]) {
                cards.push((key.to_string(), v));
            }
        }
    }
    let end = p.div_ceil(FITS_BLOCK) * FITS_BLOCK;
    Ok((cards, end))
}

fn get<'a>(cards: &'a [(String, CardValue)], key: &str) -> Option<&'a CardValue> {
    cards.iter().find(|(k, _)| k == key).map(|(_, v)| v)
}

fn get_int(cards: &[(String, CardValue)], key: &str, path: &Path) -> Result<i64> {
    get(cards, key)
        .and_then(CardValue::as_i64)
        .ok_or_else(|| format_err(path, format!("missing or non-integer keyword {key}")))
}

/// Bytes of the data unit described by a header (FITS 4.0 eq. 2), before block padding.
fn data_size(cards: &[(String, CardValue)], path: &Path) -> Result<usize> {
    let bitpix = get_int(cards, "BITPIX", path)?;
    let naxis = get_int(cards, "NAXIS", path)?;
    if naxis == 0 {
        return Ok(0);
    }
    let mut n: i64 = 1;
    for i in 1..=naxis {
        n = n
            .checked_mul(get_int(cards, &format!("NAXIS{i}"), path)?)
            .ok_or_else(|| format_err(path, "data size overflows"))?;
    }
    let pcount = get(cards, "PCOUNT")
        .and_then(CardValue::as_i64)
        .unwrap_or(0);
    let gcount = get(cards, "GCOUNT")
        .and_then(CardValue::as_i64)
        .unwrap_or(1);
    let size = bitpix.abs() / 8 * gcount * (pcount + n);
    usize::try_from(size).map_err(|_| format_err(path, "negative data size"))
}

/// Width in bytes of a field of `repeat` elements of TFORM type `t`.
fn field_width(t: char, repeat: usize) -> Option<usize> {
    Some(match t {
        'L' | 'B' | 'A' => repeat,
        'X' => repeat.div_ceil(8),
        'I' => 2 * repeat,
        'J' | 'E' => 4 * repeat,
        'K' | 'D' | 'C' | 'P' => 8 * repeat,
        'M' | 'Q' => 16 * repeat,
        _ => return None,
    })
}

/// Parses a TFORMn value "rT..." into (repeat, type letter).
fn parse_tform(s: &str) -> Option<(usize, char)> {
    let s = s.trim();
    let digits: String = s.chars().take_while(|c| c.is_ascii_digit()).collect();
    let t = s[digits.len()..].chars().next()?;
    let r = if digits.is_empty() {
        1
    } else {
        digits.parse().ok()?
    };
    Some((r, t.to_ascii_uppercase()))
}

/// Reads the first BINTABLE extension of a FITS file.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read; [`Error::Format`] if it is not a FITS file, has no
/// BINTABLE extension, is truncated, or its TFORMs do not add up to NAXIS1.
///
/// # Examples
/// ```no_run
/// let t = vorocosm::io::fits::read_bintable("../shared/data/sdss-dr7-vollim.fits").unwrap();
/// let z = t.scalar_column("z").unwrap();
/// assert_eq!(z.len(), t.nrows);
/// ```
pub fn read_bintable(path: impl AsRef<Path>) -> Result<FitsTable> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if !bytes.starts_with(b"SIMPLE  =") {
        return Err(format_err(path, "not a FITS file (no SIMPLE card)"));
    }
    let mut pos = 0usize;
    let mut first = true;
    while pos < bytes.len() {
        let (cards, data_start) = parse_header(&bytes, pos, path)?;
        let size = data_size(&cards, path)?;
        let next = data_start + size.div_ceil(FITS_BLOCK) * FITS_BLOCK;
        let is_table =
            !first && matches!(get(&cards, "XTENSION"), Some(CardValue::Str(s)) if s == "BINTABLE");
        first = false;
        if is_table {
            return decode_table(&bytes, &cards, data_start, path);
        }
        pos = next;
    }
    Err(format_err(path, "no BINTABLE extension found"))
}

fn decode_table(
    bytes: &[u8],
    cards: &[(String, CardValue)],
    start: usize,
    path: &Path,
) -> Result<FitsTable> {
    let to_usize = |v: i64, k: &str| {
        usize::try_from(v).map_err(|_| format_err(path, format!("{k} = {v} is negative")))
    };
    let row_len = to_usize(get_int(cards, "NAXIS1", path)?, "NAXIS1")?;
    let nrows = to_usize(get_int(cards, "NAXIS2", path)?, "NAXIS2")?;
    let ncols = to_usize(get_int(cards, "TFIELDS", path)?, "TFIELDS")?;
    let mut names = Vec::with_capacity(ncols);
    let mut units = Vec::with_capacity(ncols);
    let mut types = Vec::with_capacity(ncols);
    let mut repeats = Vec::with_capacity(ncols);
    let mut offsets = Vec::with_capacity(ncols);
    let mut offset = 0usize;
    for i in 1..=ncols {
        let s = |k: &str| match get(cards, &format!("{k}{i}")) {
            Some(CardValue::Str(s)) => Some(s.clone()),
            _ => None,
        };
        names.push(s("TTYPE").unwrap_or(format!("col{i}")));
        units.push(s("TUNIT"));
        let tform = s("TFORM").ok_or_else(|| format_err(path, format!("TFORM{i} missing")))?;
        let (r, t) = parse_tform(&tform)
            .ok_or_else(|| format_err(path, format!("TFORM{i} = '{tform}' is not valid")))?;
        let w = field_width(t, r)
            .ok_or_else(|| format_err(path, format!("TFORM{i} = '{tform}': unknown type '{t}'")))?;
        types.push(t);
        repeats.push(r);
        offsets.push(offset);
        offset += w;
    }
    if offset != row_len {
        return Err(format_err(
            path,
            format!("the TFORMs add up to {offset} bytes per row but NAXIS1 = {row_len}"),
        ));
    }
    let need = start + row_len * nrows;
    if bytes.len() < need {
        return Err(format_err(
            path,
            format!(
                "truncated: the table needs {need} bytes, the file has {}",
                bytes.len()
            ),
        ));
    }
    let mut values = Vec::with_capacity(ncols);
    for j in 0..ncols {
        let k = j + 1;
        let num = |key: &str| get(cards, &format!("{key}{k}")).and_then(CardValue::as_f64);
        let tscal = num("TSCAL").unwrap_or(1.0);
        let tzero = num("TZERO").unwrap_or(0.0);
        let tnull = get(cards, &format!("TNULL{k}")).and_then(CardValue::as_i64);
        let (t, r) = (types[j], repeats[j]);
        let w = match t {
            'L' | 'B' => 1,
            'I' => 2,
            'J' | 'E' => 4,
            'K' | 'D' => 8,
            _ => {
                values.push(None);
                continue;
            }
        };
        let mut col = Vec::with_capacity(nrows * r);
        for i in 0..nrows {
            let base = start + i * row_len + offsets[j];
            for e in 0..r {
                let b = &bytes[base + e * w..base + (e + 1) * w];
                let int = |raw: i64| {
                    if tnull == Some(raw) {
                        f64::NAN
                    } else {
                        tzero + tscal * raw as f64
                    }
                };
                let x = match t {
                    'L' => match b[0] {
                        b'T' => 1.0,
                        b'F' => 0.0,
                        _ => f64::NAN,
                    },
                    'B' => int(i64::from(b[0])),
                    'I' => int(i64::from(i16::from_be_bytes([b[0], b[1]]))),
                    'J' => int(i64::from(i32::from_be_bytes([b[0], b[1], b[2], b[3]]))),
                    'K' => int(i64::from_be_bytes([
                        b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7],
                    ])),
                    'E' => tzero + tscal * f64::from(f32::from_be_bytes([b[0], b[1], b[2], b[3]])),
                    _ => {
                        tzero
                            + tscal
                                * f64::from_be_bytes([
                                    b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7],
                                ])
                    }
                };
                col.push(x);
            }
        }
        values.push(Some(col));
    }
    Ok(FitsTable {
        path: path.to_path_buf(),
        names,
        units,
        types,
        repeats,
        nrows,
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn card_values() {
        assert_eq!(
            parse_value(" 'BINTABLE'           / comment"),
            Some(CardValue::Str("BINTABLE".into()))
        );
        assert_eq!(
            parse_value(" 'O''Hara '"),
            Some(CardValue::Str("O'Hara".into()))
        );
        assert_eq!(
            parse_value("                   T / x"),
            Some(CardValue::Logical(true))
        );
        assert_eq!(
            parse_value("               120606"),
            Some(CardValue::Int(120606))
        );
        assert_eq!(parse_value("  1.5D2"), Some(CardValue::Real(150.0)));
        assert_eq!(parse_value("  -0.25E-1 / c"), Some(CardValue::Real(-0.025)));
        assert_eq!(parse_value("   "), None);
    }

    #[test]
    fn tform_parsing() {
        assert_eq!(parse_tform("E"), Some((1, 'E')));
        assert_eq!(parse_tform("3D "), Some((3, 'D')));
        assert_eq!(parse_tform("12j"), Some((12, 'J')));
        assert_eq!(parse_tform(""), None);
    }
}
