//! Terrain: Gaussian mountains (eq. 8) and the precomputed height field the cost model reads.

use serde::{Deserialize, Serialize};

/// One Gaussian mountain of eq. 8: `h exp(-((x - x_i)/xs_i)^2 - ((y - y_i)/ys_i)^2)`.
///
/// The paper prints `h(i)` outside the sum; it is a per-mountain height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mountain {
    /// `[x_i, y_i]`, metres.
    pub center: [f64; 2],
    /// Peak height `h_i` above the base, metres.
    pub height_m: f64,
    /// `[xs_i, ys_i]`: the spreads ("reduction rates") along x and y, metres.
    pub spread_m: [f64; 2],
}

impl Mountain {
    /// This mountain's contribution at (x, y).
    #[inline]
    pub fn height(&self, x: f64, y: f64) -> f64 {
        let u = (x - self.center[0]) / self.spread_m[0];
        let v = (y - self.center[1]) / self.spread_m[1];
        self.height_m * (-(u * u) - v * v).exp()
    }
}

/// The exact analytic terrain: `base + sum of mountains` (eq. 8).
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyticTerrain {
    base: f64,
    mountains: Vec<Mountain>,
}

impl AnalyticTerrain {
    /// A terrain of base elevation `base` (metres) and the given mountains.
    pub fn new(base: f64, mountains: Vec<Mountain>) -> Self {
        Self { base, mountains }
    }

    /// The base elevation.
    pub fn base(&self) -> f64 {
        self.base
    }

    /// The mountains.
    pub fn mountains(&self) -> &[Mountain] {
        &self.mountains
    }

    /// Exact terrain height at (x, y), eq. 8.
    pub fn height(&self, x: f64, y: f64) -> f64 {
        self.base + self.mountains.iter().map(|m| m.height(x, y)).sum::<f64>()
    }

    /// Upper bounds of `|d2z/dx2|` and `|d2z/dy2|`: `sum of 2 |h_i| / xs_i^2` and likewise
    /// with `ys_i` (the largest of `|(4u^2 - 2) e^(-u^2)|` is 2, at u = 0).
    pub fn axis_curvature_bounds(&self) -> (f64, f64) {
        self.mountains.iter().fold((0.0, 0.0), |(a, b), m| {
            let h = 2.0 * m.height_m.abs();
            (
                a + h / (m.spread_m[0] * m.spread_m[0]),
                b + h / (m.spread_m[1] * m.spread_m[1]),
            )
        })
    }

    /// An upper bound K on the second derivative of the height along any horizontal
    /// direction: `sum of 2 |h_i| / min(xs_i, ys_i)^2` (derivation in `docs/cost.md`).
    ///
    /// Between two points a horizontal distance `d` apart, the terrain differs from the
    /// straight line between its end heights by at most `K d^2 / 8`.
    pub fn curvature_bound(&self) -> f64 {
        self.mountains
            .iter()
            .map(|m| {
                let s = m.spread_m[0].min(m.spread_m[1]);
                2.0 * m.height_m.abs() / (s * s)
            })
            .sum()
    }
}

/// The ground: analytic mountains (eq. 8) over an optional elevation model; the two add up.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    analytic: AnalyticTerrain,
    dem: Option<std::sync::Arc<super::DemGrid>>,
}

impl Terrain {
    /// Analytic mountains plus, if given, a DEM.
    pub fn new(analytic: AnalyticTerrain, dem: Option<std::sync::Arc<super::DemGrid>>) -> Self {
        Self { analytic, dem }
    }

    /// The analytic part.
    pub fn analytic(&self) -> &AnalyticTerrain {
        &self.analytic
    }

    /// The elevation model, if any.
    pub fn dem(&self) -> Option<&super::DemGrid> {
        self.dem.as_deref()
    }

    /// The shared handle of the elevation model, if any.
    pub fn dem_arc(&self) -> Option<&std::sync::Arc<super::DemGrid>> {
        self.dem.as_ref()
    }

    /// Exact terrain height at (x, y): eq. 8 plus the DEM's bilinear height.
    pub fn height(&self, x: f64, y: f64) -> f64 {
        self.analytic.height(x, y) + self.dem.as_ref().map_or(0.0, |d| d.height(x, y))
    }
}

/// Below this contribution (metres) a mountain is left out of a height-field cell; the
/// amount left out is counted in the field's error bound.
const CULL_M: f64 = 1e-6;

/// Nodes per bucket side of the index of mountains by where they reach (the tile size, so
/// that a tile's first columns share a bucket).
const BUCKET: usize = TILE;

/// Cells per tile side of the [`HeightField`] layout.
const TILE: usize = 32;
/// Nodes per tile side: a tile stores its cells' far edges too, so the four corners of any
/// cell lie in one tile.
const TILE_NODES: usize = TILE + 1;

