//! The cells and faces tables of `vorocosm cells`: their columns (names, dtypes, units,
//! descriptions) and row encoders, for any [`TableFormat`](super::table::TableFormat).
//!
//! | cells column | dtype | unit | meaning |
//! |---|---|---|---|
//! | `id` | int64 | | seed id (input row, or the input's id column) |
//! | `x`, `y`, `z` | float64 | L | seed position |
//! | `volume` | float64 | L³ | cell volume |
//! | `area` | float64 | L² | cell surface area |
//! | `faces`, `vertices`, `edges` | uint32 | | numbers of faces, vertices, edges (V − E + F = 2) |
//!
//! | faces column | dtype | unit | meaning |
//! |---|---|---|---|
//! | `cell` | int64 | | id of the cell the face belongs to |
//! | `neighbor` | int64 | | id of the cell across the face, or a wall −1 … −6 (x0, x1, y0, y1, z0, z1) |
//! | `area` | float64 | L² | face area |
//! | `vertices` | uint32 | | vertices of the face polygon |
//! | `nx`, `ny`, `nz` | float64 | | outward unit normal |
//!
//! L is [`Metadata::length_unit`]. In CSV the rows are byte-identical to the tables of earlier
//! versions for values in [1e-5, 1e16) (see [`super::table`] on number formatting).
//!
//! ```
//! use vorocosm::prelude::*;
//! use vorocosm::io::cell_table::{cell_columns, encode_cell};
//! use vorocosm::io::table::{Metadata, TableWriter};
//! let d = Domain::cube(1.0);
//! let t = Tessellation::new(SeedSet::poisson(20, &d.bounds, 1).unwrap(), d).unwrap();
//! let meta = Metadata::new().domain(&d).rng_seed(1).length_unit("Mpc/h");
//! let path = std::env::temp_dir().join(format!("vorocosm-doc-cells-{}.fits", std::process::id()));
//! let mut w = TableWriter::create(&path, None, &cell_columns(&meta), &meta).unwrap();
//! let mut enc = w.encoder();
//! for c in t.cells() {
//!     encode_cell(&mut enc, &c.unwrap(), None);
//! }
//! w.write_encoded(&mut enc).unwrap();
//! assert_eq!(w.finish().unwrap(), 20);
//! # std::fs::remove_file(&path).unwrap();
//! ```

use super::table::{put_f64, put_i64, Column, Dtype, Metadata, RowEncoder};
use crate::cells::stats::CellNumbers;
use crate::cells::Cell;
use crate::geom::Vec3;

/// The columns of the cells table.
pub fn cell_columns(meta: &Metadata) -> Vec<Column> {
    let l = meta.unit_length();
    vec![
        Column::new("id", Dtype::I64).description("seed id (input row, or the input's id column)"),
        Column::new("x", Dtype::F64)
            .unit(l.clone())
            .description("seed x"),
        Column::new("y", Dtype::F64)
            .unit(l.clone())
            .description("seed y"),
        Column::new("z", Dtype::F64).unit(l).description("seed z"),
        Column::new("volume", Dtype::F64)
            .unit(meta.unit_volume())
            .description("cell volume"),
        Column::new("area", Dtype::F64)
            .unit(meta.unit_area())
            .description("cell surface area"),
        Column::new("faces", Dtype::U32).description("number of faces"),
        Column::new("vertices", Dtype::U32).description("number of vertices"),
        Column::new("edges", Dtype::U32).description("number of edges"),
    ]
}

/// The columns of the faces table.
pub fn face_columns(meta: &Metadata) -> Vec<Column> {
    vec![
        Column::new("cell", Dtype::I64).description("id of the cell the face belongs to"),
        Column::new("neighbor", Dtype::I64).description(
            "id of the cell across the face, or a wall: -1..-6 = x0, x1, y0, y1, z0, z1",
        ),
        Column::new("area", Dtype::F64)
            .unit(meta.unit_area())
            .description("face area"),
        Column::new("vertices", Dtype::U32).description("number of vertices of the face"),
        Column::new("nx", Dtype::F64).description("outward unit normal, x"),
        Column::new("ny", Dtype::F64).description("outward unit normal, y"),
        Column::new("nz", Dtype::F64).description("outward unit normal, z"),
    ]
}

fn id_of(ids: Option<&[i64]>, seed: u32) -> i64 {
    match ids {
        Some(v) => v.get(seed as usize).copied().unwrap_or(i64::from(seed)),
        None => i64::from(seed),
    }
}

