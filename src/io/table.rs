//! Tables: typed columns, self-describing metadata, a streaming writer for CSV, ECSV and FITS
//! BINTABLE, and the in-memory [`Table`] the readers return.
//!
//! # Writing
//! A table is a list of [`Column`]s (name, [`Dtype`], unit, description) and a [`Metadata`]
//! record (version, command line, RNG seed, domain, periodicity, amplify, length unit, free
//! key/values). [`TableWriter`] streams rows to a file (atomically, see [`super::output`]) or to
//! standard output, in the [`TableFormat`] chosen by the file's extension or given explicitly:
//!
//! * **CSV** (`.csv`, and `-`): one header row of column names, then rows — no comment lines, so
//!   `pandas.read_csv`, R's `read.csv`, `numpy.genfromtxt(names=True)` and spreadsheets read it
//!   with their defaults. Units and metadata are not in a plain CSV: choose ECSV for them (an ECSV
//!   file *is* a CSV with a `#`-commented YAML header, which `pandas.read_csv(comment="#")` and
//!   `numpy.genfromtxt` read as a plain table).
//! * **ECSV 1.0** (`.ecsv`): astropy's format; YAML header with `datatype` (name, unit, datatype,
//!   description per column) and `meta`, comma-delimited body. `astropy.table.Table.read` gives
//!   back the columns with their dtypes, units, descriptions and the metadata.
//! * **FITS BINTABLE** (`.fits`, `.fit`, `.fts`): an empty primary HDU and one binary table
//!   extension (big-endian, 2880-byte blocks) with `TTYPEn`/`TFORMn`/`TUNITn`/`TCOMMn` and the
//!   metadata as header keywords (long strings with the `CONTINUE` convention, long or
//!   lower-case keys as `HIERARCH`). Rows are streamed; `NAXIS2` is patched at the end, so FITS
//!   needs a seekable file (not `-`).
//!
//! Numbers are written so they read back bit for bit: floats in the shortest representation
//! that round-trips (`zmij`, the algorithm behind `serde_json`), integers exactly. In CSV/ECSV a
//! float with an integral value in the fixed-notation range is written without `.0`
//! (`1`, `0.5`, `1e-7`), which keeps the cell tables byte-compatible with earlier versions for
//! values in [1e-5, 1e16).
//!
//! Rows can be encoded in parallel: [`TableWriter::encoder`] gives a [`RowEncoder`] (plain data,
//! `Send`) to fill in a worker; [`TableWriter::write_encoded`] appends its rows in order.
//!
//! ```
//! use vorocosm::io::table::{Column, Dtype, Metadata, TableWriter};
//! let dir = std::env::temp_dir().join(format!("vorocosm-doc-table-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let meta = Metadata::new().length_unit("Mpc/h").rng_seed(7);
//! let cols = [
//!     Column::new("id", Dtype::I64).description("seed id"),
//!     Column::new("volume", Dtype::F64).unit(meta.unit_volume()),
//! ];
//! let mut w = TableWriter::create(dir.join("t.ecsv"), None, &cols, &meta).unwrap();
//! w.row().unwrap().i64(0).f64(0.25).end_row();
//! w.row().unwrap().i64(1).f64(0.75).end_row();
//! assert_eq!(w.finish().unwrap(), 2);
//! let t = vorocosm::io::table::read_table(dir.join("t.ecsv"), &Default::default()).unwrap();
//! assert_eq!(t.f64_column("volume").unwrap(), [0.25, 0.75]);
//! assert_eq!(t.column("volume").unwrap().unit.as_deref(), Some("Mpc3 / h3"));
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

use super::output::{is_stdio, Output};
use crate::cells::Domain;
use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The data type of a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    /// 64-bit float (ECSV `float64`, FITS `D`).
    F64,
    /// 64-bit signed integer (ECSV `int64`, FITS `K`).
    I64,
    /// 32-bit unsigned integer (ECSV `uint32`, FITS `J` with `TZERO = 2147483648`).
    U32,
    /// Boolean (`True`/`False` in text, FITS `L`).
    Bool,
    /// A string of at most the given number of bytes (ECSV `string`, FITS `nA`; the width
    /// matters only for FITS, whose rows are fixed-width; longer values are an error).
    Str(u16),
}

impl Dtype {
    /// The ECSV datatype name.
    pub fn ecsv_name(self) -> &'static str {
        match self {
            Dtype::F64 => "float64",
            Dtype::I64 => "int64",
            Dtype::U32 => "uint32",
            Dtype::Bool => "bool",
            Dtype::Str(_) => "string",
        }
    }

    /// Bytes of one value in a FITS row.
    pub fn fits_width(self) -> usize {
        match self {
            Dtype::F64 | Dtype::I64 => 8,
            Dtype::U32 => 4,
            Dtype::Bool => 1,
            Dtype::Str(w) => usize::from(w.max(1)),
        }
    }

    /// The FITS `TFORMn` value.
    pub fn fits_tform(self) -> String {
        match self {
            Dtype::F64 => "D".into(),
            Dtype::I64 => "K".into(),
            Dtype::U32 => "J".into(),
            Dtype::Bool => "L".into(),
            Dtype::Str(w) => format!("{}A", w.max(1)),
        }
    }
}

/// A column of an output table.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Name (ASCII letters, digits and `_` are safe everywhere).
    pub name: String,
    /// Data type.
    pub dtype: Dtype,
    /// Unit (`None`: dimensionless or not applicable), e.g. `"Mpc/h"`, `"Mpc3 / h3"`, `"deg"`.
    pub unit: Option<String>,
    /// One-line description.
    pub description: Option<String>,
}

impl Column {
    /// A column without unit or description.
    pub fn new(name: impl Into<String>, dtype: Dtype) -> Column {
        Column {
            name: name.into(),
            dtype,
            unit: None,
            description: None,
        }
    }

    /// Sets the unit (`None` or an empty string: no unit).
    pub fn unit(mut self, unit: impl Into<Option<String>>) -> Column {
        self.unit = unit.into().filter(|u| !u.is_empty());
        self
    }

    /// Sets the description.
    pub fn description(mut self, d: impl Into<String>) -> Column {
        self.description = Some(d.into());
        self
    }
}

/// A free metadata value.
#[derive(Clone, Debug, PartialEq)]
pub enum MetaValue {
    /// Boolean.
    Bool(bool),
    /// Signed integer.
    Int(i64),
    /// Unsigned integer (e.g. RNG seeds above 2⁶³).
    UInt(u64),
    /// Float.
    Float(f64),
    /// String.
    Str(String),
    /// Three floats (a point or box corner).
    Vec3([f64; 3]),
}