/// A regular grid of terrain heights read by bilinear interpolation.
///
/// Heights are stored in tiles of 32 x 32 cells (about one memory page each) rather than
/// row by row: a path crosses few tiles, so evaluating it touches few pages.
///
/// Built from an [`AnalyticTerrain`], it carries `error_bound`: for every (x, y) inside the
/// grid, `|field.height(x, y) - terrain.height(x, y)| <= error_bound`. Outside the grid the
/// height of the nearest edge is returned and the bound does not hold; the cost model treats
/// samples outside the planning space as violations, so this never decides feasibility.
#[derive(Debug, Clone)]
pub struct HeightField {
    x0: f64,
    y0: f64,
    inv_dx: f64,
    inv_dy: f64,
    nx: usize,
    ny: usize,
    /// Largest fractional index where a full cell still lies to the right / above:
    /// `n - 1 - tiny`, so that `floor` never lands on the last node.
    max_fx: f64,
    max_fy: f64,
    nodes: Nodes,
    error_bound: f64,
    /// For DEM terrain: highest and lowest node of each block, to bound the terrain under a
    /// segment (bilinear interpolation stays within its cell's corners).
    blocks: Option<Blocks>,
}

/// Where a [`HeightField`] keeps its node heights.
#[derive(Debug, Clone)]
enum Nodes {
    /// Its own tiles (mountains, or a DEM with voids, mixed in).
    Tiled { tiles_x: usize, data: Vec<f32> },
    /// The elevation model's own rows, shared rather than copied: a DEM with no voids and no
    /// mountains is its own height field (plus the base elevation).
    Dem {
        grid: std::sync::Arc<super::DemGrid>,
        base: f64,
    },
}

/// Per-block extremes of the node heights, blocks of `size` x `size` cells.
#[derive(Debug, Clone)]
struct Blocks {
    size: usize,
    nbx: usize,
    nby: usize,
    max: Vec<f32>,
    min: Vec<f32>,
}

