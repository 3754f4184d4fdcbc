//! Independent oracles for the exact predicates: Shewchuk's adaptive predicates (`robust`, a
//! dev-dependency) as signs. Shared by the unit tests of `geom::predicates`
//! (`#[path]` module), `tests/predicates.rs` and `benches/cells.rs`.
//!
//! `robust::orient3d(a,b,c,d) > 0` when `d` lies *below* the plane of `a,b,c` (those three
//! counter-clockwise seen from above).
#![allow(dead_code)] // each user takes a subset

/// Sign of `robust::orient3d(a, b, c, d)` (exact; Shewchuk's convention: `d` above the CCW
/// triangle `a, b, c` gives −1).
pub fn orient3d_sign(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> i8 {
    let c3 = |p: [f64; 3]| robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    let v = robust::orient3d(c3(a), c3(b), c3(c), c3(d));
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// Sign of `robust::insphere(a, b, c, d, e)` multiplied by the sign of `orient3d(a,b,c,d)`:
/// +1 when `e` is strictly inside the sphere through `a, b, c, d`, 0 when on it.
pub fn insphere_sign(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], e: [f64; 3]) -> i8 {
    let c3 = |p: [f64; 3]| robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    let v = robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e));
    let s = if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    };
    s * orient3d_sign(a, b, c, d)
}