fn count(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// Encodes the row of `c` (ids: the input's id of each seed, `None` for row numbers), with the
/// full cell's own volume and area.
pub fn encode_cell(enc: &mut RowEncoder, c: &Cell, ids: Option<&[i64]>) {
    enc.i64(id_of(ids, c.id))
        .f64(c.seed[0])
        .f64(c.seed[1])
        .f64(c.seed[2])
        .f64(c.volume)
        .f64(c.area)
        .u32(count(c.n_faces()))
        .u32(count(c.n_vertices()))
        .u32(count(c.n_edges))
        .end_row();
}

/// Encodes the row of the cell of seed `id` at `seed` from its numbers (what `vorocosm cells
/// --out` writes: [`crate::cells::Tessellation::visit_seed_numbers`], or
/// [`crate::cells::Tessellation::visit_with_numbers`] beside the faces table; ids as in
/// [`encode_cell`]).
pub fn encode_cell_numbers(
    enc: &mut RowEncoder,
    id: u32,
    seed: &Vec3,
    n: &CellNumbers,
    ids: Option<&[i64]>,
) {
    let me = id_of(ids, id);
    // Text tables: the row assembled in a fixed array and appended whole, the same bytes as the
    // per-value path below (which checks each value's column).
    let text = enc.text_rows(&CELL_DTYPES, 1, |d, buf| {
        let mut row = [0u8; CELL_ROW_MAX];
        let mut at = put_i64(&mut row, 0, me);
        for x in [seed[0], seed[1], seed[2], n.volume, n.area] {
            row[at] = d;
            at = put_f64(&mut row, at + 1, x);
        }
        for k in [n.faces, n.vertices, n.edges] {
            row[at] = d;
            at = put_i64(&mut row, at + 1, i64::from(k));
        }
        row[at] = b'\n';
        buf.extend_from_slice(&row[..at + 1]);
    });
    if !text {
        encode_cell_numbers_by_value(enc, me, seed, n);
    }
}

/// [`encode_cell_numbers`]'s per-value path (every encoder; each value checked against its
/// column).
fn encode_cell_numbers_by_value(enc: &mut RowEncoder, me: i64, seed: &Vec3, n: &CellNumbers) {
    enc.i64(me)
        .f64(seed[0])
        .f64(seed[1])
        .f64(seed[2])
        .f64(n.volume)
        .f64(n.area)
        .u32(n.faces)
        .u32(n.vertices)
        .u32(n.edges)
        .end_row();
}

/// The dtypes of [`cell_columns`].
const CELL_DTYPES: [Dtype; 9] = [
    Dtype::I64,
    Dtype::F64,
    Dtype::F64,
    Dtype::F64,
    Dtype::F64,
    Dtype::F64,
    Dtype::U32,
    Dtype::U32,
    Dtype::U32,
];

/// The longest text cell row: an `i64` (20 bytes), five floats (24 each), three `u32` (10
/// each), eight delimiters and the line end.
const CELL_ROW_MAX: usize = 20 + 5 * 24 + 3 * 10 + 9;

/// The dtypes of [`face_columns`].
const FACE_DTYPES: [Dtype; 7] = [
    Dtype::I64,
    Dtype::I64,
    Dtype::F64,
    Dtype::U32,
    Dtype::F64,
    Dtype::F64,
    Dtype::F64,
];

/// The longest text face row: two `i64` (20 bytes each), a `u32` (10), four floats (24 each),
/// six delimiters and the line end.
const FACE_ROW_MAX: usize = 2 * 20 + 10 + 4 * 24 + 7;

/// One row of the faces table before encoding: the values [`encode_faces`] writes for a face,
/// the neighbour as in the cell (a seed, or a wall −1 … −6; not yet mapped to the input's ids).
/// Compact (48 bytes), for visitors that encode their rows later than they finish the cell
/// (`vorocosm cells --faces` encodes windows of cells in parallel batches).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceRow {
    /// Neighbour seed, or wall −1 … −6.
    pub neighbor: i64,
    /// Face area.
    pub area: f64,
    /// Number of vertices of the face.
    pub vertices: u32,
    /// Outward unit normal.
    pub normal: Vec3,
}

/// The face rows of `c`, appended to `out`.
pub fn push_face_rows(out: &mut Vec<FaceRow>, c: &Cell) {
    out.extend(c.faces.iter().enumerate().map(|(i, f)| FaceRow {
        neighbor: f.neighbor,
        area: f.area,
        vertices: count(c.face_vertices(i).len()),
        normal: f.normal,
    }));
}

