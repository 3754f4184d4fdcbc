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

use super::table::{
    Column, ColumnData, Dtype, MetaValue, Metadata, ReadOptions, Table, TableColumn, TableFormat,
};
use crate::error::{Error, Result};
use std::io::{Seek, SeekFrom, Write};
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
    /// Exact integers of integer columns without scaling (TSCAL 1, integral TZERO) or nulls.
    ints: Vec<Option<Vec<i64>>>,
    /// Strings of `A` columns (one per row; trailing blanks and NULs removed).
    strs: Vec<Option<Vec<String>>>,
    /// Header keywords that are not structural (key, value as text).
    meta: Vec<(String, String)>,
    /// Descriptions (`TCOMMn`, else the comment of `TTYPEn`).
    descriptions: Vec<Option<String>>,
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
    /// An integer beyond i64 (e.g. TZERO = 9223372036854775808 of unsigned 64-bit columns).
    BigInt(i128),
    Real(f64),
}

impl CardValue {
    fn text(&self) -> String {
        match self {
            CardValue::Str(s) => s.clone(),
            CardValue::Logical(b) => if *b { "T" } else { "F" }.to_string(),
            CardValue::Int(i) => i.to_string(),
            CardValue::BigInt(i) => i.to_string(),
            CardValue::Real(x) => super::table::float_token(*x),
        }
    }
    fn as_f64(&self) -> Option<f64> {
        match self {
            CardValue::Int(i) => Some(*i as f64),
            CardValue::BigInt(i) => Some(*i as f64),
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
        _ => v
            .parse::<i64>()
            .map(CardValue::Int)
            .ok()
            .or_else(|| v.parse::<i128>().ok().map(CardValue::BigInt))
            .or_else(|| {
                v.replace(['D', 'd'], "E")
                    .parse::<f64>()
                    .ok()
                    .map(CardValue::Real)
            }),
    }
}

/// Parses one header starting at `pos`; returns the cards and the offset after the header.
///
/// Cards must be printable ASCII (FITS 4.0 §4.1.2.1). `HIERARCH` cards (ESO convention) give
/// keys with blanks; `CONTINUE` cards extend a string value ending in `&` (long-string
/// convention). Works on bytes: no slicing of text can split a character.
fn parse_header(bytes: &[u8], pos: usize, path: &Path) -> Result<(Cards, usize)> {
    let mut cards: Vec<(String, CardValue)> = Vec::new();
    let mut p = pos;
    // Index of the last string card whose value ended in '&'.
    let mut continued: Option<usize> = None;
    loop {
        let Some(card) = bytes.get(p..p.saturating_add(FITS_CARD)) else {
            return Err(format_err(
                path,
                format!(
                    "header at byte {pos} has no END card (the file ends after {} bytes)",
                    bytes.len()
                ),
            ));
        };
        if let Some(i) = card.iter().position(|&b| !(0x20..0x7f).contains(&b)) {
            return Err(format_err(
                path,
                format!(
                    "header card at byte {p} holds byte 0x{:02x} (FITS headers are printable ASCII)",
                    card[i]
                ),
            ));
        }
        p += FITS_CARD;
        // Printable ASCII: one byte per character, so byte slicing is character slicing.
        let text = std::str::from_utf8(card).unwrap_or_default();
        let key = text[..8].trim_end();
        if key == "END" {
            break;
        }
        if key == "CONTINUE" {
            if let Some(i) = continued.take() {
                if let Some(CardValue::Str(more)) = parse_value(&text[8..]) {
                    if let CardValue::Str(s) = &mut cards[i].1 {
                        s.pop(); // the '&'
                        s.push_str(&more);
                        if s.ends_with('&') {
                            continued = Some(i);
                        }
                    }
                }
            }
            continue;
        }
        continued = None;
        let (key, value) = if key == "HIERARCH" {
            match text[8..].split_once('=') {
                Some((k, v)) => (k.trim().to_string(), v),
                None => continue,
            }
        } else if &text[8..10] == "= " {
            (key.to_string(), &text[10..])
        } else {
            continue;
        };
        if let Some(v) = parse_value(value) {
            if matches!(&v, CardValue::Str(s) if s.ends_with('&')) {
                continued = Some(cards.len());
            }
            cards.push((key, v));
        }
    }
    let end = p.div_ceil(FITS_BLOCK) * FITS_BLOCK;
    let mut index = std::collections::HashMap::with_capacity(cards.len());
    for (i, (k, _)) in cards.iter().enumerate() {
        index.entry(k.clone()).or_insert(i);
    }
    Ok((Cards { list: cards, index }, end))
}

/// The keyword cards of one header, in order, with an index by key (the first card of a key
/// wins), so that look-ups stay O(1) however many cards a file has.
#[derive(Debug, Default)]
struct Cards {
    list: Vec<(String, CardValue)>,
    index: std::collections::HashMap<String, usize>,
}

fn get<'a>(cards: &'a Cards, key: &str) -> Option<&'a CardValue> {
    cards.index.get(key).map(|&i| &cards.list[i].1)
}

