//! Limits checked before a run allocates anything: overflow-safe counts (`1e5` accepted), the
//! memory a run needs against the memory it may use, and bounded options (threads, bins,
//! points).
//!
//! The memory limit is the smallest of: `--max-memory SIZE` when given (it replaces the
//! detected limit, e.g. to allow swap), else `MemAvailable` in `/proc/meminfo`, the cgroup's
//! `memory.max − memory.current`, and the address-space and data-size limits of
//! `/proc/self/limits` (`ulimit -v`, `ulimit -d`) less what the process already maps.

use anyhow::bail;

/// Largest number of seeds of a tessellation (seed ids are 32-bit).
pub const MAX_SEEDS: u64 = u32::MAX as u64;

/// Memory of the tessellation per seed (bytes): the neighbour grid (~34 B) and, while it is
/// built, the seed array (24 B) — measured peak 62.5 B/seed (`/usr/bin/time -v`, 1e6 and 4e6
/// Poisson seeds, summary path) — rounded up for allocator slack.
pub const BYTES_PER_SEED: u64 = 80;

/// Fixed memory of a run (bytes): binary, thread stacks and scratch tables, one chunk of cells
/// in flight.
pub const BASE_BYTES: u64 = 96 << 20;

/// Largest number of points of a model curve (`lf nz`, `lf completeness`, `lf nz-figure`).
pub const MAX_CURVE_POINTS: usize = 1_000_000;

/// Largest number of histogram bins (`stereology --bins`, `lf sample-nz --bins`, `fit --bins`).
pub const MAX_BINS: usize = 100_000;

/// Largest number of worker threads per core (`--threads` above this is capped).
pub const MAX_THREADS_PER_CORE: usize = 4;

/// Parses a count: digits, or a number in exponent notation that is a whole number (`1e5`,
/// `2.5e6`), at least `MIN`. Never overflows: values above `usize::MAX` are refused with the
/// limit in the message.
///
/// Used as a clap `value_parser` (`value_parser = count::<1>`).
pub fn count<const MIN: u64>(s: &str) -> Result<usize, String> {
    let v = parse_whole(s, MIN)?;
    usize::try_from(v).map_err(|_| format!("too large (at most {})", usize::MAX))
}

/// [`count`] as a `u64` (counts that are not array lengths, e.g. galaxies): `1e10` accepted,
/// at least `MIN`, at most `u64::MAX`.
pub fn count_u64<const MIN: u64>(s: &str) -> Result<u64, String> {
    parse_whole(s, MIN)
}

/// Parses an RNG seed: a whole number in 0 ..= 18446744073709551615.
pub fn rng_seed(s: &str) -> Result<u64, String> {
    parse_whole(s, 0)
}

fn parse_whole(s: &str, min: u64) -> Result<u64, String> {
    let t = s.trim();
    let need = if min == 0 {
        "must be a whole number ≥ 0".to_string()
    } else {
        format!("must be a whole number ≥ {min}")
    };
    if t.is_empty() {
        return Err(need);
    }
    if t.starts_with('-') {
        // "-0" is 0; every other negative number is below the minimum.
        if t.trim_start_matches('-').chars().all(|c| c == '0') && min == 0 {
            return Ok(0);
        }
        return Err(need);
    }
    let t = t.strip_prefix('+').unwrap_or(t);
    let v: u64 = if t.bytes().all(|b| b.is_ascii_digit()) {
        match t.parse::<u128>() {
            Ok(v) if v <= u64::MAX as u128 => v as u64,
            _ => return Err(format!("too large (at most {})", u64::MAX)),
        }
    } else {
        let f: f64 = t
            .parse()
            .map_err(|_| format!("'{}' is not a number; {need}", clip(t)))?;
        if f.is_nan() {
            return Err(need);
        }
        if !f.is_finite() {
            return Err(format!("too large (at most {})", u64::MAX));
        }
        if f.fract() != 0.0 {
            return Err(need);
        }
        // 2^53: above it an f64 no longer names one integer; 2^64 is out of range anyway.
        if f >= 18_446_744_073_709_551_616.0 {
            return Err(format!("too large (at most {})", u64::MAX));
        }
        if f > 9_007_199_254_740_992.0 {
            return Err(format!(
                "'{t}' is beyond the integers an exponent form names exactly: write it in digits"
            ));
        }
        f as u64
    };
    if v < min {
        return Err(need);
    }
    Ok(v)
}

/// At most 40 characters of user input, for messages.
pub fn clip(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push('…');
    }
    out
}