impl HeightField {
    /// Samples `terrain` on a grid covering `x` by `y`: the DEM's own nodes when there is a
    /// DEM, else nodes at most `spacing` apart. `segment_m` is the longest segment the
    /// block bounds must serve (the path's sample spacing).
    pub fn from_terrain(
        terrain: &Terrain,
        x: [f64; 2],
        y: [f64; 2],
        spacing: f64,
        segment_m: f64,
    ) -> Self {
        let analytic = terrain.analytic();
        let (x0, y0, dx, dy, nx, ny) = match terrain.dem() {
            Some(d) => (d.x0, d.y0, d.dx, d.dy, d.cols, d.rows),
            None => {
                let nx = ((x[1] - x[0]) / spacing).ceil().max(1.0) as usize + 1;
                let ny = ((y[1] - y[0]) / spacing).ceil().max(1.0) as usize + 1;
                let dx = (x[1] - x[0]) / (nx - 1) as f64;
                let dy = (y[1] - y[0]) / (ny - 1) as f64;
                (x[0], y[0], dx, dy, nx, ny)
            }
        };
        // Node index ranges where each mountain contributes at least CULL_M.
        let ranges: Vec<(&Mountain, NodeRange, NodeRange)> = analytic
            .mountains()
            .iter()
            .filter_map(|m| {
                let ratio = m.height_m.abs() / CULL_M;
                if ratio <= 1.0 {
                    return None;
                }
                let reach = ratio.ln().sqrt();
                let xs = index_range(m.center[0], reach * m.spread_m[0], x0, dx, nx);
                let ys = index_range(m.center[1], reach * m.spread_m[1], y0, dy, ny);
                Some((m, xs, ys))
            })
            .collect();
        let base = analytic.base();
        let block_size = (segment_m / dx.min(dy)).ceil().max(1.0) as usize;
        let shared = terrain
            .dem_arc()
            .filter(|d| ranges.is_empty() && d.heights.iter().all(|h| h.is_finite()));
        let mut max_abs: f64 = base.abs();
        let (nodes, blocks) = if let Some(grid) = shared {
            let top = grid
                .heights
                .iter()
                .fold(0.0f64, |a, &h| a.max(h.abs() as f64));
            max_abs = max_abs.max(top + base.abs());
            let blocks = Blocks::new(|i, j| grid.heights[j * nx + i], nx, ny, block_size);
            (
                Nodes::Dem {
                    grid: grid.clone(),
                    base,
                },
                Some(blocks),
            )
        } else {
            // Voids outside the planning space (validation refuses them inside) count as
            // the highest ground, so that nothing is ever planned through them.
            let dem_top = terrain.dem().map_or(0.0, |d| {
                d.heights
                    .iter()
                    .filter(|h| h.is_finite())
                    .fold(f32::MIN, |a, &b| a.max(b)) as f64
            });
            // The mountains reaching each bucket of 32 x 32 nodes, in file order: a node
            // sums only those, in the same order as over all of them (the same bits).
            let nbx = nx.div_ceil(BUCKET);
            let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); nbx * ny.div_ceil(BUCKET)];
            for (k, &(_, (ix0, ix1), (iy0, iy1))) in ranges.iter().enumerate() {
                if ix0 > ix1 || iy0 > iy1 {
                    continue;
                }
                for by in iy0 / BUCKET..=iy1 / BUCKET {
                    for bx in ix0 / BUCKET..=ix1 / BUCKET {
                        buckets[by * nbx + bx].push(k as u32);
                    }
                }
            }
            // Written straight into the tiled layout (no row-major copy of the grid), tiles
            // in parallel: each node's height depends on nothing else, so on no thread count.
            // Eq. 8 is separable: `h exp(-u^2 - v^2) = h exp(-u^2) exp(-v^2)`, so each
            // mountain's factors along its columns and rows are computed once (two
            // exponentials per column and row instead of one per node). The product differs
            // from the direct form by an ulp or two of f64, far below the f32 rounding the
            // error bound already counts.
            let factors: Vec<(Vec<f64>, Vec<f64>)> = ranges
                .iter()
                .map(|&(mt, (ix0, ix1), (iy0, iy1))| {
                    let along = |i0: usize, i1: usize, o: f64, d: f64, c: f64, s: f64| {
                        (i0..=i1)
                            .map(|i| {
                                let u = (o + i as f64 * d - c) / s;
                                (-(u * u)).exp()
                            })
                            .collect::<Vec<f64>>()
                    };
                    (
                        along(ix0, ix1, x0, dx, mt.center[0], mt.spread_m[0]),
                        along(iy0, iy1, y0, dy, mt.center[1], mt.spread_m[1]),
                    )
                })
                .collect();
            let ground = |ix: usize, iy: usize| {
                terrain.dem().map_or(0.0, |g| {
                    let h = g.heights[iy * nx + ix] as f64;
                    if h.is_finite() {
                        h
                    } else {
                        dem_top
                    }
                })
            };
            // A run of nodes of one row in one bucket: each node adds the mountains of its
            // bucket that reach it, in file order, mountain by mountain over the run
            // (vectorised).
            let run = |iy: usize, ix_start: usize, out: &mut [f64]| {
                out.fill(0.0);
                let ix_end = ix_start + out.len() - 1;
                for &k in &buckets[(iy / BUCKET) * nbx + ix_start / BUCKET] {
                    let (mt, (ix0, ix1), (iy0, iy1)) = ranges[k as usize];
                    let (lo, hi) = (ix0.max(ix_start), ix1.min(ix_end));
                    if !(iy0..=iy1).contains(&iy) || lo > hi {
                        continue;
                    }
                    let (fx, fy) = &factors[k as usize];
                    let f = fy[iy - iy0];
                    for (o, &g) in out[lo - ix_start..=hi - ix_start]
                        .iter_mut()
                        .zip(&fx[lo - ix0..=hi - ix0])
                    {
                        *o += mt.height_m * (g * f);
                    }
                }
                for (i, o) in out.iter_mut().enumerate() {
                    *o = base + *o + ground(ix_start + i, iy);
                }
            };
            let (tiles_x, tiled, top) = tile_with(nx, ny, run);
            max_abs = max_abs.max(top);
            let blocks = terrain
                .dem()
                .map(|_| Blocks::new(|i, j| tiled[tiled_index(tiles_x, i, j)], nx, ny, block_size));
            (
                Nodes::Tiled {
                    tiles_x,
                    data: tiled,
                },
                blocks,
            )
        };
        // Bilinear interpolation error of the mountains (C2): (dx^2 |f_xx| + dy^2 |f_yy|) / 8,
        // plus culled tails, plus rounding to f32. The DEM's own bilinear surface is the
        // terrain itself, so it adds no error.
        let (kxx, kyy) = analytic.axis_curvature_bounds();
        let interp = (dx * dx * kxx + dy * dy * kyy) / 8.0;
        let culled = CULL_M * analytic.mountains().len() as f64;
        let rounding = max_abs * f32::EPSILON as f64;
        let resampling = terrain.dem().map_or(0.0, |d| d.resample_error_m);
        Self {
            x0,
            y0,
            inv_dx: 1.0 / dx,
            inv_dy: 1.0 / dy,
            nx,
            ny,
            max_fx: (nx - 1) as f64 * (1.0 - f64::EPSILON) - 1e-9,
            max_fy: (ny - 1) as f64 * (1.0 - f64::EPSILON) - 1e-9,
            nodes,
            error_bound: interp + culled + rounding + resampling,
            blocks,
        }
    }

    /// Whether segment bounds come from block extremes (DEM terrain) rather than from the
    /// analytic curvature bound.
    pub fn has_blocks(&self) -> bool {
        self.blocks.is_some()
    }

    /// Lowest and highest node height of the blocks under the horizontal bounding box of
    /// `a`-`b`: bounds of the interpolated surface anywhere along the segment. `None`
    /// without blocks.
    #[inline(always)]
    pub fn range_under(&self, a: [f64; 3], b: [f64; 3]) -> Option<(f64, f64)> {
        let bl = self.blocks.as_ref()?;
        let cell = |v: f64, o: f64, inv: f64, n: usize| -> usize {
            (((v - o) * inv).max(0.0) as usize).min(n - 2)
        };
        let (ia, ib) = (
            cell(a[0], self.x0, self.inv_dx, self.nx),
            cell(b[0], self.x0, self.inv_dx, self.nx),
        );
        let (ja, jb) = (
            cell(a[1], self.y0, self.inv_dy, self.ny),
            cell(b[1], self.y0, self.inv_dy, self.ny),
        );
        let (bi0, bi1) = (ia.min(ib) / bl.size, ia.max(ib) / bl.size);
        let (bj0, bj1) = (ja.min(jb) / bl.size, ja.max(jb) / bl.size);
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        for bj in bj0..=bj1.min(bl.nby - 1) {
            for bi in bi0..=bi1.min(bl.nbx - 1) {
                let k = bj * bl.nbx + bi;
                lo = lo.min(bl.min[k]);
                hi = hi.max(bl.max[k]);
            }
        }
        // Shared DEM rows carry no base elevation; tiles have it mixed in.
        let base = match &self.nodes {
            Nodes::Dem { base, .. } => *base,
            Nodes::Tiled { .. } => 0.0,
        };
        Some((lo as f64 + base, hi as f64 + base))
    }

    /// Bound on the difference from the exact terrain inside the grid, metres.
    pub fn error_bound(&self) -> f64 {
        self.error_bound
    }

    /// Grid size (columns, rows).
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Interpolated height at (x, y); clamps to the grid edge outside.
    #[inline(always)]
    pub fn height(&self, x: f64, y: f64) -> f64 {
        // max/min rather than clamp: no bounds assertion, and NaN maps to 0.
        let fx = ((x - self.x0) * self.inv_dx).max(0.0).min(self.max_fx);
        let fy = ((y - self.y0) * self.inv_dy).max(0.0).min(self.max_fy);
        // In range after the clamp, so the conversion is exact truncation.
        let ix = fx as usize;
        let iy = fy as usize;
        let tx = fx - ix as f64;
        let ty = fy - iy as f64;
        let Some((z00, z10, z01, z11, offset)) = self.corners(ix, iy) else {
            return 0.0;
        };
        let a = z00 + (z10 - z00) * tx;
        let b = z01 + (z11 - z01) * tx;
        offset + (a + (b - a) * ty)
    }

    /// The corners `(z00, z10, z01, z11)` of the cell `(ix, iy)` and the base elevation
    /// to add, or `None` past the grid's end.
    #[inline(always)]
    fn corners(&self, ix: usize, iy: usize) -> Option<(f64, f64, f64, f64, f64)> {
        let (z00, z10, z01, z11, offset) = match &self.nodes {
            Nodes::Tiled { tiles_x, data } => {
                let (cx, cy) = (ix % TILE, iy % TILE);
                let base = ((iy / TILE) * tiles_x + ix / TILE) * TILE_NODES * TILE_NODES;
                let i = base + cy * TILE_NODES + cx;
                let (Some(row0), Some(row1)) = (
                    data.get(i..i + 2),
                    data.get(i + TILE_NODES..i + TILE_NODES + 2),
                ) else {
                    return None;
                };
                (row0[0], row0[1], row1[0], row1[1], 0.0)
            }
            Nodes::Dem { grid, base } => {
                let i = iy * self.nx + ix;
                let (Some(row0), Some(row1)) = (
                    grid.heights.get(i..i + 2),
                    grid.heights.get(i + self.nx..i + self.nx + 2),
                ) else {
                    return None;
                };
                (row0[0], row0[1], row1[0], row1[1], *base)
            }
        };
        Some((z00 as f64, z10 as f64, z01 as f64, z11 as f64, offset))
    }

    /// The gradient `[d/dx, d/dy]` of [`HeightField::height`] at (x, y): the bilinear
    /// cell's slopes; 0 along an axis where the point lies outside the grid (the height is
    /// clamped there).
    pub fn gradient(&self, x: f64, y: f64) -> [f64; 2] {
        let ux = (x - self.x0) * self.inv_dx;
        let uy = (y - self.y0) * self.inv_dy;
        let fx = ux.max(0.0).min(self.max_fx);
        let fy = uy.max(0.0).min(self.max_fy);
        let (ix, iy) = (fx as usize, fy as usize);
        let (tx, ty) = (fx - ix as f64, fy - iy as f64);
        let Some((z00, z10, z01, z11, _)) = self.corners(ix, iy) else {
            return [0.0, 0.0];
        };
        let inside = |u: f64, hi: f64| u > 0.0 && u < hi;
        let dx = ((z10 - z00) * (1.0 - ty) + (z11 - z01) * ty) * self.inv_dx;
        let dy = ((z01 - z00) * (1.0 - tx) + (z11 - z10) * tx) * self.inv_dy;
        [
            if inside(ux, self.max_fx) { dx } else { 0.0 },
            if inside(uy, self.max_fy) { dy } else { 0.0 },
        ]
    }

    /// `out[i] = z[i] - height(x[i], y[i])` for every sample: the heights above the field,
    /// [`HeightField::height`]'s values, with the cell arithmetic vectorised across samples
    /// (cell indices computed exactly in `f64`, so no lane needs an integer conversion).
    #[inline(always)]
    pub fn agl_into(&self, x: &[f64], y: &[f64], z: &[f64], out: &mut [f64]) {
        const LANES: usize = 16;
        let n = out.len().min(x.len()).min(y.len()).min(z.len());
        let (nodes, row, base, tiled) = match &self.nodes {
            Nodes::Tiled { tiles_x, data } => (&data[..], *tiles_x, 0.0, true),
            Nodes::Dem { grid, base } => (&grid.heights[..], self.nx, *base, false),
        };
        let stride = if tiled { TILE_NODES } else { row };
        let (tile, tile_area) = (TILE as f64, (TILE_NODES * TILE_NODES) as f64);
        // The highest first index of a cell's corners: every index the clamped fractions
        // give is at most this (the clamp keeps a whole cell to the right and above), so
        // `min` with it changes no index and proves every read in bounds.
        let Some(last) = nodes.len().checked_sub(stride + 2) else {
            for i in 0..n {
                out[i] = z[i] - self.height(x[i], y[i]);
            }
            return;
        };
        // 2^52: adding it to a whole number below it puts the number in the low mantissa
        // bits, an exact float-to-integer conversion that vectorises.
        const MAGIC: f64 = 4_503_599_627_370_496.0;
        let full = n / LANES * LANES;
        for start in (0..full).step_by(LANES) {
            let mut tx = [0.0f64; LANES];
            let mut ty = [0.0f64; LANES];
            let mut at = [0u64; LANES];
            let (xs, ys) = (&x[start..start + LANES], &y[start..start + LANES]);
            for k in 0..LANES {
                let fx = crate::lanes::pos((xs[k] - self.x0) * self.inv_dx);
                let fx = crate::lanes::min(fx, self.max_fx);
                let fy = crate::lanes::pos((ys[k] - self.y0) * self.inv_dy);
                let fy = crate::lanes::min(fy, self.max_fy);
                // Non-negative after the clamp: the floor is `height`'s truncation.
                let (ix, iy) = (fx.floor(), fy.floor());
                tx[k] = fx - ix;
                ty[k] = fy - iy;
                // Whole numbers far below 2^52: exact in f64.
                let i = if tiled {
                    let (bx, by) = ((ix / tile).floor(), (iy / tile).floor());
                    (by * row as f64 + bx) * tile_area
                        + (iy - by * tile) * TILE_NODES as f64
                        + (ix - bx * tile)
                } else {
                    iy * row as f64 + ix
                };
                at[k] = (i + MAGIC).to_bits() - MAGIC.to_bits();
            }
            let mut c = [[0.0f32; LANES]; 4];
            for k in 0..LANES {
                let i = (at[k] as usize).min(last);
                debug_assert_eq!(i, at[k] as usize, "a cell index past the grid");
                c[0][k] = nodes[i];
                c[1][k] = nodes[i + 1];
                c[2][k] = nodes[i + stride];
                c[3][k] = nodes[i + stride + 1];
            }
            let (zs, o) = (&z[start..start + LANES], &mut out[start..start + LANES]);
            for k in 0..LANES {
                let (z00, z10) = (c[0][k] as f64, c[1][k] as f64);
                let (z01, z11) = (c[2][k] as f64, c[3][k] as f64);
                let a = z00 + (z10 - z00) * tx[k];
                let b = z01 + (z11 - z01) * tx[k];
                o[k] = zs[k] - (base + (a + (b - a) * ty[k]));
            }
        }
        for i in full..n {
            out[i] = z[i] - self.height(x[i], y[i]);
        }
    }

    /// Whether the field reads the elevation model's own rows (no copy was made).
    pub fn shares_dem(&self) -> bool {
        matches!(self.nodes, Nodes::Dem { .. })
    }
}

