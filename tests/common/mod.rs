//! Helpers shared by integration tests (`mod common;`).

/// A deterministic shuffle (xorshift from `seed`) of the ids `0..n`, with every `step`-th id
/// repeated once.
pub fn shuffled(n: u32, step: usize, seed: u64) -> Vec<u32> {
    let mut v: Vec<u32> = (0..n).collect();
    v.extend((0..n).step_by(step));
    let mut x = seed;
    for i in (1..v.len()).rev() {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        v.swap(i, (x % (i as u64 + 1)) as usize);
    }
    v
}
