//! Streaming catalog tables: CSV, ECSV and FITS BINTABLE, written atomically.
//!
//! This is the catalogs' one output function ([`TableWriter::create`]), kept small so it can
//! be swapped for the shared `io::table` writer of the io layer when that lands. Formats:
//! * **CSV** (`.csv`): `# key: value` metadata lines, then a header row and comma-separated
//!   rows (pandas: `read_csv(f, comment="#")`; astropy: `Table.read(f, format="ascii.csv")`).
//! * **ECSV** (`.ecsv`, astropy's format 1.0): a YAML header (`datatype` with name, unit,
//!   datatype, description of every column; `meta` with the metadata), then a space-separated
//!   body with a header row.
//! * **FITS** (`.fits`, `.fit`, `.fits.gz` is not supported): an empty primary HDU and one
//!   BINTABLE extension, columns `1D` (f64) or `1K` (i64) with TTYPE/TUNIT/TCOMM, metadata as
//!   header keywords (long values as `CONTINUE` cards); NAXIS2 is patched when the table is
//!   finished.
//!
//! Files are written to a temporary name in the same folder and renamed by
//! [`TableWriter::finish`]; a writer dropped unfinished (an error, a panic) removes its
//! temporary file, so no partial table is ever left under the final name.

use crate::error::{Error, Result};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Column data type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColType {
    /// 64-bit float.
    F64,
    /// 64-bit signed integer.
    I64,
}

/// A column description.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Name.
    pub name: String,
    /// Unit (empty: none).
    pub unit: String,
    /// Data type.
    pub dtype: ColType,
    /// One-line description.
    pub description: String,
}

impl Column {
    /// A column.
    pub fn new(name: &str, unit: &str, dtype: ColType, description: &str) -> Self {
        Column {
            name: name.into(),
            unit: unit.into(),
            dtype,
            description: description.into(),
        }
    }
}

/// A cell value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A float.
    F(f64),
    /// An integer.
    I(i64),
}

/// The table formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Comma-separated values.
    Csv,
    /// astropy's Enhanced CSV.
    Ecsv,
    /// FITS binary table.
    Fits,
}

impl Format {
    /// The format of a file name by its extension.
    ///
    /// # Errors
    /// An unknown extension.
    pub fn from_path(p: &Path) -> Result<Format> {
        let ext = p
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match ext.as_str() {
            "csv" | "txt" => Ok(Format::Csv),
            "ecsv" => Ok(Format::Ecsv),
            "fits" | "fit" | "fts" => Ok(Format::Fits),
            o => Err(Error::param(
                "out",
                format!(
                    "{}: unknown table format '.{o}' (expected .csv, .ecsv or .fits)",
                    p.display()
                ),
            )),
        }
    }
}

/// A streaming table writer (see the module docs).
pub struct TableWriter {
    path: PathBuf,
    tmp: PathBuf,
    w: Option<BufWriter<std::fs::File>>,
    format: Format,
    cols: Vec<Column>,
    rows: u64,
    naxis2_at: u64,
    done: bool,
}

fn io_err(p: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: p.to_path_buf(),
        source: e,
    }
}

