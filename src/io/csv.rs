//! Delimited text tables: the reader behind [`super::table::read_table`] for CSV, TSV,
//! whitespace-separated files (voro++'s `id x y z`), headerless files and ECSV; and the
//! row writers of the original cell/face CSV tables (kept for callers not yet on
//! [`super::table::TableWriter`]).
//!
//! # What the reader accepts
//! * A UTF-8 BOM; `\n`, `\r\n` or old-Mac `\r` line ends; blank lines; `#` comment lines.
//! * Delimiters: comma, tab, semicolon (detected from the first data line in that order), or
//!   runs of blanks (spaces/tabs) when the line has none of them; or given explicitly.
//! * Quoted fields (`"x","y","z"` as R and spreadsheets write them; `""` inside quotes), also in
//!   whitespace-separated files (R's `write.table`).
//! * A header row, or none: a first line made of numbers only is data, and columns are named
//!   `col1`, `col2`, …; a `#` comment line just above it with as many names as there are fields
//!   (`numpy.savetxt(header=…)`) is taken as the header.
//! * ECSV: a file starting with `# %ECSV` is read with its declared names, types and units,
//!   whatever its extension.
//!
//! Column types are inferred for plain CSV: integers (exact i64), floats (empty cells are NaN),
//! or text. Errors name the file and line and quote at most [`super::MAX_EXCERPT`] characters
//! of input; a binary file (NUL bytes, a FITS/gzip/zip/HDF5/Parquet signature, or bytes that are
//! not UTF-8) is reported as such.

use super::ecsv;
use super::table::{ColumnData, ReadOptions, Table, TableColumn, TableFormat};
use super::{clip, clip_bytes};
use crate::cells::Cell;
use crate::error::{Error, Result};
use crate::seeds::SeedSet;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};

/// A field delimiter of a text table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Delimiter {
    /// `,`
    Comma,
    /// `\t`
    Tab,
    /// `;`
    Semicolon,
    /// One `' '` between fields (ECSV's space-delimited body).
    Space,
    /// Runs of spaces and tabs (voro++, Fortran and `numpy.savetxt` output).
    Whitespace,
}

impl Delimiter {
    /// The delimiters, in detection order.
    pub const ALL: [Delimiter; 4] = [
        Delimiter::Comma,
        Delimiter::Tab,
        Delimiter::Semicolon,
        Delimiter::Whitespace,
    ];

    /// The name used in messages.
    pub fn name(self) -> &'static str {
        match self {
            Delimiter::Comma => "comma",
            Delimiter::Tab => "tab",
            Delimiter::Semicolon => "semicolon",
            Delimiter::Space => "space",
            Delimiter::Whitespace => "whitespace",
        }
    }

    fn byte(self) -> Option<u8> {
        match self {
            Delimiter::Comma => Some(b','),
            Delimiter::Tab => Some(b'\t'),
            Delimiter::Semicolon => Some(b';'),
            Delimiter::Space => Some(b' '),
            Delimiter::Whitespace => None,
        }
    }

    /// Whether a field of text contains this delimiter (whitespace: any blank between
    /// non-blank characters).
    pub fn occurs_in(self, s: &str) -> bool {
        match self.byte() {
            Some(b) => s.as_bytes().contains(&b),
            None => s.trim().contains([' ', '\t']),
        }
    }

    /// Parses a delimiter name: `comma` or `,`, `tab` or `\t`, `semicolon` or `;`, `space`,
    /// `whitespace`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] listing the names.
    pub fn from_name(s: &str) -> Result<Delimiter> {
        Ok(match s {
            "," | "comma" => Delimiter::Comma,
            "\t" | "\\t" | "tab" => Delimiter::Tab,
            ";" | "semicolon" => Delimiter::Semicolon,
            " " | "space" => Delimiter::Space,
            "whitespace" | "blank" | "blanks" => Delimiter::Whitespace,
            _ => {
                return Err(Error::param(
                    "delimiter",
                    format!(
                        "unknown delimiter '{}' (comma, tab, semicolon, space, whitespace)",
                        clip(s)
                    ),
                ))
            }
        })
    }

    fn detect(line: &[u8]) -> Delimiter {
        // Outside quotes only: a quoted header "a,b" "c" is whitespace-separated.
        let mut inq = false;
        let mut seen = [false; 3];
        for &b in line {
            match b {
                b'"' => inq = !inq,
                b',' if !inq => seen[0] = true,
                b'\t' if !inq => seen[1] = true,
                b';' if !inq => seen[2] = true,
                _ => {}
            }
        }
        if seen[0] {
            Delimiter::Comma
        } else if seen[1] {
            // A tab-separated line has no other blanks between fields; "1 2\t3" is whitespace.
            let t = String::from_utf8_lossy(line);
            if t.trim()
                .split('\t')
                .all(|f| !f.trim().contains(' ') || f.contains('"'))
            {
                Delimiter::Tab
            } else {
                Delimiter::Whitespace
            }
        } else if seen[2] {
            Delimiter::Semicolon
        } else {
            Delimiter::Whitespace
        }
    }
}

