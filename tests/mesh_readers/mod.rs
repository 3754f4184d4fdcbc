//! Small independent readers of the mesh formats, written from the format specifications (not
//! from the writers), used by the mesh tests.
#![allow(dead_code)]

use std::collections::HashMap;

/// What a file says, format-neutral.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct ReadMesh {
    pub points: Vec<[f64; 3]>,
    /// All polygons (face mode: the faces; polyhedra mode: every face of every cell).
    pub faces: Vec<Vec<usize>>,
    /// Polyhedra: indices into `faces` of each cell's faces.
    pub cells: Vec<Vec<usize>>,
    /// Named cell data (polyhedra: per cell; faces: per face).
    pub data: HashMap<String, Vec<f64>>,
    /// OBJ groups (name, face indices).
    pub groups: Vec<(String, Vec<usize>)>,
}

struct Tokens<'a> {
    it: std::iter::Peekable<std::str::SplitWhitespace<'a>>,
}

impl<'a> Tokens<'a> {
    fn new(s: &'a str) -> Self {
        Tokens {
            it: s.split_whitespace().peekable(),
        }
    }
    fn word(&mut self) -> &'a str {
        self.it.next().expect("unexpected end of file")
    }
    fn num<T: std::str::FromStr>(&mut self) -> T
    where
        T::Err: std::fmt::Debug,
    {
        let w = self.word();
        w.parse()
            .unwrap_or_else(|e| panic!("bad number {w}: {e:?}"))
    }
    fn peek(&mut self) -> Option<&&'a str> {
        self.it.peek()
    }
}

/// VTK legacy ASCII: UNSTRUCTURED_GRID (polyhedra, type 42) or POLYDATA (POLYGONS).
pub fn read_vtk(text: &str) -> ReadMesh {
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("# vtk DataFile Version"));
    let _title = lines.next().unwrap();
    assert_eq!(lines.next().unwrap().trim(), "ASCII");
    let rest: String = lines.collect::<Vec<_>>().join("\n");
    let mut t = Tokens::new(&rest);
    let mut m = ReadMesh::default();
    assert_eq!(t.word(), "DATASET");
    let kind = t.word().to_string();
    let mut types: Vec<u8> = Vec::new();
    let mut n_data = 0;
    while let Some(&w) = t.peek() {
        t.word();
        match w {
            "POINTS" => {
                let n: usize = t.num();
                assert_eq!(t.word(), "double");
                for _ in 0..n {
                    m.points.push([t.num(), t.num(), t.num()]);
                }
            }
            "POLYGONS" => {
                assert_eq!(kind, "POLYDATA");
                let n: usize = t.num();
                let size: usize = t.num();
                let mut used = 0;
                for _ in 0..n {
                    let k: usize = t.num();
                    m.faces.push((0..k).map(|_| t.num()).collect());
                    used += 1 + k;
                }
                assert_eq!(used, size, "POLYGONS size");
            }
            "CELLS" => {
                assert_eq!(kind, "UNSTRUCTURED_GRID");
                let n: usize = t.num();
                let size: usize = t.num();
                let mut used = 0;
                for _ in 0..n {
                    let len: usize = t.num();
                    let nf: usize = t.num();
                    let mut got = 1;
                    let mut cf = Vec::new();
                    for _ in 0..nf {
                        let k: usize = t.num();
                        cf.push(m.faces.len());
                        m.faces.push((0..k).map(|_| t.num()).collect());
                        got += 1 + k;
                    }
                    assert_eq!(got, len, "polyhedron stream length");
                    used += 1 + len;
                    m.cells.push(cf);
                }
                assert_eq!(used, size, "CELLS size");
            }
            "CELL_TYPES" => {
                let n: usize = t.num();
                types = (0..n).map(|_| t.num()).collect();
            }
            "CELL_DATA" => n_data = t.num(),
            "FIELD" => {
                let _name = t.word();
                let k: usize = t.num();
                for _ in 0..k {
                    let name = t.word().to_string();
                    let comps: usize = t.num();
                    let tuples: usize = t.num();
                    let _ty = t.word();
                    assert_eq!(comps, 1);
                    assert_eq!(tuples, n_data, "FIELD array length = CELL_DATA count");
                    let v: Vec<f64> = (0..tuples).map(|_| t.num()).collect();
                    m.data.insert(name, v);
                }
            }
            "SCALARS" => {
                let name = t.word().to_string();
                let _ty = t.word();
                if t.peek() == Some(&"1") {
                    t.word();
                }
                assert_eq!(t.word(), "LOOKUP_TABLE");
                t.word();
                let v: Vec<f64> = (0..n_data).map(|_| t.num()).collect();
                m.data.insert(name, v);
            }
            other => panic!("unexpected keyword {other}"),
        }
    }
    if kind == "UNSTRUCTURED_GRID" {
        assert_eq!(types.len(), m.cells.len());
        assert!(types.iter().all(|&t| t == 42), "all cells VTK_POLYHEDRON");
    }
    m
}