impl From<bool> for MetaValue {
    fn from(v: bool) -> Self {
        MetaValue::Bool(v)
    }
}
impl From<i64> for MetaValue {
    fn from(v: i64) -> Self {
        MetaValue::Int(v)
    }
}
impl From<u64> for MetaValue {
    fn from(v: u64) -> Self {
        MetaValue::UInt(v)
    }
}
impl From<usize> for MetaValue {
    fn from(v: usize) -> Self {
        MetaValue::UInt(v as u64)
    }
}
impl From<f64> for MetaValue {
    fn from(v: f64) -> Self {
        MetaValue::Float(v)
    }
}
impl From<&str> for MetaValue {
    fn from(v: &str) -> Self {
        MetaValue::Str(v.into())
    }
}
impl From<String> for MetaValue {
    fn from(v: String) -> Self {
        MetaValue::Str(v)
    }
}
impl From<[f64; 3]> for MetaValue {
    fn from(v: [f64; 3]) -> Self {
        MetaValue::Vec3(v)
    }
}

impl MetaValue {
    /// The value as one line of text (for comment lines of formats without typed metadata:
    /// PLY, OBJ, legacy VTK): strings as they are (line breaks replaced by spaces), numbers in
    /// shortest round-trip form, points as `[x, y, z]`.
    pub fn to_text(&self) -> String {
        match self {
            MetaValue::Str(s) => s.replace(['\n', '\r'], " "),
            MetaValue::Float(x) => float_token(*x),
            MetaValue::Vec3(v) => format!(
                "[{}, {}, {}]",
                float_token(v[0]),
                float_token(v[1]),
                float_token(v[2])
            ),
            other => other.to_json().to_string(),
        }
    }

    /// The value as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        use serde_json::Value as J;
        let num = |x: f64| {
            serde_json::Number::from_f64(x)
                .map(J::Number)
                .unwrap_or(J::Null)
        };
        match self {
            MetaValue::Bool(b) => J::Bool(*b),
            MetaValue::Int(i) => J::from(*i),
            MetaValue::UInt(u) => J::from(*u),
            MetaValue::Float(x) => num(*x),
            MetaValue::Str(s) => J::String(s.clone()),
            MetaValue::Vec3(v) => J::Array(v.iter().map(|&x| num(x)).collect()),
        }
    }
}

/// The length unit used when none is declared.
pub const DEFAULT_LENGTH_UNIT: &str = "unit";

/// How a file was made: written into the ECSV `meta`, the FITS header, VTK field data and the
/// `meta` object of every JSON summary (same keys everywhere, in this order):
///
/// | key | meaning | FITS keyword |
/// |---|---|---|
/// | `version` | `vorocosm <crate version>` | `CREATOR` |
/// | `command` | the command line (shell-quoted where needed) | `CMDLINE` |
/// | `rng_seed` | the RNG seed, when one was used | `RNGSEED` |
/// | `domain_lo`, `domain_hi` | the analysis box corners | `DOMLO1..3`, `DOMHI1..3` |
/// | `periodic` | fully periodic box | `PERIODIC` |
/// | `amplify` | the amplify guard factor (sides), when used | `AMPLIFY` |
/// | `length_unit` | the user-declared unit of lengths (default `"unit"`) | `LENUNIT` |
/// | free keys | anything else, e.g. `id_column` | the key upper-cased (`HIERARCH` if > 8 characters) |
///
/// Absent values are JSON `null` and are omitted from ECSV and FITS. No time stamp is recorded:
/// the same command gives byte-identical files.
#[derive(Clone, Debug, PartialEq)]
pub struct Metadata {
    /// Producer and version, `vorocosm 0.1.0`.
    pub version: String,
    /// The command line, if known.
    pub command: Option<String>,
    /// RNG seed.
    pub rng_seed: Option<u64>,
    /// Analysis box and periodicity.
    pub domain: Option<Domain>,
    /// The amplify guard factor.
    pub amplify: Option<f64>,
    /// The unit of lengths (coordinates); areas and volumes are its square and cube.
    pub length_unit: String,
    /// Free key/values (keys: ASCII letters, digits, `_`).
    pub extra: Vec<(String, MetaValue)>,
}

impl Default for Metadata {
    fn default() -> Self {
        Metadata {
            version: format!("vorocosm {}", env!("CARGO_PKG_VERSION")),
            command: None,
            rng_seed: None,
            domain: None,
            amplify: None,
            length_unit: DEFAULT_LENGTH_UNIT.into(),
            extra: Vec::new(),
        }
    }
}