impl std::str::FromStr for Delimiter {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Delimiter::from_name(s)
    }
}

/// Bytes read ahead to recognise the file (binary signatures, delimiter, header).
const PREFIX_BYTES: u64 = 1 << 16;
/// Longest line the whitespace reader accepts.
const MAX_LINE_BYTES: usize = 1 << 26;

fn fmt_err(path: &Path, line: u64, msg: impl Into<String>) -> Error {
    Error::Format {
        path: path.to_path_buf(),
        line: line as usize,
        msg: msg.into(),
    }
}

/// Refuses what is not text, with a message that says what it is.
fn check_text(prefix: &[u8], complete: bool, path: &Path) -> Result<()> {
    let sig: [(&[u8], &str); 7] = [
        (
            b"SIMPLE  =",
            "a FITS file: name it .fits (or give the format fits)",
        ),
        (b"\x1f\x8b", "gzip-compressed: decompress it first (gunzip)"),
        (b"PK\x03\x04", "a zip archive: extract it first"),
        (b"\x89HDF", "an HDF5 file, not a text table"),
        (b"PAR1", "a Parquet file, not a text table"),
        (b"BZh", "bzip2-compressed: decompress it first (bunzip2)"),
        (b"\xfd7zXZ", "xz-compressed: decompress it first (unxz)"),
    ];
    for (magic, what) in sig {
        if prefix.starts_with(magic) && (magic.len() > 3 || prefix.contains(&0)) {
            return Err(fmt_err(path, 0, format!("this is {what}")));
        }
    }
    if let Some(i) = prefix.iter().position(|&b| b == 0) {
        return Err(fmt_err(
            path,
            0,
            format!("binary file, not a text table (a NUL byte at offset {i})"),
        ));
    }
    if let Err(e) = std::str::from_utf8(prefix) {
        // A multi-byte character cut by the end of the prefix is fine.
        if complete || e.error_len().is_some() {
            let i = e.valid_up_to();
            let line = 1 + prefix[..i].iter().filter(|&&b| b == b'\n').count() as u64;
            return Err(fmt_err(
                path,
                line,
                format!(
                    "not UTF-8 text (byte 0x{:02x} at offset {i}); a binary file, or text in another encoding (convert it, e.g. iconv -f latin1 -t utf-8)",
                    prefix[i]
                ),
            ));
        }
    }
    Ok(())
}

/// Maps lone `\r` to `\n` (old-Mac line ends), so line numbers count right.
struct CrToLf<R>(R);

impl<R: Read> Read for CrToLf<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.0.read(buf)?;
        for b in &mut buf[..n] {
            if *b == b'\r' {
                *b = b'\n';
            }
        }
        Ok(n)
    }
}

/// Splits a whitespace-separated line into fields (double quotes group, `""` is a quote).
fn split_blanks(line: &[u8], out: &mut Vec<Vec<u8>>) {
    out.clear();
    let mut i = 0;
    while i < line.len() {
        while i < line.len() && (line[i] == b' ' || line[i] == b'\t') {
            i += 1;
        }
        if i >= line.len() {
            break;
        }
        let mut f = Vec::new();
        if line[i] == b'"' {
            i += 1;
            while i < line.len() {
                if line[i] == b'"' {
                    if line.get(i + 1) == Some(&b'"') {
                        f.push(b'"');
                        i += 2;
                        continue;
                    }
                    i += 1;
                    break;
                }
                f.push(line[i]);
                i += 1;
            }
            // Anything glued to the closing quote belongs to the field.
            while i < line.len() && line[i] != b' ' && line[i] != b'\t' {
                f.push(line[i]);
                i += 1;
            }
        } else {
            while i < line.len() && line[i] != b' ' && line[i] != b'\t' {
                f.push(line[i]);
                i += 1;
            }
        }
        out.push(f);
    }
}