fn xml_arrays(text: &str) -> HashMap<String, (String, String)> {
    // name -> (attributes, content)
    let mut out = HashMap::new();
    let mut rest = text;
    while let Some(i) = rest.find("<DataArray") {
        let r = &rest[i..];
        let close = r.find('>').unwrap();
        let attrs = &r[..close];
        let end = r.find("</DataArray>").unwrap();
        let body = &r[close + 1..end];
        let name = attrs
            .split("Name=\"")
            .nth(1)
            .and_then(|s| s.split('"').next())
            .unwrap()
            .to_string();
        out.insert(name, (attrs.to_string(), body.to_string()));
        rest = &r[end..];
    }
    out
}

fn nums<T: std::str::FromStr>(s: &str) -> Vec<T>
where
    T::Err: std::fmt::Debug,
{
    s.split_whitespace().map(|w| w.parse().unwrap()).collect()
}

fn attr(attrs: &str, key: &str) -> Option<String> {
    attrs
        .split(&format!("{key}=\""))
        .nth(1)
        .and_then(|s| s.split('"').next())
        .map(|s| s.to_string())
}

/// VTK XML unstructured grid with ASCII arrays.
pub fn read_vtu(text: &str) -> ReadMesh {
    assert!(text.contains("<VTKFile type=\"UnstructuredGrid\""));
    let piece = text.split("<Piece").nth(1).unwrap();
    let np: usize = attr(piece, "NumberOfPoints").unwrap().parse().unwrap();
    let nc: usize = attr(piece, "NumberOfCells").unwrap().parse().unwrap();
    let a = xml_arrays(text);
    assert_eq!(
        attr(&a["Points"].0, "NumberOfComponents").as_deref(),
        Some("3")
    );
    let p: Vec<f64> = nums(&a["Points"].1);
    assert_eq!(p.len(), 3 * np);
    let mut m = ReadMesh {
        points: p.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        ..Default::default()
    };
    let conn: Vec<usize> = nums(&a["connectivity"].1);
    let offs: Vec<usize> = nums(&a["offsets"].1);
    let types: Vec<u8> = nums(&a["types"].1);
    assert_eq!(offs.len(), nc);
    assert_eq!(types.len(), nc);
    if types.iter().all(|&t| t == 7) {
        let mut s = 0;
        for &e in &offs {
            m.faces.push(conn[s..e].to_vec());
            s = e;
        }
        assert_eq!(s, conn.len());
    } else {
        assert!(types.iter().all(|&t| t == 42));
        let faces: Vec<usize> = nums(&a["faces"].1);
        let foffs: Vec<usize> = nums(&a["faceoffsets"].1);
        let mut s = 0;
        let mut cs = 0;
        for (c, &e) in foffs.iter().enumerate() {
            let st = &faces[s..e];
            let nf = st[0];
            let mut i = 1;
            let mut cf = Vec::new();
            let mut pts = std::collections::BTreeSet::new();
            for _ in 0..nf {
                let k = st[i];
                let f: Vec<usize> = st[i + 1..i + 1 + k].to_vec();
                pts.extend(f.iter().copied());
                cf.push(m.faces.len());
                m.faces.push(f);
                i += 1 + k;
            }
            assert_eq!(i, st.len());
            // connectivity = the cell's distinct points
            let cc: std::collections::BTreeSet<usize> = conn[cs..offs[c]].iter().copied().collect();
            assert_eq!(cc.len(), offs[c] - cs, "connectivity has duplicates");
            assert_eq!(cc, pts, "connectivity = points of the faces");
            cs = offs[c];
            m.cells.push(cf);
            s = e;
        }
    }
    let cd = text.split("<CellData").nth(1).unwrap();
    for (name, (_attrs, body)) in xml_arrays(cd) {
        let v: Vec<f64> = nums(&body);
        assert_eq!(v.len(), nc);
        m.data.insert(name, v);
    }
    m
}