/// Parses a memory size: bytes, or a number with a suffix k, M, G or T (powers of 1024; "B" or
/// "iB" may follow: `8G`, `512MiB`, `1.5GB`).
pub fn size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let lower = t.to_ascii_lowercase();
    let body = lower
        .strip_suffix("ib")
        .or_else(|| lower.strip_suffix('b'))
        .unwrap_or(&lower);
    let (num, mult) = match body.chars().last() {
        Some('k') => (&body[..body.len() - 1], 1u64 << 10),
        Some('m') => (&body[..body.len() - 1], 1 << 20),
        Some('g') => (&body[..body.len() - 1], 1 << 30),
        Some('t') => (&body[..body.len() - 1], 1 << 40),
        _ => (body, 1),
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("'{}' is not a size (e.g. 8G, 512M, 1000000)", clip(t)))?;
    if !v.is_finite() || v <= 0.0 {
        return Err(format!("'{}': a size must be positive", clip(t)));
    }
    let b = v * mult as f64;
    if b >= u64::MAX as f64 {
        return Err(format!("'{}' is too large", clip(t)));
    }
    Ok(b as u64)
}

/// A byte count for messages, in powers of 1000: `120.0 GB`.
pub fn human(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e12 {
        format!("{:.1} TB", b / 1e12)
    } else if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else if b >= 1e3 {
        format!("{:.1} kB", b / 1e3)
    } else {
        format!("{b} B")
    }
}

/// The memory a run may use and where that number comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct MemoryLimit {
    /// Bytes.
    pub bytes: u64,
    /// Where the limit comes from (for the message).
    pub source: String,
}

fn read_kb(path: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    text.lines().find_map(|l| {
        let rest = l.strip_prefix(key)?;
        let v = rest.trim().trim_end_matches("kB").trim();
        v.parse::<u64>().ok().map(|k| k * 1024)
    })
}

fn read_u64(path: &str) -> Option<u64> {
    std::fs::read_to_string(path).ok()?.trim().parse().ok()
}

/// The soft limit of `name` in `/proc/self/limits` (e.g. "Max address space"), if finite.
fn rlimit(name: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let l = text.lines().find(|l| l.starts_with(name))?;
    l[name.len()..].split_whitespace().next()?.parse().ok()
}

/// The memory limit: `explicit` when given, else the smallest detected limit (see the module
/// docs). `None` when nothing can be detected (not Linux): then no check is made.
pub fn memory_limit(explicit: Option<u64>) -> Option<MemoryLimit> {
    if let Some(b) = explicit {
        return Some(MemoryLimit {
            bytes: b,
            source: "--max-memory".into(),
        });
    }
    let mut best: Option<MemoryLimit> = None;
    let mut take = |bytes: u64, source: &str| {
        if best.as_ref().is_none_or(|b| bytes < b.bytes) {
            best = Some(MemoryLimit {
                bytes,
                source: source.into(),
            });
        }
    };
    if let Some(b) = read_kb("/proc/meminfo", "MemAvailable:") {
        take(b, "available memory, MemAvailable in /proc/meminfo");
    }
    if let Some(max) = read_u64("/sys/fs/cgroup/memory.max") {
        let cur = read_u64("/sys/fs/cgroup/memory.current").unwrap_or(0);
        take(max.saturating_sub(cur), "the cgroup's memory.max");
    }
    let mapped = read_kb("/proc/self/status", "VmSize:").unwrap_or(0);
    if let Some(l) = rlimit("Max address space") {
        take(
            l.saturating_sub(mapped),
            "the address-space limit (ulimit -v)",
        );
    }
    if let Some(l) = rlimit("Max data size") {
        let data = read_kb("/proc/self/status", "VmData:").unwrap_or(0);
        take(l.saturating_sub(data), "the data-size limit (ulimit -d)");
    }
    best
}

/// What a run will allocate, summed from its parts (each with a description for the message).
#[derive(Clone, Debug, Default)]
pub struct MemoryNeed {
    parts: Vec<(u128, String)>,
}

impl MemoryNeed {
    /// A need of `bytes` (u128: products of counts never overflow) described by `what`.
    pub fn add(&mut self, bytes: u128, what: impl Into<String>) -> &mut Self {
        self.parts.push((bytes, what.into()));
        self
    }

    /// Total bytes (saturating at u64::MAX).
    pub fn total(&self) -> u64 {
        let t: u128 = self.parts.iter().map(|p| p.0).sum::<u128>() + BASE_BYTES as u128;
        u64::try_from(t).unwrap_or(u64::MAX)
    }

    /// The largest part's description.
    fn main_part(&self) -> &str {
        self.parts
            .iter()
            .max_by_key(|p| p.0)
            .map(|p| p.1.as_str())
            .unwrap_or("")
    }