/// Splits a line with a one-byte delimiter the way the csv crate does (for the first lines).
fn split_delimited(line: &[u8], d: u8) -> Vec<Vec<u8>> {
    let mut r = ::csv::ReaderBuilder::new()
        .delimiter(d)
        .has_headers(false)
        .flexible(true)
        .trim(::csv::Trim::All)
        .from_reader(line);
    let mut rec = ::csv::ByteRecord::new();
    match r.read_byte_record(&mut rec) {
        Ok(true) => rec.iter().map(|f| f.to_vec()).collect(),
        _ => Vec::new(),
    }
}

fn split_line(line: &[u8], d: Delimiter) -> Vec<Vec<u8>> {
    match d.byte() {
        Some(b) => split_delimited(line, b),
        None => {
            let mut v = Vec::new();
            split_blanks(line, &mut v);
            v
        }
    }
}

fn is_number(f: &[u8]) -> bool {
    std::str::from_utf8(f)
        .ok()
        .is_some_and(|s| !s.is_empty() && s.trim().parse::<f64>().is_ok())
}

/// How values of a column are parsed.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Declared {
    /// Infer (plain CSV).
    Infer,
    Int,
    Float,
    Bool,
    Str,
}

/// Accumulates one column's values, inferring or enforcing the type.
#[derive(Debug)]
struct Builder {
    decl: Declared,
    empties: usize,
    data: Option<ColumnData>,
}

impl Builder {
    fn new(decl: Declared) -> Builder {
        Builder {
            decl,
            empties: 0,
            data: None,
        }
    }

    fn promote_f64(&mut self) {
        if let Some(ColumnData::I64(v)) = &self.data {
            self.data = Some(ColumnData::F64(v.iter().map(|&x| x as f64).collect()));
        }
    }

    fn promote_str(&mut self) {
        let s: Vec<String> = match self.data.take() {
            Some(ColumnData::I64(v)) => v.iter().map(|x| x.to_string()).collect(),
            Some(ColumnData::F64(v)) => v
                .iter()
                .map(|&x| {
                    if x.is_nan() {
                        String::new()
                    } else {
                        let mut b = Vec::new();
                        super::table::push_f64(&mut b, x);
                        String::from_utf8_lossy(&b).into_owned()
                    }
                })
                .collect(),
            Some(other) => {
                self.data = Some(other);
                return;
            }
            None => Vec::new(),
        };
        self.data = Some(ColumnData::Str(s));
    }

    /// Adds one field; `Err` carries a message for a declared type mismatch.
    fn push(&mut self, f: &[u8]) -> std::result::Result<(), String> {
        let s = String::from_utf8_lossy(f);
        let t = s.trim();
        if self.data.is_none() {
            if t.is_empty() {
                self.empties += 1;
                return Ok(());
            }
            let n = self.empties;
            self.data = Some(match self.decl {
                Declared::Str => ColumnData::Str(vec![String::new(); n]),
                Declared::Bool if n == 0 => ColumnData::Bool(Vec::new()),
                Declared::Bool => return Err("a boolean column has empty values".into()),
                Declared::Int if n == 0 => ColumnData::I64(Vec::new()),
                Declared::Infer if n == 0 && t.parse::<i64>().is_ok() => {
                    ColumnData::I64(Vec::new())
                }
                Declared::Infer if t.parse::<f64>().is_err() => {
                    ColumnData::Str(vec![String::new(); n])
                }
                _ => ColumnData::F64(vec![f64::NAN; n]),
            });
        }
        loop {
            match self.data.as_mut() {
                Some(ColumnData::I64(v)) => {
                    if let Ok(x) = t.parse::<i64>() {
                        v.push(x);
                        return Ok(());
                    }
                    if self.decl == Declared::Int && !t.is_empty() {
                        return Err(format!("'{}' is not an integer", clip(t)));
                    }
                    self.promote_f64();
                }
                Some(ColumnData::F64(v)) => {
                    if t.is_empty() {
                        v.push(f64::NAN);
                        return Ok(());
                    }
                    if let Ok(x) = t.parse::<f64>() {
                        v.push(x);
                        return Ok(());
                    }
                    if self.decl != Declared::Infer {
                        return Err(format!("'{}' is not a number", clip(t)));
                    }
                    self.promote_str();
                }
                Some(ColumnData::Str(v)) => {
                    v.push(t.to_string());
                    return Ok(());
                }
                Some(ColumnData::Bool(v)) => {
                    let b = match t {
                        "True" | "true" | "TRUE" | "1" | "T" => true,
                        "False" | "false" | "FALSE" | "0" | "F" => false,
                        _ => return Err(format!("'{}' is not a boolean", clip(t))),
                    };
                    v.push(b);
                    return Ok(());
                }
                None => unreachable!("data set above"),
            }
        }
    }