fn get_int(cards: &Cards, key: &str, path: &Path) -> Result<i64> {
    get(cards, key)
        .and_then(CardValue::as_i64)
        .ok_or_else(|| format_err(path, format!("missing or non-integer keyword {key}")))
}

/// Largest NAXIS (FITS 4.0 §4.4.1.1).
const MAX_NAXIS: i64 = 999;
/// Largest TFIELDS (FITS 4.0 §7.3.1).
const MAX_TFIELDS: i64 = 999;

/// Bytes of the data unit described by a header (FITS 4.0 eq. 2), before block padding; every
/// product is checked, and a size beyond the file is reported by the caller.
fn data_size(cards: &Cards, path: &Path) -> Result<usize> {
    let bitpix = get_int(cards, "BITPIX", path)?;
    if ![8, 16, 32, 64, -32, -64].contains(&bitpix) {
        return Err(format_err(
            path,
            format!("BITPIX = {bitpix} is not 8, 16, 32, 64, -32 or -64"),
        ));
    }
    let naxis = get_int(cards, "NAXIS", path)?;
    if !(0..=MAX_NAXIS).contains(&naxis) {
        return Err(format_err(
            path,
            format!("NAXIS = {naxis} is outside 0..{MAX_NAXIS}"),
        ));
    }
    if naxis == 0 {
        return Ok(0);
    }
    let overflow = || format_err(path, "the data size overflows");
    let mut n: i64 = 1;
    for i in 1..=naxis {
        let k = get_int(cards, &format!("NAXIS{i}"), path)?;
        if k < 0 {
            return Err(format_err(path, format!("NAXIS{i} = {k} is negative")));
        }
        n = n.checked_mul(k).ok_or_else(overflow)?;
    }
    let pcount = get(cards, "PCOUNT")
        .and_then(CardValue::as_i64)
        .unwrap_or(0);
    let gcount = get(cards, "GCOUNT")
        .and_then(CardValue::as_i64)
        .unwrap_or(1);
    if pcount < 0 || gcount < 0 {
        return Err(format_err(
            path,
            format!("PCOUNT = {pcount}, GCOUNT = {gcount}: must be >= 0"),
        ));
    }
    let size = (bitpix.abs() / 8)
        .checked_mul(gcount)
        .and_then(|x| x.checked_mul(pcount.checked_add(n)?))
        .ok_or_else(overflow)?;
    usize::try_from(size).map_err(|_| overflow())
}

