//! Streaming statistics of cells (the `--summary` of `vorocosm cells`).

use super::Cell;

/// Neumaier-compensated sum (deterministic for a fixed order of additions).
#[derive(Clone, Copy, Debug, Default)]
pub struct KahanSum {
    s: f64,
    c: f64,
}

impl KahanSum {
    /// Adds `x`.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.s + x;
        if self.s.abs() >= x.abs() {
            self.c += (self.s - t) + x;
        } else {
            self.c += (x - t) + self.s;
        }
        self.s = t;
    }

    /// The sum.
    pub fn value(&self) -> f64 {
        self.s + self.c
    }
}

/// The per-cell numbers the summary needs (small, so cells need not be kept).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CellNumbers {
    /// Volume.
    pub volume: f64,
    /// Surface area.
    pub area: f64,
    /// Faces.
    pub faces: u32,
    /// Vertices.
    pub vertices: u32,
    /// Edges.
    pub edges: u32,
    /// Touches a wall.
    pub touches_wall: bool,
}

impl From<&Cell> for CellNumbers {
    fn from(c: &Cell) -> Self {
        CellNumbers {
            volume: c.volume,
            area: c.area,
            faces: c.n_faces() as u32,
            vertices: c.n_vertices() as u32,
            edges: c.n_edges as u32,
            touches_wall: c.touches_wall,
        }
    }
}

/// Accumulates cell statistics in the order cells are added.
#[derive(Clone, Debug, Default)]
pub struct CellStats {
    n: u64,
    vol: KahanSum,
    vol2: KahanSum,
    area: KahanSum,
    faces: u64,
    faces2: u64,
    vertices: u64,
    edges: u64,
    wall_cells: u64,
}

/// The summary of a set of cells.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct CellSummary {
    /// Number of cells.
    pub cells: u64,
    /// Σ volume.
    pub volume_sum: f64,
    /// Mean volume.
    pub mean_volume: f64,
    /// Variance of the volume (population).
    pub var_volume: f64,
    /// Variance of volume / mean volume.
    pub var_volume_normalized: f64,
    /// Mean number of faces.
    pub mean_faces: f64,
    /// Variance of the number of faces.
    pub var_faces: f64,
    /// Mean number of vertices.
    pub mean_vertices: f64,
    /// Mean number of edges.
    pub mean_edges: f64,
    /// Mean surface area.
    pub mean_area: f64,
    /// Cells with at least one wall face.
    pub wall_cells: u64,
}

impl CellStats {
    /// Adds one cell.
    pub fn add(&mut self, c: &CellNumbers) {
        self.n += 1;
        self.vol.add(c.volume);
        self.vol2.add(c.volume * c.volume);
        self.area.add(c.area);
        self.faces += c.faces as u64;
        self.faces2 += (c.faces as u64) * (c.faces as u64);
        self.vertices += c.vertices as u64;
        self.edges += c.edges as u64;
        self.wall_cells += c.touches_wall as u64;
    }

    /// The summary.
    pub fn summary(&self) -> CellSummary {
        let n = self.n.max(1) as f64;
        let mv = self.vol.value() / n;
        let var = (self.vol2.value() / n - mv * mv).max(0.0);
        let mf = self.faces as f64 / n;
        CellSummary {
            cells: self.n,
            volume_sum: self.vol.value(),
            mean_volume: mv,
            var_volume: var,
            var_volume_normalized: if mv > 0.0 { var / (mv * mv) } else { 0.0 },
            mean_faces: mf,
            var_faces: (self.faces2 as f64 / n - mf * mf).max(0.0),
            mean_vertices: self.vertices as f64 / n,
            mean_edges: self.edges as f64 / n,
            mean_area: self.area.value() / n,
            wall_cells: self.wall_cells,
        }
    }
}