    fn finish(mut self, rows: usize) -> ColumnData {
        match self.data.take() {
            Some(d) => d,
            None => match self.decl {
                Declared::Str => ColumnData::Str(vec![String::new(); rows]),
                _ => ColumnData::F64(vec![f64::NAN; rows]),
            },
        }
    }
}

fn declared_of(datatype: &str) -> Option<Declared> {
    Some(match datatype {
        "int8" | "int16" | "int32" | "int64" | "uint8" | "uint16" | "uint32" | "uint64" => {
            Declared::Int
        }
        "float16" | "float32" | "float64" | "float128" => Declared::Float,
        "bool" => Declared::Bool,
        "string" => Declared::Str,
        _ => return None,
    })
}

/// Reads a delimited text table or ECSV file (see the module docs). Used by
/// [`super::table::read_table`].
///
/// # Errors
/// [`Error::Io`]; [`Error::Format`] with line and a bounded excerpt; [`Error::MissingColumn`]
/// for a selected column that is absent.
pub fn read_text_table(path: &Path, format: TableFormat, opts: &ReadOptions) -> Result<Table> {
    let input: Box<dyn Read> = if super::output::is_stdio(path) {
        Box::new(std::io::stdin().lock())
    } else {
        Box::new(std::fs::File::open(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?)
    };
    read_text_from(input, path, format, opts)
}

/// Reads a text table from any reader; `path` is used in messages (see [`read_text_table`]).
///
/// # Errors
/// As [`read_text_table`].
pub fn read_text_from(
    input: impl Read,
    path: &Path,
    format: TableFormat,
    opts: &ReadOptions,
) -> Result<Table> {
    let io = |e: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let mut input = BufReader::with_capacity(1 << 16, input);
    let mut prefix = Vec::new();
    (&mut input)
        .take(PREFIX_BYTES)
        .read_to_end(&mut prefix)
        .map_err(io)?;
    let complete = (prefix.len() as u64) < PREFIX_BYTES;
    if prefix.starts_with(b"\xef\xbb\xbf") {
        prefix.drain(..3);
    }
    check_text(&prefix, complete, path)?;
    let cr_only = prefix.contains(&b'\r') && !prefix.contains(&b'\n');
    if cr_only {
        for b in &mut prefix {
            if *b == b'\r' {
                *b = b'\n';
            }
        }
    }
    let rest: Box<dyn Read> = if cr_only {
        Box::new(CrToLf(input))
    } else {
        Box::new(input)
    };
    let mut lines = BufReader::with_capacity(1 << 16, std::io::Cursor::new(prefix).chain(rest));

    // Header phase: comments (and the ECSV YAML), up to the first non-blank, non-comment line.
    let mut lineno: u64 = 0;
    let mut last_comment: Option<Vec<u8>> = None;
    let mut ecsv_yaml: Option<String> = None;
    let mut in_yaml = false;
    let mut first: Option<Vec<u8>> = None;
    let mut buf = Vec::new();
    loop {
        buf.clear();
        let n = read_line(&mut lines, &mut buf, path, lineno + 1)?;
        if n == 0 {
            break;
        }
        lineno += 1;
        let t = trim_eol(&buf);
        if lineno == 1 && t.starts_with(ecsv::ECSV_MAGIC.as_bytes()) {
            ecsv_yaml = Some(String::new());
            continue;
        }
        let ts = t.trim_ascii_start();
        if ts.first() == Some(&b'#') {
            if let Some(y) = ecsv_yaml.as_mut() {
                let body = ts.strip_prefix(b"# ").unwrap_or(&ts[1..]);
                if !in_yaml {
                    in_yaml = body.trim_ascii() == b"---";
                } else {
                    y.push_str(&String::from_utf8_lossy(body));
                    y.push('\n');
                }
            }
            last_comment = Some(ts[1..].to_vec());
            continue;
        }
        if ts.is_empty() {
            continue;
        }
        first = Some(t.to_vec());
        break;
    }
    let first_line = lineno;
    let Some(first) = first else {
        return Err(fmt_err(
            path,
            lineno,
            if lineno == 0 {
                "empty file: expected a table"
            } else {
                "no data: the file holds only comments or blank lines"
            },
        ));
    };

    // Names, declared types, delimiter, and whether `first` is the header.
    let mut units: Vec<Option<String>> = Vec::new();
    let mut descriptions: Vec<Option<String>> = Vec::new();
    let mut decl: Vec<Declared> = Vec::new();
    let mut meta = Vec::new();
    let (delim, names, first_is_header, fmt) = if let Some(yaml) = ecsv_yaml {
        let h = ecsv::parse_header(&yaml).map_err(|m| fmt_err(path, 1, m))?;
        let d = if h.delimiter == b',' {
            Delimiter::Comma
        } else {
            Delimiter::Space
        };
        let d = opts.delimiter.unwrap_or(d);
        let got: Vec<String> = split_line(&first, d)
            .iter()
            .map(|f| String::from_utf8_lossy(f).into_owned())
            .collect();
        let want: Vec<&str> = h.columns.iter().map(|c| c.name.as_str()).collect();
        if got != want {
            return Err(fmt_err(
                path,
                first_line,
                format!(
                    "the ECSV column names [{}] differ from the header's datatype list [{}]",
                    clip(&got.join(", ")),
                    clip(&want.join(", "))
                ),
            ));
        }
        for c in &h.columns {
            units.push(c.unit.clone());
            descriptions.push(c.description.clone());
            decl.push(if c.subtype.is_some() {
                Declared::Str
            } else {
                declared_of(&c.datatype).ok_or_else(|| {
                    fmt_err(
                        path,
                        1,
                        format!(
                            "ECSV column '{}': unknown datatype '{}'",
                            clip(&c.name),
                            clip(&c.datatype)
                        ),
                    )
                })?
            });
        }
        meta = h.meta;
        (d, got, true, TableFormat::Ecsv)
    } else {
        let d = opts.delimiter.unwrap_or_else(|| Delimiter::detect(&first));
        let fields = split_line(&first, d);
        let numeric = fields.iter().all(|f| is_number(f));
        let header = opts.header.unwrap_or(!numeric);
        let names: Vec<String> = if header {
            fields
                .iter()
                .map(|f| String::from_utf8_lossy(f).trim().to_string())
                .collect()
        } else {
            // numpy.savetxt(header=...) writes the names as the last comment line.
            let from_comment = last_comment
                .as_deref()
                .map(|c| split_line(c.trim_ascii(), d))
                .filter(|c| {
                    c.len() == fields.len() && c.iter().all(|f| !is_number(f) && !f.is_empty())
                })
                .filter(|_| opts.header.is_none());
            match from_comment {
                Some(c) => c
                    .iter()
                    .map(|f| String::from_utf8_lossy(f).trim().to_string())
                    .collect(),
                None => (1..=fields.len()).map(|i| format!("col{i}")).collect(),
            }
        };
        decl = vec![Declared::Infer; names.len()];
        units = vec![None; names.len()];
        descriptions = vec![None; names.len()];
        (d, names, header, format)
    };
    let _ = fmt;
    if names.is_empty() {
        return Err(fmt_err(path, first_line, "the first line has no fields"));
    }

    // Which columns to load.
    let probe = Table {
        path: path.to_path_buf(),
        format: TableFormat::Csv,
        columns: names
            .iter()
            .map(|n| TableColumn {
                name: n.clone(),
                unit: None,
                description: None,
                repeat: 1,
                data: ColumnData::F64(Vec::new()),
            })
            .collect(),
        nrows: 0,
        meta: Vec::new(),
        delimiter: Some(delim),
    };
    let load: Vec<bool> = match &opts.select {
        None => vec![true; names.len()],
        Some(sel) => {
            let mut l = vec![false; names.len()];
            for s in sel {
                let c = probe.column(s)?;
                let i = names.iter().position(|n| *n == c.name).unwrap_or(0);
                l[i] = true;
            }
            l
        }
    };
    let mut builders: Vec<Option<Builder>> = decl
        .iter()
        .zip(&load)
        .map(|(&d, &l)| l.then(|| Builder::new(d)))
        .collect();
    let ncols = names.len();
    let mut rows = 0usize;
    let mut push_row = |fields: &mut dyn Iterator<Item = &[u8]>,
                        line: u64,
                        raw: &dyn Fn() -> String|
     -> Result<()> {
        let mut k = 0;
        for f in fields {
            if k < ncols {
                if let Some(b) = builders[k].as_mut() {
                    b.push(f).map_err(|m| {
                        fmt_err(path, line, format!("column '{}': {m}", clip(&names[k])))
                    })?;
                }
            }
            k += 1;
        }
        if k != ncols {
            let line_text = raw();
            let mut msg = format!(
                "expected {ncols} columns (fields separated by {}), found {k}: '{}'",
                delim_desc(delim),
                clip(&line_text)
            );
            for other in Delimiter::ALL {
                if other != delim && other != Delimiter::Whitespace && other.occurs_in(&line_text) {
                    msg.push_str(&format!(" (the line contains {}s)", other.name()));
                    break;
                }
            }
            return Err(fmt_err(path, line, msg));
        }
        rows += 1;
        Ok(())
    };

    let first_fields = split_line(&first, delim);
    if !first_is_header {
        push_row(
            &mut first_fields.iter().map(|f| f.as_slice()),
            first_line,
            &|| String::from_utf8_lossy(&first).into_owned(),
        )?;
    }
    match delim.byte() {
        Some(d) => {
            let mut rdr = ::csv::ReaderBuilder::new()
                .delimiter(d)
                .has_headers(false)
                .flexible(true)
                .comment(Some(b'#'))
                .trim(::csv::Trim::All)
                .from_reader(lines);
            let mut rec = ::csv::ByteRecord::new();
            loop {
                match rdr.read_byte_record(&mut rec) {
                    Ok(false) => break,
                    Ok(true) => {}
                    Err(e) => {
                        let line = e.position().map(|p| p.line()).unwrap_or(0) + first_line;
                        return Err(match e.into_kind() {
                            ::csv::ErrorKind::Io(e) => io(e),
                            k => fmt_err(path, line, clip(&format!("{k:?}"))),
                        });
                    }
                }
                let line = rec.position().map(|p| p.line()).unwrap_or(0) + first_line;
                // A record that is one empty field is a blank line with spaces.
                if rec.len() == 1 && rec[0].is_empty() {
                    continue;
                }
                let r = &rec;
                push_row(&mut rec.iter(), line, &|| {
                    let parts: Vec<String> = r
                        .iter()
                        .map(|f| String::from_utf8_lossy(f).into_owned())
                        .collect();
                    parts.join(&(d as char).to_string())
                })?;
            }
        }
        None => {
            let mut fields = Vec::new();
            loop {
                buf.clear();
                let n = read_line(&mut lines, &mut buf, path, lineno + 1)?;
                if n == 0 {
                    break;
                }
                lineno += 1;
                let t = trim_eol(&buf).trim_ascii();
                if t.is_empty() || t[0] == b'#' {
                    continue;
                }
                split_blanks(t, &mut fields);
                push_row(&mut fields.iter().map(|f| f.as_slice()), lineno, &|| {
                    String::from_utf8_lossy(t).into_owned()
                })?;
            }
        }
    }
    if rows == 0 {
        return Err(fmt_err(path, first_line, "no data rows after the header"));
    }
    let columns = names
        .into_iter()
        .zip(builders)
        .zip(units.into_iter().zip(descriptions))
        .filter_map(|((name, b), (unit, description))| {
            b.map(|b| TableColumn {
                name,
                unit,
                description,
                repeat: 1,
                data: b.finish(rows),
            })
        })
        .collect();
    Ok(Table {
        path: path.to_path_buf(),
        format: fmt_of(format, first_is_header, &meta),
        columns,
        nrows: rows,
        meta,
        delimiter: Some(delim),
    })
}

fn fmt_of(asked: TableFormat, _header: bool, meta: &[(String, String)]) -> TableFormat {
    if !meta.is_empty() {
        TableFormat::Ecsv
    } else if asked == TableFormat::Fits {
        TableFormat::Csv
    } else {
        asked
    }
}

fn delim_desc(d: Delimiter) -> String {
    match d {
        Delimiter::Comma => "commas".into(),
        Delimiter::Tab => "tabs".into(),
        Delimiter::Semicolon => "semicolons".into(),
        Delimiter::Space => "single spaces".into(),
        Delimiter::Whitespace => "blanks".into(),
    }
}

fn trim_eol(b: &[u8]) -> &[u8] {
    let b = b.strip_suffix(b"\n").unwrap_or(b);
    b.strip_suffix(b"\r").unwrap_or(b)
}

/// Reads one line (up to and including `\n`) with a length limit.
fn read_line(r: &mut impl BufRead, buf: &mut Vec<u8>, path: &Path, line: u64) -> Result<usize> {
    loop {
        let avail = r.fill_buf().map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        if avail.is_empty() {
            return Ok(buf.len());
        }
        let (take, done) = match avail.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (avail.len(), false),
        };
        buf.extend_from_slice(&avail[..take]);
        r.consume(take);
        if buf.len() > MAX_LINE_BYTES {
            return Err(fmt_err(
                path,
                line,
                format!(
                    "line longer than {} MiB: not a table ('{}')",
                    MAX_LINE_BYTES >> 20,
                    clip_bytes(&buf[..256])
                ),
            ));
        }
        if done {
            return Ok(buf.len());
        }
    }
}