/// Width in bytes of a field of `repeat` elements of TFORM type `t` (`None`: unknown type or
/// overflow).
fn field_width(t: char, repeat: usize) -> Option<usize> {
    match t {
        'L' | 'B' | 'A' => Some(repeat),
        'X' => Some(repeat.div_ceil(8)),
        'I' => repeat.checked_mul(2),
        'J' | 'E' => repeat.checked_mul(4),
        'K' | 'D' | 'C' | 'P' => repeat.checked_mul(8),
        'M' | 'Q' => repeat.checked_mul(16),
        _ => None,
    }
}

/// Parses a TFORMn value "rT..." into (repeat, type letter); `None` if malformed or the repeat
/// count does not fit.
fn parse_tform(s: &str) -> Option<(usize, char)> {
    let s = s.trim();
    let n = s.bytes().take_while(|c| c.is_ascii_digit()).count();
    let t = s[n..].chars().next()?;
    let r = if n == 0 { 1 } else { s[..n].parse().ok()? };
    Some((r, t.to_ascii_uppercase()))
}

/// Reads the first BINTABLE extension of a FITS file.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read; [`Error::Format`] if it is not a FITS file, has no
/// BINTABLE extension, is truncated, or its header is inconsistent (see [`parse_bintable`]).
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
    parse_bintable(&bytes, path)
}

/// Parses the first BINTABLE extension from the bytes of a FITS file (`path` is used in
/// messages). Never panics and never allocates more than a small multiple of `bytes.len()`,
/// whatever the bytes (fuzzed in `tests/fits_fuzz.rs`).
///
/// # Errors
/// [`Error::Format`]: no SIMPLE card, a card with non-ASCII bytes, no END card, keyword values
/// out of range (BITPIX, NAXIS ≤ 999, TFIELDS ≤ 999, negative or overflowing sizes, TFORMs that
/// do not add up to NAXIS1), a truncated data unit, no BINTABLE extension.
pub fn parse_bintable(bytes: &[u8], path: &Path) -> Result<FitsTable> {
    if !bytes.starts_with(b"SIMPLE  =") {
        return Err(format_err(path, "not a FITS file (no SIMPLE card)"));
    }
    let mut pos = 0usize;
    let mut first = true;
    while pos < bytes.len() {
        let (cards, data_start) = parse_header(bytes, pos, path)?;
        let is_table =
            !first && matches!(get(&cards, "XTENSION"), Some(CardValue::Str(s)) if s == "BINTABLE");
        if is_table {
            return decode_table(bytes, &cards, data_start, path);
        }
        let size = data_size(&cards, path)?;
        first = false;
        pos = size
            .div_ceil(FITS_BLOCK)
            .checked_mul(FITS_BLOCK)
            .and_then(|s| s.checked_add(data_start))
            .ok_or_else(|| format_err(path, "the data size overflows"))?;
    }
    Err(format_err(path, "no BINTABLE extension found"))
}