/// A PLY property: (name, type, list count type).
type Prop = (String, String, Option<String>);

/// PLY, ASCII or binary little-endian, any scalar property types the spec allows.
pub fn read_ply(bytes: &[u8]) -> ReadMesh {
    let hdr_end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .expect("end_header")
        + 11;
    let header = std::str::from_utf8(&bytes[..hdr_end]).unwrap();
    let mut lines = header.lines();
    assert_eq!(lines.next(), Some("ply"));
    let mut format = "";
    // elements: (name, count, props: (name, type, list count type))
    let mut elems: Vec<(String, usize, Vec<Prop>)> = Vec::new();
    for l in lines {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.first().copied() {
            Some("format") => {
                format = if w[1] == "ascii" {
                    "ascii"
                } else {
                    assert_eq!(w[1], "binary_little_endian");
                    "ble"
                };
                assert_eq!(w[2], "1.0");
            }
            Some("element") => elems.push((w[1].into(), w[2].parse().unwrap(), vec![])),
            Some("property") => {
                let e = elems.last_mut().unwrap();
                if w[1] == "list" {
                    e.2.push((w[4].into(), w[3].into(), Some(w[2].into())));
                } else {
                    e.2.push((w[2].into(), w[1].into(), None));
                }
            }
            _ => {}
        }
    }
    let body = &bytes[hdr_end..];
    let ascii_text = if format == "ascii" {
        std::str::from_utf8(body).unwrap().to_string()
    } else {
        String::new()
    };
    let mut tok = ascii_text.split_whitespace();
    let mut pos = 0usize;
    let mut scalar = |ty: &str| -> f64 {
        if format == "ascii" {
            return tok.next().unwrap().parse().unwrap();
        }
        let size = match ty {
            "char" | "uchar" | "int8" | "uint8" => 1,
            "short" | "ushort" | "int16" | "uint16" => 2,
            "int" | "uint" | "float" | "int32" | "uint32" | "float32" => 4,
            "double" | "float64" => 8,
            _ => panic!("type {ty}"),
        };
        let b = &body[pos..pos + size];
        pos += size;
        match ty {
            "char" | "int8" => b[0] as i8 as f64,
            "uchar" | "uint8" => b[0] as f64,
            "short" | "int16" => i16::from_le_bytes([b[0], b[1]]) as f64,
            "ushort" | "uint16" => u16::from_le_bytes([b[0], b[1]]) as f64,
            "int" | "int32" => i32::from_le_bytes(b.try_into().unwrap()) as f64,
            "uint" | "uint32" => u32::from_le_bytes(b.try_into().unwrap()) as f64,
            "float" | "float32" => f32::from_le_bytes(b.try_into().unwrap()) as f64,
            _ => f64::from_le_bytes(b.try_into().unwrap()),
        }
    };
    let mut m = ReadMesh::default();
    for (name, count, props) in &elems {
        for _ in 0..*count {
            let mut xyz = [0.0; 3];
            for (pn, ty, list) in props {
                if let Some(ct) = list {
                    let k = scalar(ct) as usize;
                    let v: Vec<usize> = (0..k).map(|_| scalar(ty) as usize).collect();
                    assert_eq!(pn, "vertex_indices");
                    m.faces.push(v);
                } else {
                    let v = scalar(ty);
                    match (name.as_str(), pn.as_str()) {
                        ("vertex", "x") => xyz[0] = v,
                        ("vertex", "y") => xyz[1] = v,
                        ("vertex", "z") => xyz[2] = v,
                        _ => m.data.entry(pn.clone()).or_default().push(v),
                    }
                }
            }
            if name == "vertex" {
                m.points.push(xyz);
            }
        }
    }
    if format == "ascii" {
        assert!(tok.next().is_none(), "trailing data");
    } else {
        assert_eq!(pos, body.len(), "trailing bytes");
    }
    m
}

