//! ECSV 1.0 (astropy's Enhanced Character Separated Values, APE 6): the YAML header writer and
//! the header parser used by the text-table reader ([`super::csv`]).
//!
//! A file written here looks like
//! ```text
//! # %ECSV 1.0
//! # ---
//! # delimiter: ','
//! # datatype:
//! # - {name: id, datatype: int64, description: seed id}
//! # - {name: volume, unit: Mpc3 / h3, datatype: float64, description: cell volume}
//! # meta: !!omap
//! # - {version: vorocosm 0.1.0}
//! # - {rng_seed: 7}
//! id,volume
//! 0,0.25
//! ```
//! The body is comma-delimited (ECSV allows `,` or space), so the file is also a CSV whose
//! header lines are `#` comments. Strings are YAML plain scalars when that is unambiguous,
//! otherwise double-quoted with escapes (valid for YAML 1.1 readers such as PyYAML). Floats in
//! the header always carry a `.` and a signed exponent (`1.0e-7`), as YAML 1.1 requires.

use super::table::{float_token, Column, MetaValue, Metadata};
use std::io::Write;

/// The first line of an ECSV file (up to the version).
pub const ECSV_MAGIC: &str = "# %ECSV";

/// A YAML scalar for `s`: plain when safe, else double-quoted.
pub fn yaml_str(s: &str) -> String {
    const RESERVED: [&str; 22] = [
        "true", "false", "yes", "no", "on", "off", "null", "y", "n", "~", "True", "False", "Yes",
        "No", "On", "Off", "Null", "NULL", "TRUE", "FALSE", "YES", "NO",
    ];
    let plain = !s.is_empty()
        && s.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || " _./()+-*^".contains(c))
        && !s.ends_with(' ')
        && !s.contains("  ")
        && !RESERVED.contains(&s)
        && s.parse::<f64>().is_err();
    if plain {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20
                || (0x7f..=0x9f).contains(&(c as u32))
                || c == '\u{feff}'
                || c == '\u{fffe}'
                || c == '\u{ffff}' =>
            {
                out.push_str(&format!("\\u{:04x}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A metadata value as a YAML flow scalar or sequence.
pub fn yaml_value(v: &MetaValue) -> String {
    let f = |x: f64| {
        if x.is_nan() {
            ".nan".to_string()
        } else if x.is_infinite() {
            if x > 0.0 { ".inf" } else { "-.inf" }.to_string()
        } else {
            float_token(x)
        }
    };
    match v {
        MetaValue::Bool(b) => b.to_string(),
        MetaValue::Int(i) => i.to_string(),
        MetaValue::UInt(u) => u.to_string(),
        MetaValue::Float(x) => f(*x),
        MetaValue::Str(s) => yaml_str(s),
        MetaValue::Vec3(v) => format!("[{}, {}, {}]", f(v[0]), f(v[1]), f(v[2])),
    }
}

/// Writes the ECSV header (magic line, YAML header, column-name row).
///
/// # Errors
/// Write failures.
pub fn write_header<W: Write>(
    w: &mut W,
    columns: &[Column],
    meta: &Metadata,
) -> std::io::Result<()> {
    let mut h = String::new();
    h.push_str("# %ECSV 1.0\n# ---\n# delimiter: ','\n# datatype:\n");
    for c in columns {
        h.push_str("# - {name: ");
        h.push_str(&yaml_str(&c.name));
        if let Some(u) = &c.unit {
            h.push_str(", unit: ");
            h.push_str(&yaml_str(u));
        }
        h.push_str(", datatype: ");
        h.push_str(c.dtype.ecsv_name());
        if let Some(d) = &c.description {
            h.push_str(", description: ");
            h.push_str(&yaml_str(d));
        }
        h.push_str("}\n");
    }
    h.push_str("# meta: !!omap\n");
    for (k, v) in meta.entries() {
        h.push_str("# - {");
        h.push_str(&yaml_str(&k));
        h.push_str(": ");
        h.push_str(&yaml_value(&v));
        h.push_str("}\n");
    }
    w.write_all(h.as_bytes())?;
    let mut line = Vec::new();
    for (i, c) in columns.iter().enumerate() {
        if i > 0 {
            line.push(b',');
        }
        // Column names follow CSV quoting in the body.
        if c.name.contains([',', '"', ' ']) {
            line.push(b'"');
            line.extend_from_slice(c.name.replace('"', "\"\"").as_bytes());
            line.push(b'"');
        } else {
            line.extend_from_slice(c.name.as_bytes());
        }
    }
    line.push(b'\n');
    w.write_all(&line)
}

/// A column declared in an ECSV header.
#[derive(Clone, Debug, PartialEq)]
pub struct EcsvColumn {
    /// Name.
    pub name: String,
    /// ECSV datatype (`float64`, `int32`, `string`, `bool`, …).
    pub datatype: String,
    /// Unit.
    pub unit: Option<String>,
    /// Description.
    pub description: Option<String>,
    /// `subtype` (multidimensional and variable-length columns), when present.
    pub subtype: Option<String>,
}

/// The parsed YAML header of an ECSV file.
#[derive(Clone, Debug, PartialEq)]
pub struct EcsvHeader {
    /// Body delimiter (`,` or ` `).
    pub delimiter: u8,
    /// Declared columns.
    pub columns: Vec<EcsvColumn>,
    /// Top-level `meta` entries as key and YAML-ish text.
    pub meta: Vec<(String, String)>,
}

fn yaml_text(y: &yaml_rust2::Yaml) -> String {
    use yaml_rust2::Yaml;
    match y {
        Yaml::Real(s) => s.clone(),
        Yaml::Integer(i) => i.to_string(),
        Yaml::String(s) => s.clone(),
        Yaml::Boolean(b) => b.to_string(),
        Yaml::Array(a) => format!(
            "[{}]",
            a.iter().map(yaml_text).collect::<Vec<_>>().join(", ")
        ),
        Yaml::Hash(h) => format!(
            "{{{}}}",
            h.iter()
                .map(|(k, v)| format!("{}: {}", yaml_text(k), yaml_text(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Yaml::Null => "null".into(),
        _ => String::new(),
    }
}

/// Parses the YAML text of an ECSV header (the lines after `# ---`, with `# ` removed).
///
/// # Errors
/// A message (the caller adds file and line): invalid YAML, no `datatype`, a column without
/// name or datatype, an unsupported delimiter.
pub fn parse_header(yaml: &str) -> std::result::Result<EcsvHeader, String> {
    use yaml_rust2::{Yaml, YamlLoader};
    let docs = YamlLoader::load_from_str(yaml)
        .map_err(|e| format!("invalid ECSV YAML header: {}", super::clip(&e.to_string())))?;
    let doc = docs
        .first()
        .ok_or_else(|| "empty ECSV header".to_string())?;
    let delimiter = match &doc["delimiter"] {
        Yaml::BadValue | Yaml::Null => b' ',
        Yaml::String(s) if s == "," => b',',
        Yaml::String(s) if s == " " => b' ',
        other => {
            return Err(format!(
                "ECSV delimiter must be ',' or ' ', got {}",
                super::clip(&yaml_text(other))
            ))
        }
    };
    let list = doc["datatype"]
        .as_vec()
        .ok_or_else(|| "ECSV header has no 'datatype' list".to_string())?;
    let mut columns = Vec::with_capacity(list.len());
    for (i, c) in list.iter().enumerate() {
        let s = |k: &str| match &c[k] {
            Yaml::BadValue | Yaml::Null => None,
            v => Some(yaml_text(v)),
        };
        let name = s("name").ok_or_else(|| format!("ECSV column {} has no name", i + 1))?;
        let datatype = s("datatype")
            .ok_or_else(|| format!("ECSV column '{}' has no datatype", super::clip(&name)))?;
        columns.push(EcsvColumn {
            name,
            datatype,
            unit: s("unit"),
            description: s("description"),
            subtype: s("subtype"),
        });
    }
    let mut meta = Vec::new();
    match &doc["meta"] {
        Yaml::Hash(h) => {
            for (k, v) in h {
                meta.push((yaml_text(k), yaml_text(v)));
            }
        }
        // `!!omap`: a sequence of one-entry mappings.
        Yaml::Array(a) => {
            for e in a {
                if let Yaml::Hash(h) = e {
                    for (k, v) in h {
                        meta.push((yaml_text(k), yaml_text(v)));
                    }
                }
            }
        }
        _ => {}
    }
    Ok(EcsvHeader {
        delimiter,
        columns,
        meta,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::table::Dtype;

    #[test]
    fn scalars_are_plain_only_when_safe() {
        assert_eq!(yaml_str("Mpc3 / h3"), "Mpc3 / h3");
        assert_eq!(yaml_str("vorocosm 0.1.0"), "vorocosm 0.1.0");
        assert_eq!(yaml_str("yes"), "\"yes\"");
        assert_eq!(yaml_str("1e5"), "\"1e5\"");
        assert_eq!(yaml_str("a: b"), "\"a: b\"");
        assert_eq!(yaml_str("λ^(-2/3)"), "\"λ^(-2/3)\"");
        assert_eq!(yaml_str("tab\there\u{7f}"), "\"tab\\there\\u007f\"");
    }

    #[test]
    fn header_round_trips_through_the_parser() {
        let cols = [
            Column::new("id", Dtype::I64).description("seed id, \"quoted\""),
            Column::new("v", Dtype::F64).unit(Some("Mpc3 / h3".to_string())),
        ];
        let meta = Metadata::default()
            .rng_seed(u64::MAX)
            .command("vorocosm cells --out 'a b.ecsv'")
            .with("scale", 1e-7);
        let mut b = Vec::new();
        write_header(&mut b, &cols, &meta).unwrap();
        let text = String::from_utf8(b).unwrap();
        let yaml: String = text
            .lines()
            .skip(2)
            .take_while(|l| l.starts_with('#'))
            .map(|l| format!("{}\n", &l[2..]))
            .collect();
        let h = parse_header(&yaml).unwrap();
        assert_eq!(h.delimiter, b',');
        assert_eq!(
            h.columns[0].description.as_deref(),
            Some("seed id, \"quoted\"")
        );
        assert_eq!(h.columns[1].unit.as_deref(), Some("Mpc3 / h3"));
        assert_eq!(h.columns[1].datatype, "float64");
        let get = |k: &str| h.meta.iter().find(|(a, _)| a == k).unwrap().1.clone();
        assert_eq!(get("rng_seed"), u64::MAX.to_string());
        assert_eq!(get("command"), "vorocosm cells --out 'a b.ecsv'");
        assert_eq!(get("scale").parse::<f64>().unwrap(), 1e-7);
        assert_eq!(text.lines().last().unwrap(), "id,v");
    }
}