/// Quotes one command-line word for a POSIX shell when it needs it.
fn shell_quote(s: &str) -> String {
    let safe = !s.is_empty()
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_./=:,+%@".contains(&b));
    if safe {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

impl Metadata {
    /// Metadata with the crate version and this process's command line (`std::env::args_os`).
    pub fn new() -> Metadata {
        let args: Vec<String> = std::env::args_os()
            .map(|a| shell_quote(&a.to_string_lossy()))
            .collect();
        Metadata {
            command: (!args.is_empty()).then(|| args.join(" ")),
            ..Metadata::default()
        }
    }

    /// Sets the command line.
    pub fn command(mut self, c: impl Into<String>) -> Self {
        self.command = Some(c.into());
        self
    }
    /// Sets the RNG seed.
    pub fn rng_seed(mut self, s: u64) -> Self {
        self.rng_seed = Some(s);
        self
    }
    /// Sets the analysis domain (box and periodicity).
    pub fn domain(mut self, d: &Domain) -> Self {
        self.domain = Some(*d);
        self
    }
    /// Sets the amplify factor.
    pub fn amplify(mut self, f: Option<f64>) -> Self {
        self.amplify = f;
        self
    }
    /// Sets the length unit (an empty string means the default `"unit"`).
    pub fn length_unit(mut self, u: impl Into<String>) -> Self {
        let u = u.into();
        self.length_unit = if u.trim().is_empty() {
            DEFAULT_LENGTH_UNIT.into()
        } else {
            u.trim().to_string()
        };
        self
    }
    /// Adds (or replaces) a free key/value.
    pub fn with(mut self, key: impl Into<String>, v: impl Into<MetaValue>) -> Self {
        let key = key.into();
        let v = v.into();
        match self.extra.iter_mut().find(|(k, _)| *k == key) {
            Some(e) => e.1 = v,
            None => self.extra.push((key, v)),
        }
        self
    }

    /// Whether a length unit was declared (not the placeholder [`DEFAULT_LENGTH_UNIT`]).
    pub fn has_length_unit(&self) -> bool {
        self.length_unit != DEFAULT_LENGTH_UNIT
    }
    /// The unit of length columns: the declared length unit, or `""` (no column unit) for the
    /// placeholder `"unit"` — astropy then reads the columns as plain numbers instead of warning
    /// about an unknown unit; the metadata's `length_unit` still says `"unit"`.
    pub fn unit_length(&self) -> String {
        self.unit_power_or_none(1)
    }
    /// The unit of area columns: the length unit squared (`"Mpc2 / h2"` for `Mpc/h`; `""` when
    /// no unit was declared).
    pub fn unit_area(&self) -> String {
        self.unit_power_or_none(2)
    }
    /// The unit of volume columns: the length unit cubed (`""` when no unit was declared).
    pub fn unit_volume(&self) -> String {
        self.unit_power_or_none(3)
    }
    fn unit_power_or_none(&self, p: i32) -> String {
        match (self.has_length_unit(), p) {
            (false, _) => String::new(),
            (true, 1) => self.length_unit.clone(),
            (true, p) => unit_power(&self.length_unit, p),
        }
    }

    /// All entries in the documented order (absent ones omitted).
    pub fn entries(&self) -> Vec<(String, MetaValue)> {
        let mut v: Vec<(String, MetaValue)> = vec![("version".into(), self.version.clone().into())];
        if let Some(c) = &self.command {
            v.push(("command".into(), c.clone().into()));
        }
        if let Some(s) = self.rng_seed {
            v.push(("rng_seed".into(), MetaValue::UInt(s)));
        }
        if let Some(d) = &self.domain {
            v.push(("domain_lo".into(), MetaValue::Vec3(d.bounds.lo)));
            v.push(("domain_hi".into(), MetaValue::Vec3(d.bounds.hi)));
            v.push(("periodic".into(), MetaValue::Bool(d.periodic)));
        }
        if let Some(a) = self.amplify {
            v.push(("amplify".into(), MetaValue::Float(a)));
        }
        v.push(("length_unit".into(), self.length_unit.clone().into()));
        for (k, x) in &self.extra {
            v.push((k.clone(), x.clone()));
        }
        v
    }

    /// The `meta` object of a JSON summary: every documented key (absent ones as `null`), then
    /// the free keys.
    pub fn to_json(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        for k in [
            "version",
            "command",
            "rng_seed",
            "domain_lo",
            "domain_hi",
            "periodic",
            "amplify",
            "length_unit",
        ] {
            m.insert(k.into(), serde_json::Value::Null);
        }
        for (k, v) in self.entries() {
            m.insert(k, v.to_json());
        }
        serde_json::Value::Object(m)
    }
}

/// `unit` raised to `p` in astropy's generic unit syntax: `Mpc` → `Mpc3`, `Mpc/h` → `Mpc3 / h3`,
/// `km s-1` → `km3 / s3`; anything it cannot split into simple factors becomes `(unit)p`.
pub fn unit_power(unit: &str, p: i32) -> String {
    // Factors separated by spaces, '.', '*' or one '/': name[exponent].
    let parse = |s: &str| -> Option<Vec<(String, i32)>> {
        let s = s.trim();
        let (num, den) = match s.split_once('/') {
            Some((a, b)) => (a, Some(b)),
            None => (s, None),
        };
        let mut out = Vec::new();
        for (part, sign) in [(Some(num), 1), (den, -1)] {
            let Some(part) = part else { continue };
            let toks: Vec<&str> = part
                .split([' ', '.', '*'])
                .filter(|t| !t.is_empty())
                .collect();
            if toks.is_empty() || (part.contains('/')) {
                return None;
            }
            for t in toks {
                let t = t.replace("**", "").replace('^', "");
                let split = t
                    .find(|c: char| c == '-' || c == '+' || c.is_ascii_digit())
                    .unwrap_or(t.len());
                let (name, e) = t.split_at(split);
                if name.is_empty() || !name.chars().all(|c| c.is_alphabetic()) {
                    return None;
                }
                let e: i32 = if e.is_empty() { 1 } else { e.parse().ok()? };
                out.push((name.to_string(), sign * e));
            }
        }
        Some(out)
    };
    match parse(unit) {
        Some(f) => {
            let show = |fs: Vec<&(String, i32)>, neg: bool| -> String {
                fs.iter()
                    .map(|(n, e)| {
                        let e = if neg { -e * p } else { e * p };
                        if e == 1 {
                            n.clone()
                        } else {
                            format!("{n}{e}")
                        }
                    })
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            let pos: Vec<&(String, i32)> = f.iter().filter(|x| x.1 > 0).collect();
            let neg: Vec<&(String, i32)> = f.iter().filter(|x| x.1 < 0).collect();
            if pos.is_empty() {
                show(neg, false)
            } else if neg.is_empty() {
                show(pos, false)
            } else {
                format!("{} / {}", show(pos, false), show(neg, true))
            }
        }
        None => format!("({unit}){p}"),
    }
}

/// A table file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TableFormat {
    /// Comma-separated values with one header row.
    Csv,
    /// astropy's Enhanced CSV 1.0.
    Ecsv,
    /// FITS binary table.
    Fits,
}

impl TableFormat {
    /// The format named by a file's extension: `.csv` (also `.txt`, `.dat`, `.tsv` for reading),
    /// `.ecsv`, `.fits`/`.fit`/`.fts`; `-` (standard output) is CSV.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for another or no extension, listing the known ones.
    pub fn from_path(path: &Path) -> Result<TableFormat> {
        if is_stdio(path) {
            return Ok(TableFormat::Csv);
        }
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "csv" | "txt" | "dat" | "tsv" | "xyz" => Ok(TableFormat::Csv),
            "ecsv" => Ok(TableFormat::Ecsv),
            "fits" | "fit" | "fts" => Ok(TableFormat::Fits),
            _ => Err(Error::param(
                "format",
                format!(
                    "cannot tell the table format of {} from its extension '{}': use .csv, .ecsv or .fits, or give the format",
                    super::clip(&path.display().to_string()),
                    super::clip(&ext)
                ),
            )),
        }
    }

    /// Parses a format name (`csv`, `ecsv`, `fits`; case-insensitive), as a `--format` value.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] listing the names.
    pub fn from_name(s: &str) -> Result<TableFormat> {
        match s.trim().to_ascii_lowercase().as_str() {
            "csv" => Ok(TableFormat::Csv),
            "ecsv" => Ok(TableFormat::Ecsv),
            "fits" | "fit" => Ok(TableFormat::Fits),
            _ => Err(Error::param(
                "format",
                format!(
                    "unknown table format '{}' (csv, ecsv, fits)",
                    super::clip(s)
                ),
            )),
        }
    }

    /// The format of `path`: `explicit` if given, else from the extension.
    ///
    /// # Errors
    /// As [`TableFormat::from_path`].
    pub fn resolve(path: &Path, explicit: Option<TableFormat>) -> Result<TableFormat> {
        match explicit {
            Some(f) => Ok(f),
            None => TableFormat::from_path(path),
        }
    }

    /// The usual file extension.
    pub fn extension(self) -> &'static str {
        match self {
            TableFormat::Csv => "csv",
            TableFormat::Ecsv => "ecsv",
            TableFormat::Fits => "fits",
        }
    }

    /// Whether the format can be streamed to standard output (FITS patches its header).
    pub fn streams(self) -> bool {
        self != TableFormat::Fits
    }
}