fn yaml_str(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

fn fits_card(key: &str, value: &str, comment: &str) -> String {
    let mut c = if value.is_empty() {
        format!("{key:<8}")
    } else {
        format!("{key:<8}= {value:>20}")
    };
    if !comment.is_empty() {
        c.push_str(" / ");
        c.push_str(comment);
    }
    let mut c: String = c
        .chars()
        .filter(|ch| ch.is_ascii() && !ch.is_ascii_control())
        .collect();
    c.truncate(80);
    format!("{c:<80}")
}

fn fits_string_cards(key: &str, value: &str) -> Vec<String> {
    // Strings over 68 characters use the CONTINUE convention ('&' at the end of each part).
    let v: String = value
        .chars()
        .map(|c| {
            if c.is_ascii() && !c.is_ascii_control() {
                c
            } else {
                '?'
            }
        })
        .collect::<String>()
        .replace('\'', "''");
    let mut out = Vec::new();
    let mut rest = v.as_str();
    let mut first = true;
    loop {
        let room = 66;
        let mut take = rest.len().min(room);
        // Do not split an escaped quote pair.
        while take < rest.len() && rest[..take].ends_with('\'') && !rest[..take].ends_with("''") {
            take -= 1;
        }
        let (part, tail) = rest.split_at(take);
        let more = !tail.is_empty();
        let body = format!("'{}{}'", part, if more { "&" } else { "" });
        let card = if first {
            format!("{key:<8}= {body}")
        } else {
            format!("CONTINUE  {body}")
        };
        out.push(format!("{card:<80}"));
        first = false;
        rest = tail;
        if !more {
            break;
        }
    }
    out
}

impl TableWriter {
    /// Creates the table `path` (format by extension) with these columns and metadata
    /// (key, value) pairs, and writes its header.
    ///
    /// # Errors
    /// An unknown extension, or [`Error::Io`] naming the file.
    pub fn create(path: &Path, cols: &[Column], meta: &[(String, String)]) -> Result<TableWriter> {
        let format = Format::from_path(path)?;
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("catalog");
        let tmp = dir.join(format!(".{name}.{}.partial", std::process::id()));
        let f = std::fs::File::create(&tmp).map_err(|e| io_err(path, e))?;
        let mut t = TableWriter {
            path: path.to_path_buf(),
            tmp,
            w: Some(BufWriter::with_capacity(1 << 20, f)),
            format,
            cols: cols.to_vec(),
            rows: 0,
            naxis2_at: 0,
            done: false,
        };
        t.header(meta).map_err(|e| io_err(path, e))?;
        Ok(t)
    }

    fn header(&mut self, meta: &[(String, String)]) -> std::io::Result<()> {
        let cols = self.cols.clone();
        let w = self.w.as_mut().expect("open writer");
        match self.format {
            Format::Csv => {
                for (k, v) in meta {
                    writeln!(w, "# {k}: {}", v.replace('\n', " "))?;
                }
                let names: Vec<&str> = cols.iter().map(|c| c.name.as_str()).collect();
                writeln!(w, "{}", names.join(","))?;
            }
            Format::Ecsv => {
                writeln!(w, "# %ECSV 1.0")?;
                writeln!(w, "# ---")?;
                writeln!(w, "# datatype:")?;
                for c in &cols {
                    let dt = match c.dtype {
                        ColType::F64 => "float64",
                        ColType::I64 => "int64",
                    };
                    let mut s = format!("# - {{name: {}", c.name);
                    if !c.unit.is_empty() {
                        s.push_str(&format!(", unit: {}", yaml_str(&c.unit)));
                    }
                    s.push_str(&format!(", datatype: {dt}"));
                    if !c.description.is_empty() {
                        s.push_str(&format!(", description: {}", yaml_str(&c.description)));
                    }
                    s.push('}');
                    writeln!(w, "{s}")?;
                }
                if !meta.is_empty() {
                    writeln!(w, "# meta:")?;
                    for (k, v) in meta {
                        writeln!(w, "#   {}: {}", k, yaml_str(v))?;
                    }
                }
                writeln!(w, "# schema: astropy-2.0")?;
                let names: Vec<&str> = cols.iter().map(|c| c.name.as_str()).collect();
                writeln!(w, "{}", names.join(" "))?;
            }
            Format::Fits => {
                let mut cards = vec![
                    fits_card("SIMPLE", "T", "FITS standard"),
                    fits_card("BITPIX", "8", ""),
                    fits_card("NAXIS", "0", ""),
                    fits_card("EXTEND", "T", ""),
                    fits_card("END", "", ""),
                ];
                write_block(w, &mut cards)?;
                let width: usize = cols.len() * 8;
                let mut cards = vec![
                    fits_card("XTENSION", "'BINTABLE'", "binary table extension"),
                    fits_card("BITPIX", "8", ""),
                    fits_card("NAXIS", "2", ""),
                    fits_card("NAXIS1", &width.to_string(), "bytes per row"),
                    fits_card("NAXIS2", "0", "rows"),
                    fits_card("PCOUNT", "0", ""),
                    fits_card("GCOUNT", "1", ""),
                    fits_card("TFIELDS", &cols.len().to_string(), ""),
                    fits_card("EXTNAME", "'CATALOG'", ""),
                ];
                for (i, c) in cols.iter().enumerate() {
                    let n = i + 1;
                    cards.push(fits_card(
                        &format!("TTYPE{n}"),
                        &format!("'{}'", c.name),
                        "",
                    ));
                    let tf = match c.dtype {
                        ColType::F64 => "'1D'",
                        ColType::I64 => "'1K'",
                    };
                    cards.push(fits_card(&format!("TFORM{n}"), tf, ""));
                    if !c.unit.is_empty() {
                        cards.push(fits_card(
                            &format!("TUNIT{n}"),
                            &format!("'{}'", c.unit),
                            "",
                        ));
                    }
                }
                for (k, v) in meta {
                    let key: String = k
                        .to_ascii_uppercase()
                        .chars()
                        .filter(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '-')
                        .take(8)
                        .collect();
                    cards.extend(fits_string_cards(&key, v));
                }
                cards.push(fits_card("END", "", ""));
                // Offset of NAXIS2's value field: after the primary block, card 5 (index 4).
                self.naxis2_at = (FITS_BLOCK + 4 * 80 + 10) as u64;
                write_block(w, &mut cards)?;
            }
        }
        Ok(())
    }

    /// Writes one row (values in column order).
    ///
    /// # Errors
    /// A row of the wrong length, or [`Error::Io`].
    pub fn write_row(&mut self, row: &[Value]) -> Result<()> {
        if row.len() != self.cols.len() {
            return Err(Error::Internal(format!(
                "row of {} values for {} columns",
                row.len(),
                self.cols.len()
            )));
        }
        let path = self.path.clone();
        let w = self.w.as_mut().expect("open writer");
        let r = (|| -> std::io::Result<()> {
            match self.format {
                Format::Csv | Format::Ecsv => {
                    let sep = if self.format == Format::Csv {
                        b','
                    } else {
                        b' '
                    };
                    let mut buf = ryu_free_row(row, sep);
                    buf.push(b'\n');
                    w.write_all(&buf)
                }
                Format::Fits => {
                    for v in row {
                        match v {
                            Value::F(x) => w.write_all(&x.to_be_bytes())?,
                            Value::I(x) => w.write_all(&x.to_be_bytes())?,
                        }
                    }
                    Ok(())
                }
            }
        })();
        r.map_err(|e| io_err(&path, e))?;
        self.rows += 1;
        Ok(())
    }

    /// Encodes rows in the body format of `format` (for parallel formatting; write the bytes
    /// with [`TableWriter::write_encoded`]).
    pub fn encode_rows<'a, I: IntoIterator<Item = &'a [Value]>>(
        format: Format,
        rows: I,
    ) -> Vec<u8> {
        let mut out = Vec::new();
        for row in rows {
            match format {
                Format::Csv | Format::Ecsv => {
                    let sep = if format == Format::Csv { b',' } else { b' ' };
                    out.extend_from_slice(&ryu_free_row(row, sep));
                    out.push(b'\n');
                }
                Format::Fits => {
                    for v in row {
                        match v {
                            Value::F(x) => out.extend_from_slice(&x.to_be_bytes()),
                            Value::I(x) => out.extend_from_slice(&x.to_be_bytes()),
                        }
                    }
                }
            }
        }
        out
    }

    /// The table's format.
    pub fn format(&self) -> Format {
        self.format
    }

    /// Writes `nrows` rows already encoded by [`TableWriter::encode_rows`] for this format.
    ///
    /// # Errors
    /// [`Error::Io`].
    pub fn write_encoded(&mut self, bytes: &[u8], nrows: u64) -> Result<()> {
        let path = self.path.clone();
        let w = self.w.as_mut().expect("open writer");
        w.write_all(bytes).map_err(|e| io_err(&path, e))?;
        self.rows += nrows;
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Finishes the table (FITS: pads the data and records the row count) and renames it to
    /// its final name.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file.
    pub fn finish(mut self) -> Result<()> {
        let path = self.path.clone();
        let mut w = self.w.take().expect("open writer");
        let r = (|| -> std::io::Result<()> {
            if self.format == Format::Fits {
                let data = self.rows * (self.cols.len() as u64 * 8);
                let pad = (FITS_BLOCK as u64 - data % FITS_BLOCK as u64) % FITS_BLOCK as u64;
                w.write_all(&vec![0u8; pad as usize])?;
                w.flush()?;
                let mut f = w.into_inner().map_err(|e| e.into_error())?;
                f.seek(SeekFrom::Start(self.naxis2_at))?;
                f.write_all(format!("{:>20}", self.rows).as_bytes())?;
                f.sync_all()?;
            } else {
                w.flush()?;
                w.get_ref().sync_all()?;
            }
            std::fs::rename(&self.tmp, &self.path)
        })();
        r.map_err(|e| io_err(&path, e))?;
        self.done = true;
        Ok(())
    }
}

impl Drop for TableWriter {
    fn drop(&mut self) {
        if !self.done {
            self.w.take();
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// FITS block size (bytes).
pub const FITS_BLOCK: usize = 2880;

fn write_block<W: Write>(w: &mut W, cards: &mut [String]) -> std::io::Result<()> {
    let mut bytes: Vec<u8> = cards.iter().flat_map(|c| c.bytes()).collect();
    while !bytes.len().is_multiple_of(FITS_BLOCK) {
        bytes.push(b' ');
    }
    w.write_all(&bytes)
}

/// Formats a row: floats with Rust's shortest round-trip representation (every f64 is read
/// back exactly), NaN as `nan`.
fn ryu_free_row(row: &[Value], sep: u8) -> Vec<u8> {
    let mut s = String::with_capacity(row.len() * 20);
    for (i, v) in row.iter().enumerate() {
        if i > 0 {
            s.push(sep as char);
        }
        match v {
            Value::F(x) if x.is_nan() => s.push_str("nan"),
            Value::F(x) => {
                use std::fmt::Write as _;
                let _ = write!(s, "{x:?}");
            }
            Value::I(x) => {
                use std::fmt::Write as _;
                let _ = write!(s, "{x}");
            }
        }
    }
    s.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_cards_are_80_chars() {
        assert_eq!(fits_card("NAXIS2", "12", "rows").len(), 80);
        let long = "x".repeat(200);
        let cs = fits_string_cards("COMMAND", &long);
        assert!(cs.len() >= 3);
        assert!(cs.iter().all(|c| c.len() == 80));
        assert!(cs[0].starts_with("COMMAND = '") && cs[1].starts_with("CONTINUE  '"));
    }

    #[test]
    fn unfinished_table_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("vc-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.csv");
        {
            let mut w =
                TableWriter::create(&p, &[Column::new("a", "", ColType::F64, "")], &[]).unwrap();
            w.write_row(&[Value::F(1.0)]).unwrap();
        }
        assert!(!p.exists());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
