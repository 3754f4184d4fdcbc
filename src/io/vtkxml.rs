//! VTK XML writers with binary data: `.vtu` unstructured grids (one `VTK_POLYHEDRON` per cell,
//! or `VTK_POLYGON` faces) and `.vtp` PolyData (the face polygons), with the data arrays
//! appended raw (little-endian, UInt64 size headers) or zlib-compressed
//! (`vtkZLibDataCompressor`, 32 kB blocks), or ASCII. The run's [`Metadata`] is written as
//! `FieldData` (strings as VTK `String` arrays, numbers as one-tuple arrays).
//!
//! Cell data as in [`super::vtk`]: polyhedra `seed_id`, `volume`, `surface_area`, `n_faces`;
//! faces `cell`, `neighbor`, `area`.
//!
//! Raw arrays are streamed from the mesh twice (once to size them, once to write); compressed
//! arrays are compressed one at a time into memory (their sizes go in the XML before the data).

use super::mesh::Mesh;
use super::table::{MetaValue, Metadata};
use super::vtk::{VTK_POLYGON, VTK_POLYHEDRON};
use std::io::{Result, Write};

/// How the data arrays are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VtkEncoding {
    /// Text inside each `DataArray` (largest, human-readable).
    Ascii,
    /// Appended raw binary (`<AppendedData encoding="raw">`).
    Binary,
    /// Appended binary, zlib-compressed blocks.
    Zlib,
}

/// The XML dataset written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VtkXmlKind {
    /// `UnstructuredGrid` (`.vtu`).
    UnstructuredGrid,
    /// `PolyData` (`.vtp`): the mesh's face polygons.
    PolyData,
}

/// Uncompressed block size of zlib-compressed arrays.
const ZLIB_BLOCK: usize = 1 << 15;

/// Emits an array's values to a sink, in order (callable more than once).
type Emit<'a> = Box<dyn Fn(&mut dyn FnMut(Val)) + 'a>;

/// A data array: VTK type, name, components, and a function that emits its values as
/// little-endian bytes (binary) or as text tokens (ASCII).
struct Array<'a> {
    ty: &'static str,
    name: String,
    ncomp: usize,
    emit: Emit<'a>,
}

#[derive(Clone, Copy)]
enum Val {
    F64(f64),
    I64(i64),
    /// Indices and ids, written as `Int32` when [`Ints`] says they fit.
    Idx(i64),
    U8(u8),
}

/// Whether the index arrays are written as `Int32` (every value below 2³¹) or `Int64`.
#[derive(Clone, Copy)]
struct Ints(bool);

impl Val {
    fn le(self, out: &mut Vec<u8>, ints: Ints) {
        match self {
            Val::F64(x) => out.extend_from_slice(&x.to_le_bytes()),
            Val::I64(x) => out.extend_from_slice(&x.to_le_bytes()),
            Val::Idx(x) if ints.0 => out.extend_from_slice(&(x as i32).to_le_bytes()),
            Val::Idx(x) => out.extend_from_slice(&x.to_le_bytes()),
            Val::U8(x) => out.push(x),
        }
    }
    fn size(self, ints: Ints) -> u64 {
        match self {
            Val::F64(_) | Val::I64(_) => 8,
            Val::Idx(_) => {
                if ints.0 {
                    4
                } else {
                    8
                }
            }
            Val::U8(_) => 1,
        }
    }
    fn text(self, out: &mut Vec<u8>) {
        match self {
            Val::F64(x) => super::table::push_f64(out, x),
            Val::I64(x) | Val::Idx(x) => out.extend_from_slice(x.to_string().as_bytes()),
            Val::U8(x) => out.extend_from_slice(x.to_string().as_bytes()),
        }
    }
}

fn bytes_of(a: &Array, ints: Ints) -> Vec<u8> {
    let mut out = Vec::new();
    (a.emit)(&mut |v| v.le(&mut out, ints));
    out
}