impl std::str::FromStr for TableFormat {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        TableFormat::from_name(s)
    }
}

// ---------------------------------------------------------------------------------------------
// Number formatting

/// Appends the shortest round-trip decimal form of `x` (CSV/ECSV style: an integral value in the
/// fixed range without `.0`; `NaN`, `inf`, `-inf`).
pub fn push_f64(buf: &mut Vec<u8>, x: f64) {
    let mut b = zmij::Buffer::new();
    let s = b.format(x).as_bytes();
    let s = s.strip_suffix(b".0").unwrap_or(s);
    buf.extend_from_slice(s);
}

/// The shortest round-trip form of `x` that YAML 1.1 and FITS read as a float (always a `.`
/// before any exponent, exponent with a sign): `1.0`, `1.0e-7`, `2.5e+20`.
pub fn float_token(x: f64) -> String {
    let mut b = zmij::Buffer::new();
    let s = b.format(x);
    if !x.is_finite() {
        return s.to_string();
    }
    match s.find('e') {
        Some(i) => {
            let (m, e) = (&s[..i], &s[i + 1..]);
            let dot = if m.contains('.') { "" } else { ".0" };
            let sign = if e.starts_with(['-', '+']) { "" } else { "+" };
            format!("{m}{dot}e{sign}{e}")
        }
        None => s.to_string(),
    }
}

/// Writes [`push_f64`]'s bytes of `x` into `row` at `at`; returns the end. `row` must have 24
/// bytes from `at` (the longest shortest round-trip form).
#[inline(always)]
pub(crate) fn put_f64(row: &mut [u8], at: usize, x: f64) -> usize {
    let mut b = zmij::Buffer::new();
    let s = b.format(x).as_bytes();
    let s = s.strip_suffix(b".0").unwrap_or(s);
    let end = at + s.len();
    row[at..end].copy_from_slice(s);
    end
}

/// Writes [`push_i64`]'s bytes of `x` into `row` at `at`; returns the end. `row` must have 20
/// bytes from `at`.
#[inline(always)]
pub(crate) fn put_i64(row: &mut [u8], at: usize, x: i64) -> usize {
    let mut b = itoa::Buffer::new();
    let s = b.format(x).as_bytes();
    let end = at + s.len();
    row[at..end].copy_from_slice(s);
    end
}

pub(crate) fn push_i64(buf: &mut Vec<u8>, x: i64) {
    let mut b = itoa::Buffer::new();
    buf.extend_from_slice(b.format(x).as_bytes());
}

/// Appends a CSV field, quoted when it contains the delimiter, a quote, a line break or
/// surrounding blanks, or is empty.
fn push_text_field(buf: &mut Vec<u8>, s: &str, delim: u8) {
    let needs = s.is_empty()
        || s.bytes()
            .any(|b| b == delim || b == b'"' || b == b'\n' || b == b'\r' || b == b'#')
        || s.starts_with([' ', '\t'])
        || s.ends_with([' ', '\t']);
    if needs {
        buf.push(b'"');
        for &b in s.as_bytes() {
            if b == b'"' {
                buf.push(b'"');
            }
            buf.push(b);
        }
        buf.push(b'"');
    } else {
        buf.extend_from_slice(s.as_bytes());
    }
}

// ---------------------------------------------------------------------------------------------
// Row encoding

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Text(u8),
    Binary,
}

/// Encodes rows of one table into bytes, in the writer's format. Obtained from
/// [`TableWriter::encoder`]; fill it (e.g. in a parallel worker), then hand it to
/// [`TableWriter::write_encoded`]. Values must be pushed in column order with the columns'
/// dtypes; a mismatch (a bug in the caller) is reported by `write_encoded` as
/// [`Error::Internal`], a value the format cannot hold (a too long FITS string) as
/// [`Error::InvalidParameter`].
///
/// A clone keeps the capacity of the original's buffer (an encoder cloned per cell from an
/// empty prototype then needs no reallocation while its row is encoded).
#[derive(Debug)]
pub struct RowEncoder {
    enc: Encoding,
    dtypes: Arc<[Dtype]>,
    names: Arc<[String]>,
    buf: Vec<u8>,
    col: usize,
    rows: u64,
    err: Option<EncodeError>,
}

/// A bad value met while encoding (reported by `write_encoded`).
#[derive(Clone, Debug)]
enum EncodeError {
    Internal(String),
    Param(String),
}

impl EncodeError {
    fn into_error(self) -> Error {
        match self {
            EncodeError::Internal(m) => Error::Internal(m),
            EncodeError::Param(m) => Error::param("table", m),
        }
    }
}

impl RowEncoder {
    #[inline]
    fn begin(&mut self, want: Dtype) {
        match self.dtypes.get(self.col) {
            Some(&d) if d == want || matches!((d, want), (Dtype::Str(_), Dtype::Str(_))) => {}
            other => {
                if self.err.is_none() {
                    self.err = Some(EncodeError::Internal(format!(
                        "table row {}: value {} of type {want:?} where the column is {other:?}",
                        self.rows, self.col
                    )));
                }
            }
        }
        if let Encoding::Text(d) = self.enc {
            if self.col > 0 {
                self.buf.push(d);
            }
        }
        self.col += 1;
    }

