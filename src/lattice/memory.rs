//! Memory budgets: what each mode of the lattice method needs, and what the machine has.
//!
//! | mode | bytes |
//! |---|---|
//! | labeller (seed grid) | ~34 per seed |
//! | plane cut | 8 per pixel of the plane's rectangle (labels + union–find), ~`pixels²` |
//! | sphere cut | 4 per sphere pixel, ~`4πR²/δ²` |
//! | 3D scan (face pixels, voxel volumes, slices) | `(2·GROUP + 1)·4 + 5` per point of one layer, plus 8 per seed (voxel counts) |
//! | thick faces | 4 per lattice point (`pixels³`, the distance transform) plus a 3D scan |
//! | exact-face distances | ~40 per face of each cell met, 4 per seed |
//!
//! The paper's way — the whole `pixels³` label array — would need `4·pixels³` bytes (0.9 GB at
//! 600³); nothing here stores it.

use crate::error::{Error, Result};

/// Bytes of memory available to this process: `MemAvailable` of `/proc/meminfo` on Linux, else
/// `None`.
pub fn available_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    for line in s.lines() {
        if let Some(rest) = line.strip_prefix("MemAvailable:") {
            let kb: u64 = rest.trim().trim_end_matches("kB").trim().parse().ok()?;
            return Some(kb * 1024);
        }
    }
    None
}

/// The limit used when the caller gives none: 80 % of the available memory (or 8 GiB when it
/// cannot be read).
pub fn default_limit() -> u64 {
    available_bytes().map(|b| b / 10 * 8).unwrap_or(8 << 30)
}

/// Refuses a plan that needs more than `limit` bytes, saying how much it would need.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `what` when `need > limit`.
pub fn check(what: &str, need: u64, limit: u64) -> Result<()> {
    if need > limit {
        return Err(Error::param(
            "pixels",
            format!(
                "{what} would need {:.2} GB of memory, more than the {:.2} GB available (use fewer pixels)",
                need as f64 / 1e9,
                limit as f64 / 1e9
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn check_refuses_with_the_amount() {
        let e = super::check("a 3D scan", 3_000_000_000, 1_000_000_000).unwrap_err();
        assert!(e.to_string().contains("3.00 GB"), "{e}");
        assert!(super::check("x", 1, 2).is_ok());
    }
}