fn len_of(a: &Array, ints: Ints) -> u64 {
    let mut n = 0u64;
    (a.emit)(&mut |v| n += v.size(ints));
    n
}

/// zlib-compresses `data` in blocks: the VTK header (UInt64 count, block size, last partial
/// block size, compressed sizes) followed by the blocks.
fn zlib_blocks(data: &[u8]) -> Result<Vec<u8>> {
    use flate2::write::ZlibEncoder;
    let blocks: Vec<Vec<u8>> = data
        .chunks(ZLIB_BLOCK)
        .map(|c| {
            let mut e = ZlibEncoder::new(Vec::new(), flate2::Compression::default());
            e.write_all(c)?;
            e.finish()
        })
        .collect::<Result<_>>()?;
    let mut out = Vec::new();
    for h in [
        blocks.len() as u64,
        ZLIB_BLOCK as u64,
        (data.len() % ZLIB_BLOCK) as u64,
    ] {
        out.extend_from_slice(&h.to_le_bytes());
    }
    for b in &blocks {
        out.extend_from_slice(&(b.len() as u64).to_le_bytes());
    }
    for b in &blocks {
        out.extend_from_slice(b);
    }
    Ok(out)
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes arrays inline (ASCII) or as appended references; returns the appended payloads.
struct Writer<'w, W: Write> {
    w: &'w mut W,
    enc: VtkEncoding,
    ints: Ints,
    offset: u64,
    /// Appended payloads in order (raw: arrays to stream again; zlib: compressed bytes).
    pending: Vec<Pending>,
}

enum Pending {
    Raw(u64, usize),
    Bytes(Vec<u8>),
}

impl<W: Write> Writer<'_, W> {
    fn array(&mut self, a: &Array, indent: &str, tuples: Option<usize>, idx: usize) -> Result<()> {
        let comp = if a.ncomp > 1 {
            format!(" NumberOfComponents=\"{}\"", a.ncomp)
        } else {
            String::new()
        };
        let nt = tuples
            .map(|n| format!(" NumberOfTuples=\"{n}\""))
            .unwrap_or_default();
        let ty = match a.ty {
            "Idx" if self.ints.0 => "Int32",
            "Idx" => "Int64",
            t => t,
        };
        let head = format!(
            "{indent}<DataArray type=\"{ty}\" Name=\"{}\"{comp}{nt}",
            xml_escape(&a.name)
        );
        match self.enc {
            VtkEncoding::Ascii => {
                writeln!(self.w, "{head} format=\"ascii\">")?;
                let mut line = Vec::with_capacity(1 << 16);
                let mut n = 0usize;
                let mut err = Ok(());
                let w = &mut *self.w;
                (a.emit)(&mut |v| {
                    if n > 0 {
                        line.push(if n.is_multiple_of(9) { b'\n' } else { b' ' });
                    }
                    v.text(&mut line);
                    n += 1;
                    if line.len() > 1 << 15 && err.is_ok() {
                        err = w.write_all(&line);
                        line.clear();
                    }
                });
                err?;
                if n > 0 {
                    line.push(b'\n');
                }
                self.w.write_all(&line)?;
                writeln!(self.w, "{indent}</DataArray>")
            }
            VtkEncoding::Binary => {
                let len = len_of(a, self.ints);
                writeln!(
                    self.w,
                    "{head} format=\"appended\" offset=\"{}\"/>",
                    self.offset
                )?;
                self.offset += 8 + len;
                self.pending.push(Pending::Raw(len, idx));
                Ok(())
            }
            VtkEncoding::Zlib => {
                let z = zlib_blocks(&bytes_of(a, self.ints))?;
                writeln!(
                    self.w,
                    "{head} format=\"appended\" offset=\"{}\"/>",
                    self.offset
                )?;
                self.offset += z.len() as u64;
                self.pending.push(Pending::Bytes(z));
                Ok(())
            }
        }
    }
}

