//! A uniform grid over the keep-out cylinders, so that finding the cylinders near a short
//! segment costs the same whatever their number.

use super::Cylinder;

/// Cylinders per cell of a horizontal grid; a cylinder is listed in every cell its footprint
/// (centre plus or minus radius) overlaps.
#[derive(Debug, Clone, Default)]
pub struct CylinderIndex {
    x0: f64,
    y0: f64,
    inv_cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
}

impl CylinderIndex {
    /// Builds the index over `x` by `y` with cells of about `cell` metres.
    pub fn new(cylinders: &[Cylinder], x: [f64; 2], y: [f64; 2], cell: f64) -> Self {
        let cell = cell.max(1.0);
        let nx = (((x[1] - x[0]) / cell).ceil() as usize).clamp(1, 4096);
        let ny = (((y[1] - y[0]) / cell).ceil() as usize).clamp(1, 4096);
        let cell = ((x[1] - x[0]) / nx as f64)
            .max((y[1] - y[0]) / ny as f64)
            .max(1e-9);
        let mut idx = Self {
            x0: x[0],
            y0: y[0],
            inv_cell: 1.0 / cell,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
        };
        for (i, c) in cylinders.iter().enumerate() {
            let (i0, i1) = idx.span(c.center[0] - c.radius_m, c.center[0] + c.radius_m, true);
            let (j0, j1) = idx.span(c.center[1] - c.radius_m, c.center[1] + c.radius_m, false);
            for j in j0..=j1 {
                for k in i0..=i1 {
                    idx.cells[j * nx + k].push(i as u32);
                }
            }
        }
        idx
    }

    /// Cell range covering `[lo, hi]` along x (or y), clamped to the grid.
    #[inline]
    fn span(&self, lo: f64, hi: f64, along_x: bool) -> (usize, usize) {
        let (o, n) = if along_x {
            (self.x0, self.nx)
        } else {
            (self.y0, self.ny)
        };
        let f = |v: f64| (((v - o) * self.inv_cell).max(0.0) as usize).min(n - 1);
        (f(lo), f(hi))
    }

    /// Calls `f` once for each cylinder listed in a cell the horizontal bounding box of
    /// `a`-`b` touches, in increasing index order.
    #[inline]
    pub fn near(&self, a: [f64; 3], b: [f64; 3], mut f: impl FnMut(usize)) {
        let (i0, i1) = self.span(a[0].min(b[0]), a[0].max(b[0]), true);
        let (j0, j1) = self.span(a[1].min(b[1]), a[1].max(b[1]), false);
        if i0 == i1 && j0 == j1 {
            // The common case for a short segment: one cell, already sorted and unique.
            for &c in &self.cells[j0 * self.nx + i0] {
                f(c as usize);
            }
            return;
        }
        // A few cells: merge their lists on the stack, unless they are long.
        let mut buf = [0u32; 64];
        let mut len = 0;
        let mut spill: Vec<u32> = Vec::new();
        for j in j0..=j1 {
            for i in i0..=i1 {
                let cell = &self.cells[j * self.nx + i];
                if spill.is_empty() && len + cell.len() <= buf.len() {
                    buf[len..len + cell.len()].copy_from_slice(cell);
                    len += cell.len();
                } else {
                    if spill.is_empty() {
                        spill.extend_from_slice(&buf[..len]);
                    }
                    spill.extend_from_slice(cell);
                }
            }
        }
        let ids: &mut [u32] = if spill.is_empty() {
            &mut buf[..len]
        } else {
            &mut spill
        };
        ids.sort_unstable();
        let mut last = u32::MAX;
        for &c in ids.iter() {
            if c != last {
                f(c as usize);
                last = c;
            }
        }
    }
}