    /// Refuses the run when it needs more than `limit` (no check without a limit).
    ///
    /// # Errors
    /// The need and the limit in one line.
    pub fn check(&self, limit: Option<&MemoryLimit>) -> anyhow::Result<()> {
        let Some(limit) = limit else {
            return Ok(());
        };
        let need = self.total();
        if need > limit.bytes {
            bail!(
                "this run needs about {} ({}) but the limit is {} ({}); use a smaller run{}",
                human(need),
                self.main_part(),
                human(limit.bytes),
                limit.source,
                if limit.source == "--max-memory" {
                    " or raise --max-memory"
                } else {
                    ", or give --max-memory SIZE to allow more (e.g. with swap)"
                }
            );
        }
        Ok(())
    }
}

/// The number of worker threads for `requested`: capped at [`MAX_THREADS_PER_CORE`] × cores,
/// with a warning to print when capped.
pub fn threads(requested: Option<usize>) -> (Option<usize>, Option<String>) {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    match requested {
        Some(t) if t > MAX_THREADS_PER_CORE * cores => {
            let cap = MAX_THREADS_PER_CORE * cores;
            (
                Some(cap),
                Some(format!(
                    "--threads {t} capped at {cap} ({MAX_THREADS_PER_CORE} × {cores} cores): more threads than that only add overhead"
                )),
            )
        }
        t => (t, None),
    }
}

/// Refuses `value` above `max` for option `flag`, naming both.
///
/// # Errors
/// `value > max`.
pub fn at_most(flag: &str, value: usize, max: usize, why: &str) -> anyhow::Result<()> {
    if value > max {
        bail!("{flag} {value}: at most {max} ({why})");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_accept_digits_and_whole_exponent_forms() {
        assert_eq!(count::<1>("100000"), Ok(100_000));
        assert_eq!(count::<1>("1e5"), Ok(100_000));
        assert_eq!(count::<1>("2.5e6"), Ok(2_500_000));
        assert_eq!(count::<0>("0"), Ok(0));
        assert_eq!(count::<1>("+7"), Ok(7));
    }

    #[test]
    fn counts_refuse_negative_fractional_and_overflowing_values() {
        assert!(count::<1>("-5").unwrap_err().contains("≥ 1"));
        assert!(count::<1>("0").unwrap_err().contains("≥ 1"));
        assert!(count::<2>("1").unwrap_err().contains("≥ 2"));
        assert!(count::<1>("1.5").unwrap_err().contains("whole"));
        assert!(count::<1>("18446744073709551616")
            .unwrap_err()
            .contains("too large"));
        assert_eq!(count::<1>("18446744073709551615"), Ok(usize::MAX));
        assert!(count::<1>("1e300").unwrap_err().contains("too large"));
        assert!(count::<1>("1e17").unwrap_err().contains("digits"));
        assert!(count::<1>("abc").unwrap_err().contains("not a number"));
        assert!(count::<1>("inf").unwrap_err().contains("too large"));
        assert!(count::<1>("nan").unwrap_err().contains("whole"));
        assert!(rng_seed("-1").unwrap_err().contains("≥ 0"));
    }

    #[test]
    fn sizes_use_binary_suffixes() {
        assert_eq!(size("8G"), Ok(8 << 30));
        assert_eq!(size("512MiB"), Ok(512 << 20));
        assert_eq!(size("1.5gb"), Ok(3 << 29));
        assert_eq!(size("1000"), Ok(1000));
        assert!(size("-1G").is_err());
        assert!(size("lots").is_err());
    }

    #[test]
    fn the_need_is_refused_above_the_limit_with_both_numbers() {
        let lim = MemoryLimit {
            bytes: 1 << 30,
            source: "--max-memory".into(),
        };
        let mut n = MemoryNeed::default();
        n.add(5_000_000_000u128 * 80, "5000000000 seeds");
        let e = n.check(Some(&lim)).unwrap_err().to_string();
        assert!(e.contains("400.1 GB") && e.contains("1.1 GB"), "{e}");
        assert!(MemoryNeed::default().check(Some(&lim)).is_ok());
        // Products far beyond u64 saturate instead of wrapping.
        let mut n = MemoryNeed::default();
        n.add(u64::MAX as u128 * 80, "many");
        assert_eq!(n.total(), u64::MAX);
    }

    #[test]
    fn threads_are_capped_with_a_message() {
        let (t, w) = threads(Some(20_000));
        assert!(t.unwrap() < 20_000 && w.unwrap().contains("capped"));
        assert_eq!(threads(Some(1)), (Some(1), None));
    }
}