/// Wavefront OBJ: v, f (1-based, also v/vt/vn forms), g.
pub fn read_obj(text: &str) -> ReadMesh {
    let mut m = ReadMesh::default();
    for l in text.lines() {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.first().copied() {
            Some("v") => m.points.push([
                w[1].parse().unwrap(),
                w[2].parse().unwrap(),
                w[3].parse().unwrap(),
            ]),
            Some("f") => {
                let f: Vec<usize> = w[1..]
                    .iter()
                    .map(|s| s.split('/').next().unwrap().parse::<usize>().unwrap() - 1)
                    .collect();
                if let Some(g) = m.groups.last_mut() {
                    g.1.push(m.faces.len());
                }
                m.faces.push(f);
            }
            Some("g") => m.groups.push((w[1].to_string(), vec![])),
            _ => {}
        }
    }
    m
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Volume of a closed polyhedron from its (outward CCW) faces by the divergence theorem:
/// V = (1/6) Σ over fan triangles (a−o)·((b−o)×(c−o)), o = the first point of the first face.
pub fn polyhedron_volume(points: &[[f64; 3]], faces: &[&[usize]]) -> f64 {
    let o = points[faces[0][0]];
    let mut v = 0.0;
    for f in faces {
        let a = sub(&points[f[0]], &o);
        for k in 1..f.len() - 1 {
            let b = sub(&points[f[k]], &o);
            let c = sub(&points[f[k + 1]], &o);
            v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0]);
        }
    }
    v / 6.0
}