/// Encodes the face rows of `c` (ids as in [`encode_cell`]; walls stay −1 … −6).
pub fn encode_faces(enc: &mut RowEncoder, c: &Cell, ids: Option<&[i64]>) {
    encode_rows_by(enc, c.id, c.faces.len(), ids, |i| FaceRow {
        neighbor: c.faces[i].neighbor,
        area: c.faces[i].area,
        vertices: count(c.face_vertices(i).len()),
        normal: c.faces[i].normal,
    });
}

/// Encodes `rows`, the face rows of the cell of seed `id` ([`push_face_rows`]): the bytes of
/// [`encode_faces`] on that cell.
pub fn encode_face_rows(enc: &mut RowEncoder, id: u32, rows: &[FaceRow], ids: Option<&[i64]>) {
    encode_rows_by(enc, id, rows.len(), ids, |i| rows[i]);
}

/// The `n` face rows `row(0..n)` of the cell of seed `id`, encoded.
#[inline(always)]
fn encode_rows_by(
    enc: &mut RowEncoder,
    id: u32,
    n: usize,
    ids: Option<&[i64]>,
    row_of: impl Fn(usize) -> FaceRow,
) {
    let me = id_of(ids, id);
    // Text tables: the rows written straight into the encoder's buffer, the same bytes as the
    // per-value path below (which checks each value's column). Each row is assembled in a
    // fixed array (the cell's id formatted once) and appended whole.
    let text = enc.text_rows(&FACE_DTYPES, n as u64, |d, buf| {
        buf.reserve(n * 128);
        let mut row = [0u8; FACE_ROW_MAX];
        let head = put_i64(&mut row, 0, me);
        row[head] = d;
        for i in 0..n {
            let f = row_of(i);
            let mut at = put_i64(&mut row, head + 1, neighbor_id(ids, f.neighbor));
            row[at] = d;
            at = put_f64(&mut row, at + 1, f.area);
            row[at] = d;
            at = put_i64(&mut row, at + 1, i64::from(f.vertices));
            for x in f.normal {
                row[at] = d;
                at = put_f64(&mut row, at + 1, x);
            }
            row[at] = b'\n';
            buf.extend_from_slice(&row[..at + 1]);
        }
    });
    if !text {
        for i in 0..n {
            let f = row_of(i);
            enc.i64(me)
                .i64(neighbor_id(ids, f.neighbor))
                .f64(f.area)
                .u32(f.vertices)
                .f64(f.normal[0])
                .f64(f.normal[1])
                .f64(f.normal[2])
                .end_row();
        }
    }
}

/// The id written for a face's neighbour: a seed through `ids`, a wall (< 0) as it is.
fn neighbor_id(ids: Option<&[i64]>, nb: i64) -> i64 {
    match u32::try_from(nb) {
        Ok(s) => id_of(ids, s),
        Err(_) => nb,
    }
}

/// [`encode_faces`]'s per-value path (every encoder; each value checked against its column),
/// written out: the reference of the unit tests.
#[cfg(test)]
fn encode_faces_by_value(enc: &mut RowEncoder, c: &Cell, ids: Option<&[i64]>) {
    let me = id_of(ids, c.id);
    for (i, f) in c.faces.iter().enumerate() {
        enc.i64(me)
            .i64(neighbor_id(ids, f.neighbor))
            .f64(f.area)
            .u32(count(c.face_vertices(i).len()))
            .f64(f.normal[0])
            .f64(f.normal[1])
            .f64(f.normal[2])
            .end_row();
    }
}

/// A CSV row encoder for `columns` outside a writer (for [`super::csv::write_cell_row`]).
pub(crate) fn csv_encoder(columns: &[Column]) -> RowEncoder {
    RowEncoder::standalone_csv(columns)
}