fn field_arrays(meta: &Metadata) -> Vec<Array<'static>> {
    let mut v = Vec::new();
    for (k, val) in meta.entries() {
        let a = match val {
            MetaValue::Str(s) => Array {
                ty: "String",
                name: k,
                ncomp: 1,
                emit: Box::new(move |f| {
                    for b in s.bytes() {
                        f(Val::U8(b));
                    }
                    f(Val::U8(0));
                }),
            },
            MetaValue::Bool(b) => Array {
                ty: "UInt8",
                name: k,
                ncomp: 1,
                emit: Box::new(move |f| f(Val::U8(u8::from(b)))),
            },
            MetaValue::Int(i) => Array {
                ty: "Int64",
                name: k,
                ncomp: 1,
                emit: Box::new(move |f| f(Val::I64(i))),
            },
            MetaValue::UInt(u) => Array {
                ty: "UInt64",
                name: k,
                ncomp: 1,
                emit: Box::new(move |f| f(Val::I64(u as i64))),
            },
            MetaValue::Float(x) => Array {
                ty: "Float64",
                name: k,
                ncomp: 1,
                emit: Box::new(move |f| f(Val::F64(x))),
            },
            MetaValue::Vec3(p) => Array {
                ty: "Float64",
                name: k,
                ncomp: 3,
                emit: Box::new(move |f| {
                    for x in p {
                        f(Val::F64(x));
                    }
                }),
            },
        };
        v.push(a);
    }
    v
}