    /// Appends a float.
    #[inline]
    pub fn f64(&mut self, x: f64) -> &mut Self {
        self.begin(Dtype::F64);
        match self.enc {
            Encoding::Text(_) => push_f64(&mut self.buf, x),
            Encoding::Binary => self.buf.extend_from_slice(&x.to_be_bytes()),
        }
        self
    }

    /// Appends a signed integer.
    #[inline]
    pub fn i64(&mut self, x: i64) -> &mut Self {
        self.begin(Dtype::I64);
        match self.enc {
            Encoding::Text(_) => push_i64(&mut self.buf, x),
            Encoding::Binary => self.buf.extend_from_slice(&x.to_be_bytes()),
        }
        self
    }

    /// Appends an unsigned 32-bit integer.
    #[inline]
    pub fn u32(&mut self, x: u32) -> &mut Self {
        self.begin(Dtype::U32);
        match self.enc {
            Encoding::Text(_) => push_i64(&mut self.buf, i64::from(x)),
            // FITS unsigned convention: stored = value − 2³¹ (TZERO = 2147483648).
            Encoding::Binary => self
                .buf
                .extend_from_slice(&((x ^ 0x8000_0000) as i32).to_be_bytes()),
        }
        self
    }

    /// Appends a boolean.
    #[inline]
    pub fn bool(&mut self, x: bool) -> &mut Self {
        self.begin(Dtype::Bool);
        match self.enc {
            Encoding::Text(_) => self
                .buf
                .extend_from_slice(if x { b"True" } else { b"False" }),
            Encoding::Binary => self.buf.push(if x { b'T' } else { b'F' }),
        }
        self
    }

    /// Appends a string.
    pub fn str(&mut self, s: &str) -> &mut Self {
        let col = self.col;
        self.begin(Dtype::Str(0));
        match self.enc {
            Encoding::Text(d) => push_text_field(&mut self.buf, s, d),
            Encoding::Binary => {
                let w = match self.dtypes.get(col) {
                    Some(Dtype::Str(w)) => usize::from((*w).max(1)),
                    _ => 1,
                };
                if (s.len() > w || !s.bytes().all(|b| (0x20..0x7f).contains(&b)))
                    && self.err.is_none()
                {
                    self.err = Some(EncodeError::Param(
                        format!(
                            "column '{}': the string '{}' does not fit a FITS field of {w} ASCII characters",
                            self.names.get(col).map(String::as_str).unwrap_or("?"),
                            super::clip(s)
                        ),
                    ));
                }
                let b = s.as_bytes();
                let n = b.len().min(w);
                self.buf.extend_from_slice(&b[..n]);
                self.buf.extend(std::iter::repeat_n(b' ', w - n));
            }
        }
        self
    }

    /// Ends the row.
    #[inline]
    pub fn end_row(&mut self) {
        if self.col != self.dtypes.len() && self.err.is_none() {
            self.err = Some(EncodeError::Internal(format!(
                "table row {}: {} values for {} columns",
                self.rows,
                self.col,
                self.dtypes.len()
            )));
        }
        if let Encoding::Text(_) = self.enc {
            self.buf.push(b'\n');
        }
        self.col = 0;
        self.rows += 1;
    }

    /// Rows encoded and not yet written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Bytes encoded and not yet written.
    pub fn len(&self) -> usize {
        self.buf.len()
    }

    /// Whether no row is pending.
    pub fn is_empty(&self) -> bool {
        self.rows == 0 && self.col == 0
    }

    fn clear(&mut self) {
        self.buf.clear();
        self.rows = 0;
        self.col = 0;
    }
}

// ---------------------------------------------------------------------------------------------
// Writer

/// Pending rows are written once they exceed this many bytes.
const FLUSH_BYTES: usize = 1 << 16;

/// A streaming table writer (see the module docs).
#[derive(Debug)]
pub struct TableWriter {
    out: Output,
    format: TableFormat,
    enc: RowEncoder,
    rows: u64,
    /// FITS: byte offset of the NAXIS2 card's value and the row width.
    fits: Option<super::fits::FitsStream>,
    /// [`TableWriter::complete`] has run: nothing more may be written.
    completed: bool,
}

impl TableWriter {
    /// Creates `path` (atomically; `-` = standard output) and writes the header.
    ///
    /// # Errors
    /// [`Error::Io`] naming the path; [`Error::InvalidParameter`] for an unknown extension, FITS
    /// to standard output, or a column set the format cannot hold (no columns, a name FITS cannot
    /// store).
    pub fn create(
        path: impl AsRef<Path>,
        format: Option<TableFormat>,
        columns: &[Column],
        meta: &Metadata,
    ) -> Result<TableWriter> {
        let path = path.as_ref();
        let format = TableFormat::resolve(path, format)?;
        if !format.streams() && is_stdio(path) {
            return Err(Error::param(
                "out",
                "FITS cannot be written to standard output ('-'): give a file name",
            ));
        }
        Self::validate(columns)?;
        let out = Output::create(path)?;
        Self::start(out, format, columns, meta)
    }

    fn validate(columns: &[Column]) -> Result<()> {
        if columns.is_empty() {
            return Err(Error::param("table", "a table needs at least one column"));
        }
        for (i, c) in columns.iter().enumerate() {
            if c.name.is_empty() {
                return Err(Error::param(
                    "table",
                    format!("column {} has no name", i + 1),
                ));
            }
            if columns[..i].iter().any(|d| d.name == c.name) {
                return Err(Error::param(
                    "table",
                    format!("column name '{}' appears twice", super::clip(&c.name)),
                ));
            }
        }
        Ok(())
    }

