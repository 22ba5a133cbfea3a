//! A digital elevation model: heights on a regular grid of nodes, read by bilinear
//! interpolation. This type holds data only; files are read by the `agripath-dem` crate.

/// Heights at the nodes of a regular grid in the local frame.
///
/// Node `(i, j)` (column `i` from the west, row `j` from the south) lies at
/// `(x0 + i dx, y0 + j dy)`; its height is `heights[j * cols + i]` in metres, NaN for a
/// void. Between nodes the terrain is the bilinear interpolation of the four corners, which
/// never exceeds the highest corner nor falls below the lowest.
#[derive(Debug, Clone, PartialEq)]
pub struct DemGrid {
    /// Nodes per row.
    pub cols: usize,
    /// Rows of nodes.
    pub rows: usize,
    /// Local x of the westmost column, metres.
    pub x0: f64,
    /// Local y of the southmost row, metres.
    pub y0: f64,
    /// Node spacing along x, metres (> 0).
    pub dx: f64,
    /// Node spacing along y, metres (> 0).
    pub dy: f64,
    /// Heights, row by row from the south, NaN for voids.
    pub heights: Vec<f32>,
    /// How far this grid's bilinear surface may be from the source it was resampled from,
    /// metres (0 for a grid read as it is); added to the height field's error bound.
    pub resample_error_m: f64,
}

impl DemGrid {
    /// Local x of the eastmost column.
    pub fn x1(&self) -> f64 {
        self.x0 + (self.cols.saturating_sub(1)) as f64 * self.dx
    }

    /// Local y of the northmost row.
    pub fn y1(&self) -> f64 {
        self.y0 + (self.rows.saturating_sub(1)) as f64 * self.dy
    }

    /// Whether the grid's shape is consistent (at least 2 x 2 nodes, positive spacing, one
    /// height per node).
    pub fn is_well_formed(&self) -> bool {
        self.cols >= 2
            && self.rows >= 2
            && self.dx.is_finite()
            && self.dx > 0.0
            && self.dy.is_finite()
            && self.dy > 0.0
            && self.x0.is_finite()
            && self.y0.is_finite()
            && self.heights.len() == self.cols * self.rows
    }

    /// Bilinear height at (x, y), clamped to the grid's edge outside; NaN over a void.
    pub fn height(&self, x: f64, y: f64) -> f64 {
        let fx = ((x - self.x0) / self.dx).clamp(0.0, (self.cols - 1) as f64);
        let fy = ((y - self.y0) / self.dy).clamp(0.0, (self.rows - 1) as f64);
        let i = (fx as usize).min(self.cols - 2);
        let j = (fy as usize).min(self.rows - 2);
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let at = |i: usize, j: usize| self.heights[j * self.cols + i] as f64;
        let a = at(i, j) + (at(i + 1, j) - at(i, j)) * tx;
        let b = at(i, j + 1) + (at(i + 1, j + 1) - at(i, j + 1)) * tx;
        a + (b - a) * ty
    }

    /// Replaces every void by the highest height of the grid (a cautious fill: nothing is
    /// planned through a void); returns how many were filled.
    pub fn fill_voids_with_highest(&mut self) -> usize {
        let top = self
            .heights
            .iter()
            .copied()
            .filter(|h| h.is_finite())
            .fold(f32::MIN, f32::max);
        let mut n = 0;
        for h in &mut self.heights {
            if !h.is_finite() {
                *h = top;
                n += 1;
            }
        }
        n
    }

    /// Number of void nodes in the cells that cover `x` by `y`.
    pub fn voids_in(&self, x: [f64; 2], y: [f64; 2]) -> usize {
        let col = |v: f64| ((v - self.x0) / self.dx).clamp(0.0, (self.cols - 1) as f64);
        let row = |v: f64| ((v - self.y0) / self.dy).clamp(0.0, (self.rows - 1) as f64);
        let (i0, i1) = (col(x[0]).floor() as usize, col(x[1]).ceil() as usize);
        let (j0, j1) = (row(y[0]).floor() as usize, row(y[1]).ceil() as usize);
        let mut n = 0;
        for j in j0..=j1.min(self.rows - 1) {
            for i in i0..=i1.min(self.cols - 1) {
                if !self.heights[j * self.cols + i].is_finite() {
                    n += 1;
                }
            }
        }
        n
    }
}