impl Blocks {
    /// Extremes over blocks of `size` x `size` cells; a block includes the nodes on all its
    /// edges, so the cells it covers lie within its extremes.
    fn new(node: impl Fn(usize, usize) -> f32, nx: usize, ny: usize, size: usize) -> Self {
        let cells_x = nx - 1;
        let cells_y = ny - 1;
        let nbx = cells_x.div_ceil(size);
        let nby = cells_y.div_ceil(size);
        let mut max = vec![f32::MIN; nbx * nby];
        let mut min = vec![f32::MAX; nbx * nby];
        for bj in 0..nby {
            for bi in 0..nbx {
                let k = bj * nbx + bi;
                for j in bj * size..=((bj + 1) * size).min(ny - 1) {
                    for i in bi * size..=((bi + 1) * size).min(nx - 1) {
                        let h = node(i, j);
                        max[k] = max[k].max(h);
                        min[k] = min[k].min(h);
                    }
                }
            }
        }
        Self {
            size,
            nbx,
            nby,
            max,
            min,
        }
    }
}

/// Fills overlapping tiles of `TILE_NODES` x `TILE_NODES` nodes of an `nx` x `ny` grid,
/// tiles in parallel: `run(iy, ix, out)` gives the heights of nodes `ix..ix + out.len()` of
/// row `iy`, all in one bucket (nodes past the edge repeat the edge); returns tiles per row,
/// the data and the largest magnitude of a node.
fn tile_with(
    nx: usize,
    ny: usize,
    run: impl Fn(usize, usize, &mut [f64]) + Sync,
) -> (usize, Vec<f32>, f64) {
    use rayon::prelude::*;
    let cells_x = nx - 1;
    let cells_y = ny - 1;
    let tiles_x = cells_x.div_ceil(TILE);
    let tiles_y = cells_y.div_ceil(TILE);
    let mut out = vec![0.0f32; tiles_x * tiles_y * TILE_NODES * TILE_NODES];
    let top = out
        .par_chunks_mut(TILE_NODES * TILE_NODES)
        .enumerate()
        .map(|(t, tile)| {
            let (tx, ty) = (t % tiles_x, t / tiles_x);
            let mut top = 0.0f64;
            let mut buf = [0.0f64; TILE];
            for j in 0..TILE_NODES {
                let gy = (ty * TILE + j).min(ny - 1);
                // The tile's first columns lie in one bucket (TILE == BUCKET): one run.
                let x0 = tx * TILE;
                let len = TILE.min(nx - x0);
                run(gy, x0, &mut buf[..len]);
                for i in 0..TILE_NODES {
                    let h = if i < len {
                        buf[i]
                    } else {
                        // The far edge (the next bucket's first column) or past the grid.
                        let mut one = [0.0];
                        run(gy, (x0 + i).min(nx - 1), &mut one);
                        one[0]
                    };
                    top = top.max(h.abs());
                    tile[j * TILE_NODES + i] = h as f32;
                }
            }
            top
        })
        .reduce(|| 0.0, f64::max);
    (tiles_x, out, top)
}