/// Reads seeds from a table file with coordinate columns `x`, `y`, `z` (case-insensitive), or a
/// headerless `x y z` / voro++ `id x y z` file; see [`super::points::read_points`] for named
/// columns and ids.
///
/// # Errors
/// [`Error::Io`], [`Error::MissingColumn`], [`Error::Format`].
pub fn read_seeds(path: &Path) -> Result<SeedSet> {
    super::points::read_points(path, &super::points::PointColumns::default()).map(|p| p.seeds)
}

/// Reads seeds from any reader holding CSV text (see [`read_seeds`]); `path` is only used in
/// messages.
///
/// # Errors
/// As [`read_seeds`].
pub fn read_seeds_from<R: Read>(r: R, path: &Path) -> Result<SeedSet> {
    let t = read_text_from(r, path, TableFormat::Csv, &ReadOptions::default())?;
    super::points::points_from_table(t, &super::points::PointColumns::default()).map(|p| p.seeds)
}

/// Header of the cells table (CSV).
pub const CELLS_HEADER: &str = "id,x,y,z,volume,area,faces,vertices,edges";
/// Header of the faces table (CSV).
pub const FACES_HEADER: &str = "cell,neighbor,area,vertices,nx,ny,nz";

/// Writes one row of the cells table as CSV (the row [`super::cell_table::encode_cell`] writes
/// with a CSV [`super::table::TableWriter`]).
///
/// # Errors
/// I/O errors of the writer.
pub fn write_cell_row<W: Write>(w: &mut W, c: &Cell) -> std::io::Result<()> {
    let mut enc = super::cell_table::csv_encoder(&super::cell_table::cell_columns(
        &super::table::Metadata::default(),
    ));
    super::cell_table::encode_cell(&mut enc, c, None);
    w.write_all(super::cell_table::encoded_bytes(&enc))
}