/// The bytes encoded so far.
pub(crate) fn encoded_bytes(enc: &RowEncoder) -> &[u8] {
    enc.bytes()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cells::Face;

    #[test]
    fn face_dtypes_are_the_face_columns() {
        let d: Vec<Dtype> = face_columns(&Metadata::default())
            .iter()
            .map(|c| c.dtype)
            .collect();
        assert_eq!(d, FACE_DTYPES);
    }

    #[test]
    fn cell_dtypes_are_the_cell_columns() {
        let d: Vec<Dtype> = cell_columns(&Metadata::default())
            .iter()
            .map(|c| c.dtype)
            .collect();
        assert_eq!(d, CELL_DTYPES);
    }

    /// The text fast path of `encode_cell_numbers` writes the bytes of the per-value encoder,
    /// on the longest values (24-byte floats, 20-byte ids, 10-byte counts) and special ones,
    /// CSV and space-delimited; a binary encoder takes the per-value path.
    #[test]
    fn cell_rows_are_the_per_value_rows() {
        let vals = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            1e-300,
            5e-324,
            1e22,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -f64::MIN_POSITIVE,
            -f64::MAX,
            0.577_350_269_189_625_8,
        ];
        let counts = [0, 1, 9, 10, 4_000_000_000, u32::MAX];
        let mut ids: Vec<i64> = (0..10).map(|k| 1000 + k).collect();
        ids[3] = i64::MIN;
        ids[4] = i64::MAX;
        let cols = cell_columns(&Metadata::default());
        for ids in [None, Some(&ids[..])] {
            for delim in [b',', b' '] {
                let mut fast = RowEncoder::standalone_text(&cols, delim);
                let mut slow = RowEncoder::standalone_text(&cols, delim);
                for r in 0..vals.len() {
                    let seed = [
                        vals[r],
                        vals[(r + 1) % vals.len()],
                        vals[(r + 2) % vals.len()],
                    ];
                    let n = CellNumbers {
                        volume: vals[(r + 3) % vals.len()],
                        area: vals[(r + 4) % vals.len()],
                        faces: counts[r % counts.len()],
                        vertices: counts[(r + 1) % counts.len()],
                        edges: counts[(r + 2) % counts.len()],
                        touches_wall: r % 2 == 0,
                    };
                    let id = [0, 3, 4, 7, 11, u32::MAX][r % 6];
                    encode_cell_numbers(&mut fast, id, &seed, &n, ids);
                    encode_cell_numbers_by_value(&mut slow, id_of(ids, id), &seed, &n);
                }
                assert_eq!(
                    String::from_utf8_lossy(fast.bytes()),
                    String::from_utf8_lossy(slow.bytes())
                );
                assert_eq!(fast.rows(), slow.rows());
                assert_eq!(fast.rows(), vals.len() as u64);
            }
        }
    }

    /// The text fast path of `encode_faces` writes the bytes of the per-value encoder.
    #[test]
    fn face_rows_are_the_per_value_rows() {
        let vals = [
            0.0,
            -0.0,
            1.0,
            -3.0,
            0.1,
            -1.0 / 3.0,
            1e-7,
            2.5e20,
            1e16,
            123456.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            0.577_350_269_189_625_8,
            // The longest forms (24 bytes).
            -f64::MIN_POSITIVE,
            -f64::MAX,
        ];
        let mut c = Cell {
            id: 7,
            ..Cell::default()
        };
        c.face_start.push(0);
        for (i, &x) in vals.iter().enumerate() {
            let nb = [-6, -1, 0, 3, 4_000_000_000][i % 5];
            c.faces.push(Face {
                neighbor: nb,
                shift: [0; 3],
                area: x,
                normal: [vals[(i + 1) % vals.len()], vals[(i + 5) % vals.len()], -x],
            });
            c.face_verts.extend(std::iter::repeat_n(0, 3 + i));
            c.face_start.push(c.face_verts.len() as u32);
        }
        let mut ids: Vec<i64> = (0..10).map(|k| 1000 + k).collect();
        // The longest integers (20 bytes), as the cell's id and as neighbours.
        ids[7] = i64::MIN;
        ids[3] = i64::MIN + 1;
        ids[4] = i64::MAX;
        for ids in [None, Some(&ids[..])] {
            for delim in [b',', b' '] {
                let cols = face_columns(&Metadata::default());
                let mut fast = RowEncoder::standalone_csv(&cols);
                let mut slow = RowEncoder::standalone_csv(&cols);
                if delim == b' ' {
                    fast = RowEncoder::standalone_text(&cols, b' ');
                    slow = RowEncoder::standalone_text(&cols, b' ');
                }
                encode_faces(&mut fast, &c, ids);
                encode_faces_by_value(&mut slow, &c, ids);
                assert_eq!(
                    String::from_utf8_lossy(fast.bytes()),
                    String::from_utf8_lossy(slow.bytes())
                );
                assert_eq!(fast.rows(), slow.rows());
                // The rows kept for later encoding give the same bytes.
                let mut rows = Vec::new();
                push_face_rows(&mut rows, &c);
                let mut later = RowEncoder::standalone_text(&cols, delim);
                encode_face_rows(&mut later, c.id, &rows, ids);
                assert_eq!(later.bytes(), fast.bytes());
                assert_eq!(later.rows(), fast.rows());
            }
        }
    }
}