/// Checks that the faces form a closed, consistently oriented surface: every directed edge once
/// and its reverse once. Returns (V, E, F) of the surface.
pub fn closed_surface(faces: &[Vec<usize>]) -> Result<(usize, usize, usize), String> {
    let mut dir: HashMap<(usize, usize), usize> = HashMap::new();
    let mut verts = std::collections::HashSet::new();
    for f in faces {
        for k in 0..f.len() {
            let e = (f[k], f[(k + 1) % f.len()]);
            verts.insert(f[k]);
            *dir.entry(e).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &dir {
        if n != 1 {
            return Err(format!("directed edge ({a},{b}) used {n} times"));
        }
        if dir.get(&(b, a)) != Some(&1) {
            return Err(format!("edge ({a},{b}) has no reverse"));
        }
    }
    Ok((verts.len(), dir.len() / 2, faces.len()))
}

/// Turns a VTK XML file with appended data (raw or `vtkZLibDataCompressor`, UInt64 headers,
/// little-endian) into the equivalent ASCII XML text, decoding each `format="appended"` array
/// at its `offset` after the `_` of `<AppendedData encoding="raw">` (VTK file-format spec).
/// ASCII files pass through unchanged.
pub fn vtk_xml_to_ascii(bytes: &[u8]) -> String {
    let Some(app) = find(bytes, b"<AppendedData") else {
        return String::from_utf8(bytes.to_vec()).unwrap();
    };
    let head = std::str::from_utf8(&bytes[..app]).unwrap();
    let us = app + find(&bytes[app..], b"_").unwrap() + 1;
    let data = &bytes[us..];
    let zlib = head.contains("compressor=\"vtkZLibDataCompressor\"");
    assert!(head.contains("header_type=\"UInt64\"") && head.contains("LittleEndian"));
    let u64_at = |b: &[u8], i: usize| u64::from_le_bytes(b[i..i + 8].try_into().unwrap());
    let decode = |off: usize| -> Vec<u8> {
        if !zlib {
            let n = u64_at(data, off) as usize;
            return data[off + 8..off + 8 + n].to_vec();
        }
        let nb = u64_at(data, off) as usize;
        let mut pos = off + 24 + 8 * nb;
        let mut out = Vec::new();
        for k in 0..nb {
            let cs = u64_at(data, off + 24 + 8 * k) as usize;
            let mut d = flate2::read::ZlibDecoder::new(&data[pos..pos + cs]);
            std::io::Read::read_to_end(&mut d, &mut out).unwrap();
            pos += cs;
        }
        let (bs, last) = (u64_at(data, off + 8), u64_at(data, off + 16));
        let want = if nb == 0 {
            0
        } else {
            (nb as u64 - 1) * bs + if last == 0 { bs } else { last }
        };
        assert_eq!(out.len() as u64, want, "zlib sizes");
        out
    };
    let mut out = String::new();
    let mut rest = head;
    while let Some(i) = rest.find("<DataArray") {
        out.push_str(&rest[..i]);
        let r = &rest[i..];
        let close = r.find("/>").unwrap();
        let attrs = &r[..close];
        assert!(attrs.contains("format=\"appended\""), "{attrs}");
        let off: usize = attr(attrs, "offset").unwrap().parse().unwrap();
        let ty = attr(attrs, "type").unwrap();
        let raw = decode(off);
        let vals: Vec<String> = match ty.as_str() {
            "Float64" => raw
                .chunks(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()).to_string())
                .collect(),
            "Int64" => raw
                .chunks(8)
                .map(|c| i64::from_le_bytes(c.try_into().unwrap()).to_string())
                .collect(),
            "Int32" => raw
                .chunks(4)
                .map(|c| i32::from_le_bytes(c.try_into().unwrap()).to_string())
                .collect(),
            "UInt64" => raw
                .chunks(8)
                .map(|c| u64::from_le_bytes(c.try_into().unwrap()).to_string())
                .collect(),
            "UInt8" | "String" => raw.iter().map(|b| b.to_string()).collect(),
            t => panic!("type {t}"),
        };
        let a = attrs.replace(
            &format!("format=\"appended\" offset=\"{off}\""),
            "format=\"ascii\"",
        );
        out.push_str(&format!("{a}>\n{}\n</DataArray>", vals.join(" ")));
        rest = &r[close + 2..];
    }
    out.push_str(rest);
    out.push_str("</VTKFile>\n");
    out
}

fn find(h: &[u8], n: &[u8]) -> Option<usize> {
    h.windows(n.len()).position(|w| w == n)
}

/// VTK XML PolyData (`.vtp`) with ASCII arrays: the polygons and their cell data.
pub fn read_vtp(text: &str) -> ReadMesh {
    assert!(text.contains("<VTKFile type=\"PolyData\""));
    let piece = text.split("<Piece").nth(1).unwrap();
    let np: usize = attr(piece, "NumberOfPoints").unwrap().parse().unwrap();
    let nf: usize = attr(piece, "NumberOfPolys").unwrap().parse().unwrap();
    let a = xml_arrays(piece);
    let p: Vec<f64> = nums(&a["Points"].1);
    assert_eq!(p.len(), 3 * np);
    let mut m = ReadMesh {
        points: p.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        ..Default::default()
    };
    let polys = piece.split("<Polys>").nth(1).unwrap();
    let pa = xml_arrays(polys.split("</Polys>").next().unwrap());
    let conn: Vec<usize> = nums(&pa["connectivity"].1);
    let offs: Vec<usize> = nums(&pa["offsets"].1);
    assert_eq!(offs.len(), nf);
    let mut s = 0;
    for &e in &offs {
        m.faces.push(conn[s..e].to_vec());
        s = e;
    }
    let cd = piece.split("<CellData").nth(1).unwrap();
    for (name, (_attrs, body)) in xml_arrays(cd) {
        let v: Vec<f64> = nums(&body);
        assert_eq!(v.len(), nf);
        m.data.insert(name, v);
    }
    m
}

/// The FieldData strings of a VTK XML file (ASCII form): name → text.
pub fn field_strings(text: &str) -> HashMap<String, String> {
    let Some(fd) = text.split("<FieldData>").nth(1) else {
        return HashMap::new();
    };
    let fd = fd.split("</FieldData>").next().unwrap();
    xml_arrays(fd)
        .into_iter()
        .filter(|(_, (a, _))| a.contains("type=\"String\""))
        .map(|(k, (_, body))| {
            let b: Vec<u8> = nums(&body);
            let s = String::from_utf8(b.split(|&c| c == 0).next().unwrap().to_vec()).unwrap();
            (k, s)
        })
        .collect()
}