/// Writes the face rows of a cell as CSV (see [`write_cell_row`]).
///
/// # Errors
/// I/O errors of the writer.
pub fn write_face_rows<W: Write>(w: &mut W, c: &Cell) -> std::io::Result<()> {
    let mut enc = super::cell_table::csv_encoder(&super::cell_table::face_columns(
        &super::table::Metadata::default(),
    ));
    super::cell_table::encode_faces(&mut enc, c, None);
    w.write_all(super::cell_table::encoded_bytes(&enc))
}

/// A path for messages about standard input.
pub fn stdin_path() -> PathBuf {
    PathBuf::from("-")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rd(s: &[u8]) -> Result<Table> {
        read_text_from(
            s,
            Path::new("t.csv"),
            TableFormat::Csv,
            &ReadOptions::default(),
        )
    }

    #[test]
    fn delimiters_quotes_comments_bom_and_line_ends() {
        let want = [1.0, 4.0];
        for s in [
            &b"x,y,z\n1,2,3\n4,5,6\n"[..],
            b"\xef\xbb\xbf\"x\",\"y\",\"z\"\r\n1,2,3\r\n4,5,6\r\n",
            b"x\ty\tz\n1\t2\t3\n4\t5\t6\n",
            b"# comment\n  x   y   z\n 1  2  3\n\n 4 5 6\n",
            b"x;y;z\r1;2;3\r4;5;6\r",
            b"\"x\" \"y\" \"z\"\n1 2 3\n# mid comment\n4 5 6",
            b"# x y z\n1 2 3\n4 5 6\n",
        ] {
            let t = rd(s).unwrap_or_else(|e| panic!("{}: {e}", String::from_utf8_lossy(s)));
            assert_eq!(
                t.f64_column("x").unwrap(),
                want,
                "{}",
                String::from_utf8_lossy(s)
            );
            assert_eq!(t.nrows, 2);
        }
        let t = rd(b"0 0.5 0.25 0.125\n7 1 2 3\n").unwrap();
        assert_eq!(t.names(), ["col1", "col2", "col3", "col4"]);
        assert_eq!(t.i64_column("col1").unwrap(), [0, 7]);
    }

    #[test]
    fn types_are_inferred() {
        let t = rd(b"a,b,c,d\n1,1.5,x,\n9007199254740993,2,y,3\n").unwrap();
        assert_eq!(
            t.column("a").unwrap().data,
            ColumnData::I64(vec![1, 9007199254740993])
        );
        assert_eq!(t.f64_column("b").unwrap(), [1.5, 2.0]);
        assert_eq!(t.str_column("c").unwrap(), ["x", "y"]);
        let d = t.f64_column("d").unwrap();
        assert!(d[0].is_nan() && d[1] == 3.0);
    }

    #[test]
    fn errors_are_bounded_and_say_what_is_wrong() {
        let e = rd(b"x,y,z\n1,2,3\n1\t2\t3\n").unwrap_err().to_string();
        assert!(
            e.contains(":3:") && e.contains("commas") && e.contains("tabs"),
            "{e}"
        );
        let e = rd(b"SIMPLE  =                    T")
            .unwrap_err()
            .to_string();
        assert!(e.contains("FITS"), "{e}");
        let e = rd(b"x,y\n\x00\x01\x02").unwrap_err().to_string();
        assert!(e.contains("binary"), "{e}");
        let e = rd(b"x,y,z\n1,2,\xff\n").unwrap_err().to_string();
        assert!(e.contains("not UTF-8"), "{e}");
        let long = vec![b'\r'; 3_000_000];
        let e = rd(&long).unwrap_err().to_string();
        assert!(e.len() < 400, "{}", e.len());
        let mut wide = b"x,y,z\n1,2,".to_vec();
        wide.extend(std::iter::repeat_n(b'9', 100_000));
        wide.extend_from_slice(b"a\n");
        let t = rd(&wide).unwrap();
        assert!(t.f64_column("z").unwrap_err().to_string().len() < 400);
        let e = rd(b"").unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        let e = rd(b"x,y,z\n").unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
    }

    #[test]
    fn wrong_delimiter_is_named() {
        let t = read_text_from(
            &b"x\ty\tz\n1\t2\t3\n"[..],
            Path::new("t.csv"),
            TableFormat::Csv,
            &ReadOptions {
                delimiter: Some(Delimiter::Comma),
                ..ReadOptions::default()
            },
        )
        .unwrap();
        let e = t.column("x").unwrap_err().to_string();
        assert!(e.contains("comma") && e.contains("tab-separated"), "{e}");
    }
}