    /// Writes a table to an already opened [`Output`] (for formats that stream).
    ///
    /// # Errors
    /// As [`TableWriter::create`].
    pub fn start(
        mut out: Output,
        format: TableFormat,
        columns: &[Column],
        meta: &Metadata,
    ) -> Result<TableWriter> {
        Self::validate(columns)?;
        let mut fits = None;
        let r: std::io::Result<()> = match format {
            TableFormat::Csv => write_csv_header(&mut out, columns),
            TableFormat::Ecsv => super::ecsv::write_header(&mut out, columns, meta),
            TableFormat::Fits => match &mut out {
                Output::File(f) => {
                    super::fits::write_table_header(f, columns, meta).map(|s| fits = Some(s))
                }
                Output::Stdout(_) => {
                    return Err(Error::param(
                        "out",
                        "FITS cannot be written to standard output ('-'): give a file name",
                    ))
                }
            },
        };
        match r {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => {
                return Err(Error::param("table", e.to_string()))
            }
            Err(e) => return Err(out.io_error(e)),
        }
        let enc = RowEncoder {
            enc: match format {
                TableFormat::Fits => Encoding::Binary,
                _ => Encoding::Text(b','),
            },
            dtypes: columns.iter().map(|c| c.dtype).collect(),
            names: columns.iter().map(|c| c.name.clone()).collect(),
            buf: Vec::with_capacity(FLUSH_BYTES + 4096),
            col: 0,
            rows: 0,
            err: None,
        };
        Ok(TableWriter {
            out,
            format,
            enc,
            rows: 0,
            fits,
            completed: false,
        })
    }

    /// The format being written.
    pub fn format(&self) -> TableFormat {
        self.format
    }

    /// The output path (`-` for standard output).
    pub fn path(&self) -> &Path {
        self.out.path()
    }

    /// Rows written so far (including pending ones).
    pub fn rows(&self) -> u64 {
        self.rows + self.enc.rows
    }

    /// An empty encoder for this table's format and columns.
    pub fn encoder(&self) -> RowEncoder {
        self.enc.clone_empty()
    }

    /// The writer's own encoder, for the next row (pending rows are written first when they
    /// exceed 64 kB).
    ///
    /// # Errors
    /// [`Error::Io`] naming the file when writing pending rows fails; the error of a bad row.
    pub fn row(&mut self) -> Result<&mut RowEncoder> {
        if self.enc.buf.len() >= FLUSH_BYTES {
            self.flush_pending()?;
        }
        Ok(&mut self.enc)
    }

    fn flush_pending(&mut self) -> Result<()> {
        if self.completed && !self.enc.buf.is_empty() {
            return Err(Error::Internal("table: rows after complete()".into()));
        }
        if let Some(e) = self.enc.err.take() {
            return Err(e.into_error());
        }
        if self.enc.col != 0 {
            return Err(Error::Internal("table: a row was not ended".into()));
        }
        self.out
            .write_all(&self.enc.buf)
            .map_err(|e| self.out.io_error(e))?;
        self.rows += self.enc.rows;
        self.enc.clear();
        Ok(())
    }

    /// Appends the rows of `enc` (from [`TableWriter::encoder`]) and empties it.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file; the error of a bad row in `enc`.
    pub fn write_encoded(&mut self, enc: &mut RowEncoder) -> Result<()> {
        if self.completed {
            return Err(Error::Internal("table: rows after complete()".into()));
        }
        if let Some(e) = enc.err.take() {
            return Err(e.into_error());
        }
        if enc.col != 0 {
            return Err(Error::Internal("table: a row was not ended".into()));
        }
        if !Arc::ptr_eq(&enc.dtypes, &self.enc.dtypes) {
            return Err(Error::Internal(
                "table: encoder of another table writer".into(),
            ));
        }
        self.flush_pending()?;
        self.out
            .write_all(&enc.buf)
            .map_err(|e| self.out.io_error(e))?;
        self.rows += enc.rows;
        enc.clear();
        Ok(())
    }

    /// Writes pending rows, finishes the format (FITS: padding and the row count) and commits
    /// the file. Returns the number of rows.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file; the file is then removed.
    pub fn finish(mut self) -> Result<u64> {
        self.complete()?;
        let rows = self.rows;
        self.out.commit()?;
        Ok(rows)
    }

    /// Writes pending rows, finishes the format (FITS: padding and the row count) and flushes
    /// the file, without committing it: for runs writing several tables, which complete all
    /// of them (so that a failing one — a full disk — is found) before committing any with
    /// [`TableWriter::finish`]. Rows written after this are an [`Error::Internal`].
    ///
    /// # Errors
    /// [`Error::Io`] naming the file.
    pub fn complete(&mut self) -> Result<()> {
        if self.completed {
            return Ok(());
        }
        self.flush_pending()?;
        if let (Some(s), Output::File(f)) = (&self.fits, &mut self.out) {
            s.finish(f, self.rows).map_err(|e| f.io_error(e))?;
        }
        self.out.flush().map_err(|e| self.out.io_error(e))?;
        self.completed = true;
        Ok(())
    }
}

impl Clone for RowEncoder {
    fn clone(&self) -> RowEncoder {
        let mut buf = Vec::with_capacity(self.buf.capacity());
        buf.extend_from_slice(&self.buf);
        RowEncoder {
            enc: self.enc,
            dtypes: self.dtypes.clone(),
            names: self.names.clone(),
            buf,
            col: self.col,
            rows: self.rows,
            err: self.err.clone(),
        }
    }
}

impl RowEncoder {
    /// A CSV encoder not attached to a writer.
    pub(crate) fn standalone_csv(columns: &[Column]) -> RowEncoder {
        RowEncoder {
            enc: Encoding::Text(b','),
            dtypes: columns.iter().map(|c| c.dtype).collect(),
            names: columns.iter().map(|c| c.name.clone()).collect(),
            buf: Vec::new(),
            col: 0,
            rows: 0,
            err: None,
        }
    }

    /// A text encoder with delimiter `delim` not attached to a writer (tests).
    #[cfg(test)]
    pub(crate) fn standalone_text(columns: &[Column], delim: u8) -> RowEncoder {
        RowEncoder {
            enc: Encoding::Text(delim),
            ..RowEncoder::standalone_csv(columns)
        }
    }

    /// The encoded bytes not yet written.
    pub(crate) fn bytes(&self) -> &[u8] {
        &self.buf
    }

    /// Whole text rows appended by `f` straight into the buffer, for a text encoder at the
    /// start of a row whose columns have the dtypes `want`: `f` gets the delimiter and the
    /// buffer and must append `rows` complete rows, each value as the per-value methods write
    /// it ([`push_f64`], [`push_i64`]; `u32` as `i64`), values separated by the delimiter, each
    /// row ending in `\n`. Returns `false`, and calls nothing, for any other encoder (binary,
    /// other columns, a row begun).
    #[inline]
    pub(crate) fn text_rows(
        &mut self,
        want: &[Dtype],
        rows: u64,
        f: impl FnOnce(u8, &mut Vec<u8>),
    ) -> bool {
        match self.enc {
            Encoding::Text(d) if self.col == 0 && *self.dtypes == *want => {
                f(d, &mut self.buf);
                self.rows += rows;
                true
            }
            _ => false,
        }
    }