fn decode_table(bytes: &[u8], cards: &Cards, start: usize, path: &Path) -> Result<FitsTable> {
    let to_usize = |v: i64, k: &str| {
        usize::try_from(v).map_err(|_| format_err(path, format!("{k} = {v} is negative")))
    };
    let pcount = get(cards, "PCOUNT")
        .and_then(CardValue::as_i64)
        .unwrap_or(0);
    let gcount = get(cards, "GCOUNT")
        .and_then(CardValue::as_i64)
        .unwrap_or(1);
    if get_int(cards, "BITPIX", path)? != 8
        || get_int(cards, "NAXIS", path)? != 2
        || gcount != 1
        || pcount < 0
    {
        return Err(format_err(
            path,
            "a BINTABLE needs BITPIX = 8, NAXIS = 2, GCOUNT = 1 and PCOUNT >= 0",
        ));
    }
    let row_len = to_usize(get_int(cards, "NAXIS1", path)?, "NAXIS1")?;
    let nrows = to_usize(get_int(cards, "NAXIS2", path)?, "NAXIS2")?;
    let tfields = get_int(cards, "TFIELDS", path)?;
    if !(0..=MAX_TFIELDS).contains(&tfields) {
        return Err(format_err(
            path,
            format!("TFIELDS = {tfields} is outside 0..{MAX_TFIELDS}"),
        ));
    }
    let ncols = tfields as usize;
    let need = row_len
        .checked_mul(nrows)
        .and_then(|n| n.checked_add(start))
        .ok_or_else(|| format_err(path, "the table size overflows"))?;
    if bytes.len() < need {
        return Err(format_err(
            path,
            format!(
                "truncated: the table needs {need} bytes, the file has {}",
                bytes.len()
            ),
        ));
    }
    if row_len == 0 && nrows > 0 {
        return Err(format_err(
            path,
            format!("NAXIS1 = 0 with NAXIS2 = {nrows}: rows without bytes"),
        ));
    }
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
        let show = super::clip(&tform);
        let (r, t) = parse_tform(&tform)
            .ok_or_else(|| format_err(path, format!("TFORM{i} = '{show}' is not valid")))?;
        let w = field_width(t, r).ok_or_else(|| {
            format_err(
                path,
                format!("TFORM{i} = '{show}': unknown type or too large"),
            )
        })?;
        types.push(t);
        repeats.push(r);
        offsets.push(offset);
        offset = offset
            .checked_add(w)
            .filter(|&o| o <= row_len)
            .ok_or_else(|| {
                format_err(
                    path,
                    format!("the TFORMs up to TFORM{i} exceed NAXIS1 = {row_len} bytes per row"),
                )
            })?;
    }
    if offset != row_len {
        return Err(format_err(
            path,
            format!("the TFORMs add up to {offset} bytes per row but NAXIS1 = {row_len}"),
        ));
    }
    let mut values = Vec::with_capacity(ncols);
    let mut ints = Vec::with_capacity(ncols);
    let mut strs = Vec::with_capacity(ncols);
    for j in 0..ncols {
        let k = j + 1;
        let t = types[j];
        let r = repeats[j];
        if t == 'A' {
            // One string of r characters per row.
            let mut col = Vec::with_capacity(nrows);
            for i in 0..nrows {
                let base = start + i * row_len + offsets[j];
                let b = &bytes[base..base + r];
                let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
                col.push(String::from_utf8_lossy(&b[..end]).trim_end().to_string());
            }
            strs.push(Some(col));
        } else {
            strs.push(None);
        }
        let num = |key: &str| get(cards, &format!("{key}{k}")).and_then(CardValue::as_f64);
        let exact = matches!(t, 'B' | 'I' | 'J' | 'K')
            && num("TSCAL").unwrap_or(1.0) == 1.0
            && get(cards, &format!("TNULL{k}")).is_none();
        let tzero_int = match get(cards, &format!("TZERO{k}")) {
            None => Some(0i128),
            Some(CardValue::Int(z)) => Some(i128::from(*z)),
            Some(CardValue::Real(z)) if z.fract() == 0.0 && z.abs() <= 1.9e19 => Some(*z as i128),
            Some(CardValue::BigInt(z)) => Some(*z),
            _ => None,
        };
        if exact && tzero_int.is_some() {
            let z = tzero_int.unwrap_or(0);
            let w = field_width(t, 1).unwrap_or(1);
            let mut col = Vec::with_capacity(nrows * r);
            let mut ok = true;
            'rows: for i in 0..nrows {
                let base = start + i * row_len + offsets[j];
                for e in 0..r {
                    let b = &bytes[base + e * w..base + (e + 1) * w];
                    let raw: i128 = match t {
                        'B' => i128::from(b[0]),
                        'I' => i128::from(i16::from_be_bytes([b[0], b[1]])),
                        'J' => i128::from(i32::from_be_bytes([b[0], b[1], b[2], b[3]])),
                        _ => i128::from(i64::from_be_bytes([
                            b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7],
                        ])),
                    };
                    match i64::try_from(raw + z) {
                        Ok(v) => col.push(v),
                        Err(_) => {
                            ok = false;
                            break 'rows;
                        }
                    }
                }
            }
            ints.push(ok.then_some(col));
        } else {
            ints.push(None);
        }
    }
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
        // Unscaled columns are copied exactly (tzero + 1·x would turn −0.0 into +0.0).
        let scale = |x: f64| {
            if tscal == 1.0 && tzero == 0.0 {
                x
            } else {
                tzero + tscal * x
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
                        scale(raw as f64)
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
                    'E' => scale(f64::from(f32::from_be_bytes([b[0], b[1], b[2], b[3]]))),
                    _ => scale(f64::from_be_bytes([
                        b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7],
                    ])),
                };
                col.push(x);
            }
        }
        values.push(Some(col));
    }
    let structural = |k: &str| {
        const FIXED: [&str; 10] = [
            "XTENSION", "BITPIX", "NAXIS", "NAXIS1", "NAXIS2", "PCOUNT", "GCOUNT", "TFIELDS",
            "THEAP", "EXTEND",
        ];
        const INDEXED: [&str; 13] = [
            "TTYPE", "TFORM", "TUNIT", "TSCAL", "TZERO", "TNULL", "TDISP", "TDIM", "TCOMM", "TUCD",
            "TLMIN", "TLMAX", "TBCOL",
        ];
        FIXED.contains(&k)
            || INDEXED.iter().any(|p| {
                k.strip_prefix(p)
                    .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
            })
    };
    let meta = cards
        .list
        .iter()
        .filter(|(k, _)| !structural(k))
        .map(|(k, v)| (k.clone(), v.text()))
        .collect();
    let descriptions = (1..=ncols)
        .map(|i| match get(cards, &format!("TCOMM{i}")) {
            Some(CardValue::Str(s)) => Some(s.clone()),
            _ => None,
        })
        .collect();
    Ok(FitsTable {
        path: path.to_path_buf(),
        names,
        units,
        types,
        repeats,
        nrows,
        values,
        ints,
        strs,
        meta,
        descriptions,
    })
}

