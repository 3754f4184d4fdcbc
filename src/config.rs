//! Tunable limits and default constants, in one place (voro++'s `config.hh`).
//!
//! Each constant's doc comment gives its unit.

/// Target mean number of seeds per block of the neighbour-search grid (seeds per block).
/// Smaller blocks make the shell search tighter; larger blocks cost fewer block visits.
pub const GRID_SEEDS_PER_BLOCK: f64 = 2.0;

/// Maximum number of blocks per axis of the neighbour-search grid (blocks).
pub const GRID_MAX_BLOCKS_PER_AXIS: usize = 1 << 10;

/// Number of cells computed in parallel before they are handed, in id order, to a visitor
/// (cells). Bounds the memory of streaming runs.
pub const STREAM_CHUNK: usize = 8192;

/// Cells clipped one after the other before any of them is sectioned, in a plane-section visit
/// of dual-form cells (cells): clipping and sectioning alternate per batch, not per cell, so
/// each phase's code stays in the instruction cache across the batch. The clipped cells'
/// polytopes are kept meanwhile (a few kB each, per thread). The output does not depend on it.
pub const SECTION_BATCH_CELLS: usize = 16;

/// Seeds sampled (evenly over the grid) to decide whether a filtered dual-form visit (plane
/// sections) tests its filter before clipping each cell (seeds).
pub const PRE_CLIP_PROBES: usize = 1024;

/// The radius a probed seed's cell is given by that decision, in mean seed spacings
/// `(V/n)^{1/3}` (dimensionless): below most cells' pre-clip bounds (about twice the cells'
/// radius), so the probes over-estimate the cells the test rejects.
pub const PRE_CLIP_PROBE_SPACINGS: f64 = 2.0;

/// The pre-clip test is run only when at least this fraction of the probed cells fail the
/// filter (dimensionless): it costs a few thousand instructions a cell (more with many planes,
/// and the grid's bounds on the first visit) against ~75,000 for the clipping it saves, and
/// cells it would reject are rejected after the clipping anyway (same output).
pub const PRE_CLIP_MIN_REJECTED: f64 = 1.0 / 16.0;

/// Memory of one window of an id-order visit of small per-cell products (the numbers of a cells
/// table), in bytes: the window's cells are computed in grid order and handed out in id order,
/// so a larger window touches the grid with more locality (random ids spread a window over the
/// whole grid), at this fixed cost whatever the number of seeds.
pub const ID_WINDOW_BYTES: usize = 64 << 20;

/// Smallest supported non-zero magnitude of an input coordinate or box bound (same unit as the
/// coordinates). The predicates evaluate polynomials of degree 5 in coordinate differences;
/// with |x| ≥ 1e-40 every exact intermediate is a multiple of (2^-52·1e-40)^5 ≈ 1e-280, above
/// the smallest normal double, so expansion arithmetic never underflows.
pub const MIN_COORDINATE_MAGNITUDE: f64 = 1e-40;

/// Largest supported magnitude of an input coordinate or box bound (same unit as the
/// coordinates). With |x| ≤ 1e50, (2·1e50)^5 ≈ 3e251 stays below the largest double.
pub const MAX_COORDINATE_MAGNITUDE: f64 = 1e50;

/// Default RNG seed of every random process when the user gives none (dimensionless).
pub const DEFAULT_RNG_SEED: u64 = 20_260_213;

/// Default amplify factor of the paper's guard box (dimensionless; the paper multiplies the
/// volume by it, see [`crate::cells::AmplifyOf`]).
pub const PAPER_AMPLIFY: f64 = 1.2;

/// Minimum number of cells of a run before a progress bar is shown (cells).
pub const PROGRESS_MIN_CELLS: usize = 200_000;

/// Default column refinement of the pair-count grid: columns are `rmax / PAIRCOUNT_REFINE`
/// wide in x and y (dimensionless). 3 examines ~1.55 candidates per pair found.
pub const PAIRCOUNT_REFINE: usize = 3;

/// Maximum number of grid columns per axis of the pair counter (columns).
pub const PAIRCOUNT_MAX_COLUMNS_PER_AXIS: usize = 4096;

/// Seeds of the paper's thick-face correlation experiment (Fig. "correlation": N_s = 12).
pub const CLUSTERING_PAPER_SEEDS: usize = 12;

/// Side of the paper's thick-face correlation box (Mpc; 96.24 Mpc with h = 0.623).
pub const CLUSTERING_PAPER_SIDE_MPC: f64 = 96.24;

/// Gaussian thickness σ of the paper's thick faces (Mpc).
pub const CLUSTERING_PAPER_SIGMA_MPC: f64 = 0.8;

/// The paper's fitted slope γ of ξ on thick faces (dimensionless).
pub const CLUSTERING_PAPER_GAMMA: f64 = 2.04;

/// The paper's fitted correlation length r_G on thick faces (Mpc).
pub const CLUSTERING_PAPER_R_G_MPC: f64 = 5.08;