    fn clone_empty(&self) -> RowEncoder {
        RowEncoder {
            enc: self.enc,
            dtypes: self.dtypes.clone(),
            names: self.names.clone(),
            // Room for one text row of numbers (a shortest round-trip float is at most 24
            // bytes): an encoder per cell then grows rarely.
            buf: Vec::with_capacity(25 * self.dtypes.len()),
            col: 0,
            rows: 0,
            err: None,
        }
    }
}

fn write_csv_header(w: &mut impl Write, columns: &[Column]) -> std::io::Result<()> {
    let mut line = Vec::new();
    for (i, c) in columns.iter().enumerate() {
        if i > 0 {
            line.push(b',');
        }
        push_text_field(&mut line, &c.name, b',');
    }
    line.push(b'\n');
    w.write_all(&line)
}

// ---------------------------------------------------------------------------------------------
// Reading

/// The values of a column read from a file.
#[derive(Clone, Debug, PartialEq)]
pub enum ColumnData {
    /// Floats (missing values are NaN).
    F64(Vec<f64>),
    /// Integers (exact, also beyond 2⁵³).
    I64(Vec<i64>),
    /// Booleans.
    Bool(Vec<bool>),
    /// Strings.
    Str(Vec<String>),
}

impl ColumnData {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            ColumnData::F64(v) => v.len(),
            ColumnData::I64(v) => v.len(),
            ColumnData::Bool(v) => v.len(),
            ColumnData::Str(v) => v.len(),
        }
    }
    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// A short type name for messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            ColumnData::F64(_) => "float",
            ColumnData::I64(_) => "integer",
            ColumnData::Bool(_) => "boolean",
            ColumnData::Str(_) => "string",
        }
    }
}

/// A column of a [`Table`].
#[derive(Clone, Debug, PartialEq)]
pub struct TableColumn {
    /// Name as in the file (for headerless text files: `col1`, `col2`, …).
    pub name: String,
    /// Unit when the file states one (ECSV `unit`, FITS `TUNITn`).
    pub unit: Option<String>,
    /// Description when the file states one.
    pub description: Option<String>,
    /// Elements per row (FITS vector columns; 1 otherwise). `data` holds `nrows × repeat`
    /// values, row-major.
    pub repeat: usize,
    /// The values.
    pub data: ColumnData,
}

/// A table read from a file: named, typed columns of equal length.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// The file it came from (`-` for standard input).
    pub path: PathBuf,
    /// Its format.
    pub format: TableFormat,
    /// Columns in file order.
    pub columns: Vec<TableColumn>,
    /// Number of rows.
    pub nrows: usize,
    /// File-level metadata (ECSV `meta` entries, FITS header keywords) as key and text.
    pub meta: Vec<(String, String)>,
    /// For CSV: the delimiter used (for messages).
    pub delimiter: Option<super::csv::Delimiter>,
}

impl Table {
    /// The column called `name`: an exact match first, else the unique case-insensitive one.
    ///
    /// # Errors
    /// [`Error::MissingColumn`] listing the columns present (with a hint when the header looks
    /// split by another delimiter); [`Error::Format`] if the name is ambiguous.
    pub fn column(&self, name: &str) -> Result<&TableColumn> {
        let name = name.trim();
        if let Some(c) = self.columns.iter().find(|c| c.name == name) {
            return Ok(c);
        }
        let m: Vec<&TableColumn> = self
            .columns
            .iter()
            .filter(|c| c.name.eq_ignore_ascii_case(name))
            .collect();
        match m.len() {
            1 => Ok(m[0]),
            0 => Err(self.missing(name)),
            _ => Err(Error::Format {
                path: self.path.clone(),
                line: 0,
                msg: format!(
                    "column name '{}' is ambiguous: {}",
                    super::clip(name),
                    m.iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }),
        }
    }

    /// Whether a column called `name` exists (as [`Table::column`] finds it).
    pub fn has_column(&self, name: &str) -> bool {
        self.column(name).is_ok()
    }

    fn missing(&self, name: &str) -> Error {
        let mut found = self
            .columns
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", ");
        if let (Some(d), [only]) = (self.delimiter, self.columns.as_slice()) {
            for other in super::csv::Delimiter::ALL {
                if other != d && other.occurs_in(&only.name) {
                    found.push_str(&format!(
                        "; with the delimiter {} the header is one field — the file seems {}-separated",
                        d.name(),
                        other.name()
                    ));
                    break;
                }
            }
        }
        Error::MissingColumn {
            path: self.path.clone(),
            name: super::clip(name),
            found: super::clip(&found),
        }
    }

    fn scalar(&self, name: &str) -> Result<&TableColumn> {
        let c = self.column(name)?;
        if c.repeat != 1 {
            return Err(self.fmt_err(format!(
                "column '{}' has {} elements per row; expected a scalar",
                c.name, c.repeat
            )));
        }
        Ok(c)
    }

    fn fmt_err(&self, msg: String) -> Error {
        Error::Format {
            path: self.path.clone(),
            line: 0,
            msg,
        }
    }

    /// A numeric column as floats (integers converted, booleans as 0/1).
    ///
    /// # Errors
    /// [`Error::MissingColumn`]; [`Error::Format`] for a string or vector column.
    pub fn f64_column(&self, name: &str) -> Result<Vec<f64>> {
        let c = self.scalar(name)?;
        Ok(match &c.data {
            ColumnData::F64(v) => v.clone(),
            ColumnData::I64(v) => v.iter().map(|&x| x as f64).collect(),
            ColumnData::Bool(v) => v.iter().map(|&b| f64::from(u8::from(b))).collect(),
            ColumnData::Str(_) => {
                return Err(self.fmt_err(format!("column '{}' holds text, not numbers", c.name)))
            }
        })
    }

    /// An integer column (floats accepted when every value is an integer within ±2⁵³).
    ///
    /// # Errors
    /// [`Error::MissingColumn`]; [`Error::Format`] naming the first value that is not an
    /// integer.
    pub fn i64_column(&self, name: &str) -> Result<Vec<i64>> {
        let c = self.scalar(name)?;
        match &c.data {
            ColumnData::I64(v) => Ok(v.clone()),
            ColumnData::F64(v) => v
                .iter()
                .enumerate()
                .map(|(i, &x)| {
                    if x.fract() == 0.0 && x.abs() <= 9_007_199_254_740_992.0 {
                        Ok(x as i64)
                    } else {
                        Err(self.fmt_err(format!(
                            "column '{}', row {}: {x} is not an integer",
                            c.name,
                            i + 1
                        )))
                    }
                })
                .collect(),
            _ => Err(self.fmt_err(format!(
                "column '{}' holds {} values, not integers",
                c.name,
                c.data.type_name()
            ))),
        }
    }