impl FitsTable {
    /// Header keywords that are not part of the table structure (e.g. `CREATOR`, `RNGSEED`), with
    /// their values as text.
    pub fn meta(&self) -> &[(String, String)] {
        &self.meta
    }

    /// Converts to the generic [`Table`]: integer columns exact (`I64`), `A` columns as strings,
    /// logicals as booleans when none is undefined, the rest as floats.
    pub fn into_table(self) -> Table {
        let mut columns = Vec::with_capacity(self.names.len());
        for (j, name) in self.names.iter().enumerate() {
            let data = if let Some(s) = &self.strs[j] {
                ColumnData::Str(s.clone())
            } else if let Some(v) = &self.ints[j] {
                ColumnData::I64(v.clone())
            } else if let Some(v) = &self.values[j] {
                if self.types[j] == 'L' && v.iter().all(|x| !x.is_nan()) {
                    ColumnData::Bool(v.iter().map(|&x| x == 1.0).collect())
                } else {
                    ColumnData::F64(v.clone())
                }
            } else {
                continue;
            };
            columns.push(TableColumn {
                name: name.clone(),
                unit: self.units[j].clone(),
                description: self.descriptions[j].clone(),
                repeat: if self.types[j] == 'A' {
                    1
                } else {
                    self.repeats[j]
                },
                data,
            });
        }
        Table {
            path: self.path,
            format: TableFormat::Fits,
            columns,
            nrows: self.nrows,
            meta: self.meta,
            delimiter: None,
        }
    }
}

/// Reads the first BINTABLE extension of a FITS file as a [`Table`] (see
/// [`FitsTable::into_table`]); `opts.select` is checked (every selected column must exist).
///
/// # Errors
/// As [`read_bintable`]; [`Error::MissingColumn`] for a selected column that is absent.
pub fn read_table(path: &Path, opts: &ReadOptions) -> Result<Table> {
    let t = read_bintable(path)?.into_table();
    if let Some(sel) = &opts.select {
        for s in sel {
            t.column(s)?;
        }
    }
    Ok(t)
}

