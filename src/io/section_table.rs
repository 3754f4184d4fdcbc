//! The tables of `vorocosm section` (plane sections, their polygon vertices, sphere sections)
//! and of `vorocosm stereology`: columns (names, dtypes, units, descriptions) and row encoders,
//! for any [`TableFormat`](super::table::TableFormat).
//!
//! | sections (planes) | dtype | unit | meaning |
//! |---|---|---|---|
//! | `plane` | uint32 | | plane index (order of `--plane`, or of the random triples) |
//! | `cell` | int64 | | seed id of the cell (input row, or the input's id column) |
//! | `area` | float64 | L² | polygon area |
//! | `perimeter` | float64 | L | polygon perimeter |
//! | `vertices` | uint32 | | polygon sides |
//! | `boundary` | uint32 | | 1: cut by the domain boundary, cell touching a wall, or in the amplify guard |
//!
//! | polygons | dtype | unit | meaning |
//! |---|---|---|---|
//! | `plane`, `cell` | uint32, int64 | | as above |
//! | `k` | uint32 | | vertex index along the polygon (counter-clockwise about the plane normal) |
//! | `x`, `y`, `z` | float64 | L | vertex position |
//!
//! | sections (spheres) | dtype | unit | meaning |
//! |---|---|---|---|
//! | `sphere` | uint32 | | sphere index |
//! | `cell` | int64 | | seed id |
//! | `solid_angle` | float64 | sr | solid angle of the cell's region about the centre |
//! | `area` | float64 | L² | region area R²Ω |
//! | `arcs` | uint32 | | boundary arcs |
//!
//! In CSV the rows are those of earlier versions (see [`super::table`] on number formatting).

use super::table::{Column, Dtype, Metadata, RowEncoder};
use crate::sections::plane::PolygonMeta;
use crate::sections::sphere::SphereRegion;

/// The input's id of seed `cell` (`ids`: from [`super::points::Points::ids`]).
pub fn seed_id(ids: Option<&[i64]>, cell: u32) -> i64 {
    ids.and_then(|v| v.get(cell as usize).copied())
        .unwrap_or(i64::from(cell))
}

fn count(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

fn cell_column() -> Column {
    Column::new("cell", Dtype::I64)
        .description("seed id of the cell (input row, or the input's id column)")
}

/// The columns of the plane-sections table.
pub fn plane_section_columns(meta: &Metadata) -> Vec<Column> {
    vec![
        Column::new("plane", Dtype::U32).description("plane index"),
        cell_column(),
        Column::new("area", Dtype::F64)
            .unit(meta.unit_area())
            .description("section polygon area"),
        Column::new("perimeter", Dtype::F64)
            .unit(meta.unit_length())
            .description("section polygon perimeter"),
        Column::new("vertices", Dtype::U32).description("polygon sides"),
        Column::new("boundary", Dtype::U32).description(
            "1: cut by the domain boundary, cell touching a wall, or in the amplify guard",
        ),
    ]
}

/// Encodes the row of one section polygon.
pub fn encode_plane_section(enc: &mut RowEncoder, p: &PolygonMeta, ids: Option<&[i64]>) {
    enc.u32(count(p.plane))
        .i64(seed_id(ids, p.cell))
        .f64(p.area)
        .f64(p.perimeter)
        .u32(count(p.n_sides))
        .u32(u32::from(p.boundary))
        .end_row();
}

/// The columns of the polygon-vertices table.
pub fn polygon_columns(meta: &Metadata) -> Vec<Column> {
    let l = meta.unit_length();
    vec![
        Column::new("plane", Dtype::U32).description("plane index"),
        cell_column(),
        Column::new("k", Dtype::U32).description("vertex index along the polygon"),
        Column::new("x", Dtype::F64)
            .unit(l.clone())
            .description("vertex x"),
        Column::new("y", Dtype::F64)
            .unit(l.clone())
            .description("vertex y"),
        Column::new("z", Dtype::F64).unit(l).description("vertex z"),
    ]
}

/// Encodes the vertex rows of one section polygon.
pub fn encode_polygon(
    enc: &mut RowEncoder,
    p: &PolygonMeta,
    verts: &[[f64; 3]],
    ids: Option<&[i64]>,
) {
    let id = seed_id(ids, p.cell);
    for (k, v) in verts.iter().enumerate() {
        enc.u32(count(p.plane))
            .i64(id)
            .u32(count(k))
            .f64(v[0])
            .f64(v[1])
            .f64(v[2])
            .end_row();
    }
}

/// The columns of the sphere-sections table.
pub fn sphere_section_columns(meta: &Metadata) -> Vec<Column> {
    vec![
        Column::new("sphere", Dtype::U32).description("sphere index"),
        cell_column(),
        Column::new("solid_angle", Dtype::F64)
            .unit("sr".to_string())
            .description("solid angle of the cell's region about the sphere centre"),
        Column::new("area", Dtype::F64)
            .unit(meta.unit_area())
            .description("region area R^2 Omega"),
        Column::new("arcs", Dtype::U32).description("boundary arcs of the region"),
    ]
}

/// Encodes the row of one sphere region.
pub fn encode_sphere_section(enc: &mut RowEncoder, r: &SphereRegion, ids: Option<&[i64]>) {
    enc.u32(count(r.sphere))
        .i64(seed_id(ids, r.cell))
        .f64(r.solid_angle)
        .f64(r.area)
        .u32(count(r.n_arcs()))
        .end_row();
}