/// Writes `m` as VTK XML (`kind`) with data arrays in `enc`, and `meta` as FieldData.
///
/// In `UnstructuredGrid` polyhedra mode each selected cell is one `VTK_POLYHEDRON`
/// (`faces`/`faceoffsets`, read by VTK ≥ 5.8 and ParaView); in face mode each face is a
/// `VTK_POLYGON`. `PolyData` writes the face polygons in either mode (in polyhedra mode a face
/// shared by two selected cells appears once per cell, like PLY).
///
/// # Errors
/// Write failures.
pub fn write_vtk_xml<W: Write>(
    w: &mut W,
    m: &Mesh,
    kind: VtkXmlKind,
    enc: VtkEncoding,
    meta: &Metadata,
) -> Result<()> {
    let polyhedra = kind == VtkXmlKind::UnstructuredGrid && !m.faces_only;
    let nf = m.n_faces();
    let nc = if polyhedra { m.cells.len() } else { nf };
    let (ty, tag) = match kind {
        VtkXmlKind::UnstructuredGrid => ("UnstructuredGrid", "UnstructuredGrid"),
        VtkXmlKind::PolyData => ("PolyData", "PolyData"),
    };
    let compressor = if enc == VtkEncoding::Zlib {
        " compressor=\"vtkZLibDataCompressor\""
    } else {
        ""
    };
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"{ty}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"{compressor}>"
    )?;
    writeln!(
        w,
        "<!-- {} exact Voronoi {}{} -->",
        xml_escape(&meta.version),
        if m.faces_only { "faces" } else { "cells" },
        if m.periodic { ", periodic" } else { "" }
    )?;
    writeln!(w, "  <{tag}>")?;
    // Index arrays hold point indices (< 2³¹, checked by the caller), ids, and offsets into the
    // face stream: Int32 unless the stream is longer than 2³¹ − 1.
    let stream: usize = if polyhedra {
        m.cells.len() + m.n_faces() + m.face_verts.len()
    } else {
        m.face_verts.len()
    };
    let ints = Ints(stream < i32::MAX as usize && m.points.len() < i32::MAX as usize);
    let mut wr = Writer {
        w,
        enc,
        ints,
        offset: 0,
        pending: Vec::new(),
    };
    // All arrays in document order (raw appended arrays are streamed again at the end).
    let mut arrays: Vec<Array> = Vec::new();
    let fields = field_arrays(meta);
    writeln!(wr.w, "    <FieldData>")?;
    for a in fields {
        let i = arrays.len();
        arrays.push(a);
        wr.array(&arrays[i], "      ", Some(1), i)?;
    }
    writeln!(wr.w, "    </FieldData>")?;
    match kind {
        VtkXmlKind::UnstructuredGrid => writeln!(
            wr.w,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{nc}\">",
            m.points.len()
        )?,
        VtkXmlKind::PolyData => writeln!(
            wr.w,
            "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{nf}\">",
            m.points.len()
        )?,
    }
    writeln!(wr.w, "      <Points>")?;
    let pts = Array {
        ty: "Float64",
        name: "Points".into(),
        ncomp: 3,
        emit: Box::new(|f| {
            for p in &m.points {
                for &x in p {
                    f(Val::F64(x));
                }
            }
        }),
    };
    {
        let i = arrays.len();
        arrays.push(pts);
        wr.array(&arrays[i], "        ", None, i)?;
    }
    writeln!(wr.w, "      </Points>")?;
    let mut cell_arrays: Vec<Array> = Vec::new();
    if polyhedra {
        cell_arrays.push(Array {
            ty: "Idx",
            name: "connectivity".into(),
            ncomp: 1,
            emit: Box::new(|f| {
                let mut seen = vec![u32::MAX; m.points.len()];
                for c in 0..m.cells.len() {
                    for p in m.cell_points(c, &mut seen) {
                        f(Val::Idx(i64::from(p)));
                    }
                }
            }),
        });
        cell_arrays.push(Array {
            ty: "Idx",
            name: "offsets".into(),
            ncomp: 1,
            emit: Box::new(|f| {
                let mut seen = vec![u32::MAX; m.points.len()];
                let mut acc = 0i64;
                for c in 0..m.cells.len() {
                    acc += m.cell_points(c, &mut seen).len() as i64;
                    f(Val::Idx(acc));
                }
            }),
        });
        cell_arrays.push(Array {
            ty: "UInt8",
            name: "types".into(),
            ncomp: 1,
            emit: Box::new(|f| {
                for _ in 0..m.cells.len() {
                    f(Val::U8(VTK_POLYHEDRON));
                }
            }),
        });
        cell_arrays.push(Array {
            ty: "Idx",
            name: "faces".into(),
            ncomp: 1,
            emit: Box::new(|f| {
                for c in 0..m.cells.len() {
                    let r = m.cell_faces(c);
                    f(Val::Idx(r.len() as i64));
                    for fi in r {
                        let l = m.face(fi);
                        f(Val::Idx(l.len() as i64));
                        for &p in l {
                            f(Val::Idx(i64::from(p)));
                        }
                    }
                }
            }),
        });
        cell_arrays.push(Array {
            ty: "Idx",
            name: "faceoffsets".into(),
            ncomp: 1,
            emit: Box::new(|f| {
                let mut acc = 0i64;
                for c in 0..m.cells.len() {
                    acc += 1 + m
                        .cell_faces(c)
                        .map(|fi| 1 + m.face(fi).len() as i64)
                        .sum::<i64>();
                    f(Val::Idx(acc));
                }
            }),
        });
    } else {
        cell_arrays.push(Array {
            ty: "Idx",
            name: "connectivity".into(),
            ncomp: 1,
            emit: Box::new(|f| {
                for &p in &m.face_verts {
                    f(Val::Idx(i64::from(p)));
                }
            }),
        });
        cell_arrays.push(Array {
            ty: "Idx",
            name: "offsets".into(),
            ncomp: 1,
            emit: Box::new(|f| {
                for &s in &m.face_start[1..] {
                    f(Val::Idx(i64::from(s)));
                }
            }),
        });
        if kind == VtkXmlKind::UnstructuredGrid {
            cell_arrays.push(Array {
                ty: "UInt8",
                name: "types".into(),
                ncomp: 1,
                emit: Box::new(|f| {
                    for _ in 0..nf {
                        f(Val::U8(VTK_POLYGON));
                    }
                }),
            });
        }
    }
    let section = match kind {
        VtkXmlKind::UnstructuredGrid => "Cells",
        VtkXmlKind::PolyData => "Polys",
    };
    writeln!(wr.w, "      <{section}>")?;
    for a in cell_arrays {
        let i = arrays.len();
        arrays.push(a);
        wr.array(&arrays[i], "        ", None, i)?;
    }
    writeln!(wr.w, "      </{section}>")?;
    let mut data: Vec<Array> = Vec::new();
    let scalars = if polyhedra { "seed_id" } else { "cell" };
    if polyhedra {
        data.push(Array {
            ty: "Idx",
            name: "seed_id".into(),
            ncomp: 1,
            emit: Box::new(|f| m.cells.iter().for_each(|c| f(Val::Idx(i64::from(c.id))))),
        });
        data.push(Array {
            ty: "Float64",
            name: "volume".into(),
            ncomp: 1,
            emit: Box::new(|f| m.cells.iter().for_each(|c| f(Val::F64(c.volume)))),
        });
        data.push(Array {
            ty: "Float64",
            name: "surface_area".into(),
            ncomp: 1,
            emit: Box::new(|f| m.cells.iter().for_each(|c| f(Val::F64(c.area)))),
        });
        data.push(Array {
            ty: "Idx",
            name: "n_faces".into(),
            ncomp: 1,
            emit: Box::new(|f| {
                m.cells
                    .iter()
                    .for_each(|c| f(Val::Idx(i64::from(c.n_faces))))
            }),
        });
    } else {
        data.push(Array {
            ty: "Idx",
            name: "cell".into(),
            ncomp: 1,
            emit: Box::new(|f| m.face_cell.iter().for_each(|&c| f(Val::Idx(i64::from(c))))),
        });
        data.push(Array {
            ty: "Idx",
            name: "neighbor".into(),
            ncomp: 1,
            emit: Box::new(|f| m.face_neighbor.iter().for_each(|&c| f(Val::Idx(c)))),
        });
        data.push(Array {
            ty: "Float64",
            name: "area".into(),
            ncomp: 1,
            emit: Box::new(|f| m.face_area.iter().for_each(|&a| f(Val::F64(a)))),
        });
    }
    writeln!(wr.w, "      <CellData Scalars=\"{scalars}\">")?;
    for a in data {
        let i = arrays.len();
        arrays.push(a);
        wr.array(&arrays[i], "        ", None, i)?;
    }
    writeln!(wr.w, "      </CellData>")?;
    writeln!(wr.w, "    </Piece>")?;
    writeln!(wr.w, "  </{tag}>")?;
    if enc != VtkEncoding::Ascii {
        wr.w.write_all(b"  <AppendedData encoding=\"raw\">\n   _")?;
        let pending = std::mem::take(&mut wr.pending);
        let mut buf = Vec::with_capacity(1 << 16);
        for p in pending {
            match p {
                Pending::Bytes(b) => wr.w.write_all(&b)?,
                Pending::Raw(len, i) => {
                    wr.w.write_all(&len.to_le_bytes())?;
                    let mut err = Ok(());
                    let w = &mut *wr.w;
                    (arrays[i].emit)(&mut |v| {
                        v.le(&mut buf, ints);
                        if buf.len() >= 1 << 16 && err.is_ok() {
                            err = w.write_all(&buf);
                            buf.clear();
                        }
                    });
                    err?;
                    wr.w.write_all(&buf)?;
                    buf.clear();
                }
            }
        }
        wr.w.write_all(b"\n  </AppendedData>\n")?;
    }
    writeln!(wr.w, "</VTKFile>")
}