// ---------------------------------------------------------------------------------------------
// Writing

/// What a streaming BINTABLE writer must remember to finish the file.
#[derive(Clone, Copy, Debug)]
pub struct FitsStream {
    /// File offset of the NAXIS2 card.
    naxis2_card: u64,
    /// File offset where the data begin.
    data_start: u64,
    /// Bytes per row.
    row_bytes: u64,
}

/// Escapes what a FITS header (printable ASCII only) cannot hold as `\u{..}`.
fn fits_ascii(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if (' '..='~').contains(&c) {
            out.push(c);
        } else {
            out.extend(c.escape_unicode());
        }
    }
    out
}

/// An 80-byte card: `key` (≤ 8 characters, or a HIERARCH key), value field and comment.
fn card(key: &str, value: &str, comment: &str) -> Vec<u8> {
    let mut s = if key.len() <= 8 && !key.contains(' ') {
        format!("{key:<8}= {value}")
    } else {
        format!("HIERARCH {key} = {value}")
    };
    if !comment.is_empty() && s.len() + 3 < FITS_CARD {
        s.push_str(" / ");
        s.push_str(&fits_ascii(comment));
    }
    let mut b = s.into_bytes();
    b.truncate(FITS_CARD);
    b.resize(FITS_CARD, b' ');
    b
}

/// A fixed-format number or logical, right-justified in columns 11–30.
fn num_card(key: &str, value: &str, comment: &str) -> Vec<u8> {
    card(key, &format!("{value:>20}"), comment)
}

/// A string-valued keyword; values too long for one card continue on `CONTINUE` cards (the
/// HEASARC long-string convention, read by astropy and cfitsio).
fn string_cards(key: &str, value: &str, comment: &str) -> Vec<u8> {
    let v = fits_ascii(value);
    let prefix = if key.len() <= 8 && !key.contains(' ') {
        10
    } else {
        key.len() + 12
    };
    // Room for the quoted text on the first card (quotes, and '&' when continued).
    let room_first = FITS_CARD.saturating_sub(prefix + 3).max(8);
    let esc_len = |s: &str| s.len() + s.matches('\'').count();
    let quoted = |s: &str, width: usize| {
        let e = s.replace('\'', "''");
        format!("'{e:<width$}'")
    };
    if esc_len(&v) + 2 + prefix <= FITS_CARD {
        return card(key, &quoted(&v, 8.min(FITS_CARD - prefix - 2)), comment);
    }
    // Split into chunks whose escaped length fits, never inside a doubled quote.
    let mut chunks = Vec::new();
    let mut cur = String::new();
    let mut room = room_first;
    for c in v.chars() {
        let w = if c == '\'' { 2 } else { 1 };
        if esc_len(&cur) + w > room {
            chunks.push(std::mem::take(&mut cur));
            room = FITS_CARD - 10 - 3;
        }
        cur.push(c);
    }
    chunks.push(cur);
    let mut out = Vec::new();
    let last = chunks.len() - 1;
    for (i, ch) in chunks.iter().enumerate() {
        let amp = if i < last { "&" } else { "" };
        let text = quoted(&format!("{ch}{amp}"), 0);
        let cm = if i == last { comment } else { "" };
        if i == 0 {
            out.extend(card(key, &text, cm));
        } else {
            let mut s = format!("CONTINUE  {text}");
            if !cm.is_empty() && s.len() + 3 < FITS_CARD {
                s.push_str(" / ");
                s.push_str(&fits_ascii(cm));
            }
            let mut b = s.into_bytes();
            b.truncate(FITS_CARD);
            b.resize(FITS_CARD, b' ');
            out.extend(b);
        }
    }
    out
}