/// Where node `(ix, iy)` lies in the tiled data (in the tile whose cells start there; the
/// last row and column of nodes lie in the tiles before them).
fn tiled_index(tiles_x: usize, ix: usize, iy: usize) -> usize {
    let (tx, cx) = if ix > 0 && ix.is_multiple_of(TILE) {
        (ix / TILE - 1, TILE)
    } else {
        (ix / TILE, ix % TILE)
    };
    let (ty, cy) = if iy > 0 && iy.is_multiple_of(TILE) {
        (iy / TILE - 1, TILE)
    } else {
        (iy / TILE, iy % TILE)
    };
    ((ty * tiles_x + tx) * TILE_NODES + cy) * TILE_NODES + cx
}

/// Inclusive range of node indices along one axis.
type NodeRange = (usize, usize);

/// Inclusive index range of grid nodes within `reach` of `center`.
fn index_range(center: f64, reach: f64, origin: f64, step: f64, n: usize) -> (usize, usize) {
    let lo = ((center - reach - origin) / step).floor().max(0.0);
    let hi = ((center + reach - origin) / step)
        .ceil()
        .min((n - 1) as f64);
    if hi < lo {
        return (1, 0);
    }
    (lo as usize, hi as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_peaks() -> AnalyticTerrain {
        AnalyticTerrain::new(
            10.0,
            vec![
                Mountain {
                    center: [1000.0, 2000.0],
                    height_m: 500.0,
                    spread_m: [300.0, 600.0],
                },
                Mountain {
                    center: [3000.0, 1000.0],
                    height_m: 800.0,
                    spread_m: [700.0, 400.0],
                },
            ],
        )
    }

    /// A 70 x 50 node DEM (spacing 10 m x 20 m) of a tilted, rippled surface.
    fn dem(void: bool) -> std::sync::Arc<crate::world::DemGrid> {
        let (cols, rows) = (70, 50);
        let mut heights: Vec<f32> = (0..rows)
            .flat_map(|j| (0..cols).map(move |i| (i, j)))
            .map(|(i, j)| (100.0 + 2.0 * i as f64 + 30.0 * (j as f64 * 0.3).sin()) as f32)
            .collect();
        if void {
            heights[3] = f32::NAN;
        }
        std::sync::Arc::new(crate::world::DemGrid {
            cols,
            rows,
            x0: -5.0,
            y0: 7.0,
            dx: 10.0,
            dy: 20.0,
            heights,
            resample_error_m: 0.0,
        })
    }

    #[test]
    fn a_plain_dem_is_shared_and_a_mixed_one_tiled_alike() {
        let base = 12.5;
        let plain = Terrain::new(AnalyticTerrain::new(base, vec![]), Some(dem(false)));
        let shared = HeightField::from_terrain(&plain, [0.0, 600.0], [10.0, 900.0], 10.0, 50.0);
        assert!(shared.shares_dem(), "no mountains, no voids: no copy");
        // A culled (negligible) mountain keeps it shared; a real one forces tiles.
        let faint = Mountain {
            center: [300.0, 300.0],
            height_m: 1e-7,
            spread_m: [100.0, 100.0],
        };
        let t = Terrain::new(AnalyticTerrain::new(base, vec![faint]), Some(dem(false)));
        assert!(
            HeightField::from_terrain(&t, [0.0, 600.0], [10.0, 900.0], 10.0, 50.0).shares_dem()
        );
        let hill = Mountain {
            height_m: 1e-3,
            ..faint
        };
        let hilly = Terrain::new(AnalyticTerrain::new(base, vec![hill]), Some(dem(false)));
        let tiled = HeightField::from_terrain(&hilly, [0.0, 600.0], [10.0, 900.0], 10.0, 50.0);
        assert!(!tiled.shares_dem());
        let voided = Terrain::new(AnalyticTerrain::new(base, vec![]), Some(dem(true)));
        assert!(
            !HeightField::from_terrain(&voided, [0.0, 600.0], [10.0, 900.0], 10.0, 50.0)
                .shares_dem()
        );
        for k in 0..2000 {
            let x = -5.0 + (k as f64 * 7.31) % 690.0;
            let y = 7.0 + (k as f64 * 13.7) % 980.0;
            // Shared: exactly the terrain; tiled: within its bound of the terrain with the hill.
            assert!(
                (shared.height(x, y) - plain.height(x, y)).abs() < 1e-9,
                "{x} {y}"
            );
            assert!((tiled.height(x, y) - hilly.height(x, y)).abs() <= tiled.error_bound());
            // Segment bounds hold the surface under the segment in both layouts.
            let (a, b) = ([x, y, 0.0], [x + 25.0, y - 15.0, 0.0]);
            let (lo, hi) = shared.range_under(a, b).expect("blocks");
            for t in 0..=8 {
                let f = t as f64 / 8.0;
                let h = plain.height(x + 25.0 * f, y - 15.0 * f);
                if x + 25.0 < 685.0 && y - 15.0 > 7.0 {
                    assert!(lo - 1e-9 <= h && h <= hi + 1e-9, "{lo} {h} {hi}");
                }
            }
        }
    }

    #[test]
    fn eq8_by_hand() {
        let t = two_peaks();
        // At the first peak: 10 + 500 + 800 exp(-(2000/700)^2 - (1000/400)^2).
        let by_hand = 10.0 + 500.0 + 800.0 * (-(2000.0f64 / 700.0).powi(2) - 6.25f64).exp();
        assert!((t.height(1000.0, 2000.0) - by_hand).abs() < 1e-9);
        // One spread away along x from the first peak: 500 e^-1, second nearly nothing.
        let p = t.height(1300.0, 2000.0);
        let by_hand =
            10.0 + 500.0 * (-1.0f64).exp() + 800.0 * (-(1700.0f64 / 700.0).powi(2) - 6.25).exp();
        assert!((p - by_hand).abs() < 1e-9);
        // Far away: just the base.
        assert!((t.height(-50_000.0, -50_000.0) - 10.0).abs() < 1e-12);
    }

    /// The separable build gives the nodes of the direct form of eq. 8 once rounded to f32
    /// (the paper's eleven mountains on its 20 m grid): never more than one f32 ulp apart,
    /// and here not apart at all.
    #[test]
    fn separable_nodes_match_the_direct_form() {
        let peaks: [(f64, f64, f64, f64, f64); 11] = [
            (13000.0, 5000.0, 2500.0, 1500.0, 1500.0),
            (13600.0, 7000.0, 2500.0, 1500.0, 1500.0),
            (13200.0, 9000.0, 2600.0, 1500.0, 1500.0),
            (15200.0, 11000.0, 2600.0, 1500.0, 1500.0),
            (15200.0, 13000.0, 2600.0, 1500.0, 1500.0),
            (13200.0, 15000.0, 2600.0, 1500.0, 1500.0),
            (13800.0, 17000.0, 2500.0, 1500.0, 1300.0),
            (10000.0, 13600.0, 1100.0, 1100.0, 900.0),
            (7500.0, 18600.0, 900.0, 1000.0, 1000.0),
            (4000.0, 6000.0, 1200.0, 1500.0, 1500.0),
            (19800.0, 9200.0, 600.0, 1600.0, 1600.0),
        ];
        let mountains: Vec<Mountain> = peaks
            .iter()
            .map(|&(x, y, h, sx, sy)| Mountain {
                center: [x, y],
                height_m: h,
                spread_m: [sx, sy],
            })
            .collect();
        let t = Terrain::new(AnalyticTerrain::new(0.0, mountains.clone()), None);
        let f = HeightField::from_terrain(&t, [0.0, 20000.0], [0.0, 20000.0], 20.0, 50.0);
        let Nodes::Tiled { tiles_x, data } = &f.nodes else {
            panic!("mountains are tiled");
        };
        let (nx, ny) = f.dims();
        let mut differ = 0;
        for iy in 0..ny {
            for ix in 0..nx {
                let (px, py) = (ix as f64 * 20.0, iy as f64 * 20.0);
                // The direct form, culled as the build culls.
                let mut m = 0.0;
                for mt in &mountains {
                    let reach = (mt.height_m / CULL_M).ln().sqrt();
                    let inside = |c: f64, s: f64, p: f64, o: f64, n: usize| {
                        let (lo, hi) = index_range(c, reach * s, o, 20.0, n);
                        let i = ((p - o) / 20.0).round() as usize;
                        lo <= i && i <= hi
                    };
                    if inside(mt.center[0], mt.spread_m[0], px, 0.0, nx)
                        && inside(mt.center[1], mt.spread_m[1], py, 0.0, ny)
                    {
                        m += mt.height(px, py);
                    }
                }
                let want = m as f32;
                let got = data[tiled_index(*tiles_x, ix, iy)];
                if got != want {
                    differ += 1;
                    let ulp = (want.abs() * f32::EPSILON).max(f32::MIN_POSITIVE);
                    assert!(
                        (got - want).abs() <= ulp,
                        "node ({ix}, {iy}): {got} vs {want}"
                    );
                }
            }
        }
        // On these mountains no node differs at all (the paper's plans are unchanged).
        assert_eq!(differ, 0, "{differ} of {} nodes differ by an ulp", nx * ny);
    }

    #[test]
    fn height_field_within_its_bound() {
        let t = two_peaks();
        let f = HeightField::from_terrain(
            &Terrain::new(t.clone(), None),
            [0.0, 4000.0],
            [0.0, 3000.0],
            25.0,
            50.0,
        );
        let mut worst: f64 = 0.0;
        for i in 0..400 {
            for j in 0..300 {
                let x = i as f64 * 10.0 + 3.7;
                let y = j as f64 * 10.0 + 1.3;
                worst = worst.max((f.height(x, y) - t.height(x, y)).abs());
            }
        }
        assert!(worst <= f.error_bound(), "{worst} > {}", f.error_bound());
        // The bound is not vacuous: within a small factor of the real error.
        assert!(f.error_bound() < 2.5, "{}", f.error_bound());
        assert!(
            worst > f.error_bound() / 10.0,
            "{worst} vs {}",
            f.error_bound()
        );
    }

    #[test]
    fn curvature_bound_holds_along_segments() {
        let t = two_peaks();
        let k = t.curvature_bound();
        // Sample many short segments and compare the terrain with the chord of its ends.
        for i in 0..2000 {
            let a = [(i * 37 % 4000) as f64, (i * 91 % 3000) as f64];
            let ang = i as f64 * 0.7;
            let d = 80.0;
            let b = [a[0] + d * ang.cos(), a[1] + d * ang.sin()];
            let (ha, hb) = (t.height(a[0], a[1]), t.height(b[0], b[1]));
            for s in 1..20 {
                let u = s as f64 / 20.0;
                let h = t.height(a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]));
                let chord = ha + u * (hb - ha);
                assert!((h - chord).abs() <= k * d * d / 8.0 + 1e-9);
            }
        }
    }
}
