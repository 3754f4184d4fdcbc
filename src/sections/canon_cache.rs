//! A small per-thread cache of canonical vertex positions across cells (crate-internal).
//!
//! A vertex of the tessellation belongs to four cells and a crossed edge to three, so plane
//! sections of dual-form cells ([`super::plane`]) need the canonical position of the same vertex
//! several times, in cells that are close in the visit order (grid order: neighbours along the
//! fastest axes come a few cells apart). The canonical position is a function of the vertex's
//! key alone (`finish::canonical_of`: computed in the frame of the key's smallest seed, from the
//! key's generators), so a cached value is the same bits as a recomputed one.
//!
//! [`CanonCache`] is direct-mapped on a hash of the packed key (`finish::PKey`'s four words); a
//! slot holds the whole key, so a collision only evicts. It belongs to one visit (one tessellation): the owner
//! id checked on every access clears it when another visit uses the thread.

use crate::error::Result;
use crate::geom::Vec3;

/// Number of slots (a power of two): 16384 × 80 bytes = 1.3 MB per thread (hit rate on the
/// 123-plane run: 2¹² 44 %, 2¹⁴ 50 %, 2¹⁶ 61 %).
const SLOTS_LOG2: u32 = 14;

/// One cached entry: the key (all zero: empty, no packed key is zero) and its value.
#[derive(Clone, Copy, Debug)]
struct Slot {
    key: [u64; 4],
    val: (Vec3, Vec3),
}

const EMPTY: Slot = Slot {
    key: [0; 4],
    val: ([0.0; 3], [0.0; 3]),
};

/// A direct-mapped cache from packed vertex keys to a pair of vectors (the canonical position
/// and its frame seed's coordinates), owned by one visit at a time.
#[derive(Debug, Default)]
pub(crate) struct CanonCache {
    slots: Vec<Slot>,
    /// The visit the slots belong to (0: none).
    owner: u64,
}

impl CanonCache {
    /// The value of `key` for visit `owner` (non-zero): the cached one, or `f()` stored and
    /// returned. `f` must be a function of the key alone within one visit.
    ///
    /// # Errors
    /// Those of `f` (nothing is stored then).
    #[inline]
    pub(crate) fn get_or_compute(
        &mut self,
        owner: u64,
        key: &[u64; 4],
        f: impl FnOnce() -> Result<(Vec3, Vec3)>,
    ) -> Result<(Vec3, Vec3)> {
        if self.owner != owner || self.slots.is_empty() {
            self.slots.clear();
            self.slots.resize(1 << SLOTS_LOG2, EMPTY);
            self.owner = owner;
        }
        let k = key;
        let h = (k[0] ^ k[1].rotate_left(16) ^ k[2].rotate_left(32) ^ k[3].rotate_left(48))
            .wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let slot = &mut self.slots[(h >> (64 - SLOTS_LOG2)) as usize];
        if slot.key == *key {
            #[cfg(test)]
            {
                let v = f()?;
                let bits = |x: &(Vec3, Vec3)| [x.0, x.1].map(|v| v.map(f64::to_bits));
                assert_eq!(
                    bits(&v),
                    bits(&slot.val),
                    "cached canonical position differs"
                );
            }
            return Ok(slot.val);
        }
        let v = f()?;
        *slot = Slot { key: *key, val: v };
        Ok(v)
    }
}

/// A fresh non-zero visit id (for [`CanonCache::get_or_compute`]).
pub(crate) fn new_owner() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}