fn real(x: f64) -> String {
    super::table::float_token(x).replace('e', "E")
}

/// Cards of one metadata entry. FITS keys: the documented ones, else the key upper-cased
/// (`HIERARCH` when longer than 8 characters or not of `A-Z0-9_-`).
fn meta_cards(key: &str, v: &MetaValue) -> Vec<u8> {
    let (k, comment) = match key {
        "version" => ("CREATOR".to_string(), "software that wrote the file"),
        "command" => ("CMDLINE".to_string(), "command line"),
        "rng_seed" => ("RNGSEED".to_string(), "random number generator seed"),
        "domain_lo" => ("DOMLO".to_string(), "analysis box, lower corner"),
        "domain_hi" => ("DOMHI".to_string(), "analysis box, upper corner"),
        "periodic" => ("PERIODIC".to_string(), "fully periodic box"),
        "amplify" => ("AMPLIFY".to_string(), "amplify guard factor (box sides)"),
        "length_unit" => ("LENUNIT".to_string(), "unit of lengths"),
        other => (fits_ascii(other).to_ascii_uppercase(), ""),
    };
    let short_ok = |k: &str| {
        k.len() <= 8
            && k.bytes()
                .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b == b'_' || b == b'-')
    };
    let key_for = |k: &str| {
        if short_ok(k) {
            k.to_string()
        } else {
            k.replace(' ', "_")
        }
    };
    match v {
        MetaValue::Bool(b) => num_card(&key_for(&k), if *b { "T" } else { "F" }, comment),
        MetaValue::Int(i) => num_card(&key_for(&k), &i.to_string(), comment),
        MetaValue::UInt(u) => num_card(&key_for(&k), &u.to_string(), comment),
        MetaValue::Float(x) if x.is_finite() => num_card(&key_for(&k), &real(*x), comment),
        MetaValue::Float(x) => string_cards(&key_for(&k), &x.to_string(), comment),
        MetaValue::Str(s) => string_cards(&key_for(&k), s, comment),
        MetaValue::Vec3(p) => {
            let mut out = Vec::new();
            for (a, x) in p.iter().enumerate() {
                let kk = key_for(&format!("{k}{}", a + 1));
                if x.is_finite() {
                    out.extend(num_card(&kk, &real(*x), comment));
                } else {
                    out.extend(string_cards(&kk, &x.to_string(), comment));
                }
            }
            out
        }
    }
}

fn pad_block(h: &mut Vec<u8>, fill: u8) {
    let n = h.len().div_ceil(FITS_BLOCK) * FITS_BLOCK;
    h.resize(n, fill);
}

fn invalid(msg: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, msg)
}