    /// A string column (numbers are given as written by [`push_f64`]).
    ///
    /// # Errors
    /// [`Error::MissingColumn`].
    pub fn str_column(&self, name: &str) -> Result<Vec<String>> {
        let c = self.scalar(name)?;
        Ok(match &c.data {
            ColumnData::Str(v) => v.clone(),
            ColumnData::I64(v) => v.iter().map(|x| x.to_string()).collect(),
            ColumnData::F64(v) => v
                .iter()
                .map(|&x| {
                    let mut b = Vec::new();
                    push_f64(&mut b, x);
                    String::from_utf8_lossy(&b).into_owned()
                })
                .collect(),
            ColumnData::Bool(v) => v
                .iter()
                .map(|b| if *b { "True" } else { "False" }.into())
                .collect(),
        })
    }

    /// The names of the columns.
    pub fn names(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.name.as_str()).collect()
    }
}

/// Options of [`read_table`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReadOptions {
    /// The format (default: from the extension; unknown extensions are read as CSV text).
    pub format: Option<TableFormat>,
    /// CSV delimiter (default: detected from the first data line: comma, tab, semicolon, else
    /// runs of blanks).
    pub delimiter: Option<super::csv::Delimiter>,
    /// Whether a CSV file has a header row (default: yes unless its first line is all numbers).
    pub header: Option<bool>,
    /// Load only these columns (names as in [`Table::column`]); default all. Saves memory on
    /// wide catalogues.
    pub select: Option<Vec<String>>,
}

/// Reads a table from a CSV (or other delimited text), ECSV or FITS BINTABLE file (`-`: CSV or
/// ECSV on standard input).
///
/// # Errors
/// [`Error::Io`]; [`Error::Format`] with the file, line and a bounded excerpt;
/// [`Error::MissingColumn`] for a selected column that is absent.
pub fn read_table(path: impl AsRef<Path>, opts: &ReadOptions) -> Result<Table> {
    let path = path.as_ref();
    let format = match opts.format {
        Some(f) => f,
        None => TableFormat::from_path(path).unwrap_or(TableFormat::Csv),
    };
    match format {
        TableFormat::Fits => super::fits::read_table(path, opts),
        TableFormat::Csv | TableFormat::Ecsv => super::csv::read_text_table(path, format, opts),
    }
}

/// Reads the numeric column `column` of a table file (CSV, ECSV or FITS; see [`read_table`]),
/// skipping missing values (empty cells, NaN).
///
/// # Errors
/// As [`read_table`]; [`Error::InvalidParameter`] if the column holds no value; [`Error::Format`]
/// for an infinite value.
pub fn read_csv_column(path: &Path, column: &str) -> Result<Vec<f64>> {
    let t = read_table(
        path,
        &ReadOptions {
            select: Some(vec![column.to_string()]),
            ..ReadOptions::default()
        },
    )?;
    let v = t.f64_column(column)?;
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| x.is_infinite()) {
        return Err(Error::Format {
            path: path.to_path_buf(),
            line: 0,
            msg: format!(
                "column '{column}', row {}: {x} is not a finite number",
                i + 1
            ),
        });
    }
    let out: Vec<f64> = v.into_iter().filter(|x| !x.is_nan()).collect();
    if out.is_empty() {
        return Err(Error::param(
            "column",
            format!("column '{column}' of {} holds no values", path.display()),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(x: f64) -> String {
        let mut b = Vec::new();
        push_f64(&mut b, x);
        String::from_utf8(b).unwrap()
    }

    #[test]
    fn floats_round_trip_and_match_display_in_the_fixed_range() {
        for x in [
            0.5,
            1.0,
            -2.0,
            0.1,
            1.0 / 3.0,
            123456.789,
            1e-5,
            9.99e15,
            0.0,
        ] {
            assert_eq!(f(x), format!("{x}"), "{x}");
        }
        for x in [1e-7, 1e-300, 5e-324, 1.7976931348623157e308, 1e16, -0.0] {
            assert_eq!(f(x).parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x}");
            assert!(f(x).len() <= 24, "{}", f(x));
        }
        assert_eq!(f(f64::NAN), "NaN");
        assert_eq!(f(f64::INFINITY), "inf");
        assert_eq!(float_token(1.0), "1.0");
        assert_eq!(float_token(1e-7), "1.0e-7");
        assert_eq!(float_token(2.5e20), "2.5e+20");
    }

    #[test]
    fn units_raised_to_powers() {
        assert_eq!(unit_power("Mpc", 3), "Mpc3");
        assert_eq!(unit_power("Mpc/h", 3), "Mpc3 / h3");
        assert_eq!(unit_power("unit", 2), "unit2");
        assert_eq!(unit_power("km s-1", 2), "km2 / s2");
        assert_eq!(unit_power("m2", 3), "m6");
        assert_eq!(unit_power("Mpc h-1", 3), "Mpc3 / h3");
        assert_eq!(unit_power("10 kpc", 2), "(10 kpc)2");
    }

    #[test]
    fn text_fields_quoted_only_when_needed() {
        let mut b = Vec::new();
        push_text_field(&mut b, "plain", b',');
        push_text_field(&mut b, "a,b", b',');
        push_text_field(&mut b, "say \"hi\"", b',');
        push_text_field(&mut b, "", b',');
        assert_eq!(
            String::from_utf8(b).unwrap(),
            "plain\"a,b\"\"say \"\"hi\"\"\"\"\""
        );
    }

    #[test]
    fn metadata_json_has_every_key() {
        let m = Metadata::default()
            .rng_seed(u64::MAX)
            .with("id_column", "gal");
        let j = m.to_json();
        assert_eq!(j["rng_seed"], serde_json::json!(u64::MAX));
        assert!(j["domain_lo"].is_null() && j["amplify"].is_null());
        assert_eq!(j["length_unit"], "unit");
        assert_eq!(j["id_column"], "gal");
        assert!(j["version"].as_str().unwrap().starts_with("vorocosm "));
    }
}