/// Writes the primary HDU and the BINTABLE header (NAXIS2 = 0 until [`FitsStream::finish`]).
///
/// # Errors
/// Write failures; `InvalidInput` for a column name or unit that is not printable ASCII, or
/// more than 999 columns.
pub fn write_table_header<W: Write + Seek>(
    w: &mut W,
    columns: &[Column],
    meta: &Metadata,
) -> std::io::Result<FitsStream> {
    if columns.len() > 999 {
        return Err(invalid(format!(
            "FITS tables hold at most 999 columns, not {}",
            columns.len()
        )));
    }
    for c in columns {
        let ascii = |s: &str| s.bytes().all(|b| (0x20..0x7f).contains(&b));
        if !ascii(&c.name) || c.unit.as_deref().is_some_and(|u| !ascii(u)) {
            return Err(invalid(format!(
                "column '{}': FITS column names and units must be printable ASCII",
                super::clip(&c.name)
            )));
        }
    }
    let start = w.stream_position()?;
    let mut h = Vec::with_capacity(2 * FITS_BLOCK);
    h.extend(num_card("SIMPLE", "T", "conforms to FITS standard"));
    h.extend(num_card("BITPIX", "8", "array data type"));
    h.extend(num_card("NAXIS", "0", "no primary data"));
    h.extend(num_card("EXTEND", "T", "extensions follow"));
    h.extend(card("END", "", ""));
    h.truncate(h.len() - FITS_CARD);
    h.extend(
        b"END"
            .iter()
            .copied()
            .chain(std::iter::repeat_n(b' ', FITS_CARD - 3)),
    );
    pad_block(&mut h, b' ');
    let row_bytes: usize = columns.iter().map(|c| c.dtype.fits_width()).sum();
    h.extend(string_cards(
        "XTENSION",
        "BINTABLE",
        "binary table extension",
    ));
    h.extend(num_card("BITPIX", "8", "8-bit bytes"));
    h.extend(num_card("NAXIS", "2", "2-dimensional table"));
    h.extend(num_card(
        "NAXIS1",
        &row_bytes.to_string(),
        "width of a row in bytes",
    ));
    let naxis2_card = start + h.len() as u64;
    h.extend(num_card("NAXIS2", "0", "number of rows"));
    h.extend(num_card("PCOUNT", "0", "no heap"));
    h.extend(num_card("GCOUNT", "1", "one group"));
    h.extend(num_card(
        "TFIELDS",
        &columns.len().to_string(),
        "number of columns",
    ));
    for (i, c) in columns.iter().enumerate() {
        let n = i + 1;
        h.extend(string_cards(
            &format!("TTYPE{n}"),
            &c.name,
            c.description.as_deref().unwrap_or(""),
        ));
        h.extend(string_cards(
            &format!("TFORM{n}"),
            &c.dtype.fits_tform(),
            "",
        ));
        if let Some(u) = &c.unit {
            h.extend(string_cards(&format!("TUNIT{n}"), u, ""));
        }
        if c.dtype == Dtype::U32 {
            h.extend(num_card(
                &format!("TZERO{n}"),
                "2147483648",
                "unsigned 32-bit",
            ));
            h.extend(num_card(&format!("TSCAL{n}"), "1", ""));
        }
        if let Some(d) = &c.description {
            h.extend(string_cards(&format!("TCOMM{n}"), d, ""));
        }
    }
    if columns.iter().any(|c| c.description.is_some()) || meta.command.is_some() {
        h.extend(string_cards(
            "LONGSTRN",
            "OGIP 1.0",
            "long strings: CONTINUE convention",
        ));
    }
    for (k, v) in meta.entries() {
        h.extend(meta_cards(&k, &v));
    }
    h.extend(
        b"END"
            .iter()
            .copied()
            .chain(std::iter::repeat_n(b' ', FITS_CARD - 3)),
    );
    pad_block(&mut h, b' ');
    w.write_all(&h)?;
    Ok(FitsStream {
        naxis2_card,
        data_start: start + h.len() as u64,
        row_bytes: row_bytes as u64,
    })
}

impl FitsStream {
    /// Pads the data to a whole block and writes the row count into NAXIS2.
    ///
    /// # Errors
    /// Write or seek failures; `InvalidData` if the bytes written are not `rows` whole rows.
    pub fn finish<W: Write + Seek>(&self, w: &mut W, rows: u64) -> std::io::Result<()> {
        let end = w.stream_position()?;
        let data = end - self.data_start;
        if data != rows * self.row_bytes {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "FITS table: {data} data bytes for {rows} rows of {} bytes",
                    self.row_bytes
                ),
            ));
        }
        let pad = data.div_ceil(FITS_BLOCK as u64) * FITS_BLOCK as u64 - data;
        w.write_all(&vec![0u8; pad as usize])?;
        w.seek(SeekFrom::Start(self.naxis2_card))?;
        w.write_all(&num_card("NAXIS2", &rows.to_string(), "number of rows"))?;
        w.seek(SeekFrom::End(0))?;
        Ok(())
    }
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
