//! The boustrophedon decomposition into cells and the order the cells are flown in.

use super::lines::Run;
use crate::plane::{dist, P2};

/// A swath flown: a run in a direction.
#[derive(Debug, Clone, PartialEq)]
pub struct Swath {
    /// The run.
    pub run: Run,
    /// Flown towards decreasing `u`.
    pub reversed: bool,
    /// Headland rings round a hole or keep-out that this swath's line crosses between two
    /// of its spray pieces: each flown, sprayed, from the first point where the line
    /// crosses it, round and back to that point, before the line goes on (each open).
    pub rings: Vec<Vec<P2>>,
}

impl Swath {
    /// The horizontal points where it starts and ends (local frame).
    pub fn ends(&self) -> (P2, P2) {
        let frame = &self.run.frame;
        let (a, b) = (
            frame.to_xy(self.run.start(), self.run.v),
            frame.to_xy(self.run.end(), self.run.v),
        );
        if self.reversed {
            (b, a)
        } else {
            (a, b)
        }
    }

    /// Spray intervals in flying order, as horizontal point pairs (local frame).
    pub fn spray_pieces(&self) -> Vec<(P2, P2)> {
        let frame = &self.run.frame;
        let mut p: Vec<(P2, P2)> = self
            .run
            .spray
            .iter()
            .map(|&(s, e)| (frame.to_xy(s, self.run.v), frame.to_xy(e, self.run.v)))
            .collect();
        if self.reversed {
            p.reverse();
            for x in &mut p {
                *x = (x.1, x.0);
            }
        }
        p
    }

    /// Length along, metres.
    pub fn length(&self) -> f64 {
        self.run.end() - self.run.start()
    }

    /// Sprayed length, metres.
    pub fn spray_length(&self) -> f64 {
        self.run.spray.iter().map(|(s, e)| e - s).sum()
    }
}

/// The cells of the boustrophedon decomposition: runs of consecutive lines that overlap one
/// to one, each cell its runs line by line.
pub fn cells(lines: &[Vec<Run>]) -> Vec<Vec<Run>> {
    let overlaps = |a: &Run, b: &Run| a.start() < b.end() && b.start() < a.end();
    let mut cells: Vec<Vec<Run>> = Vec::new();
    // For each run of the previous line, the cell it ends (if still open).
    let mut open: Vec<Option<usize>> = Vec::new();
    let mut prev: &[Run] = &[];
    for line in lines {
        let mut next_open = vec![None; line.len()];
        for (j, r) in line.iter().enumerate() {
            let ups: Vec<usize> = (0..prev.len()).filter(|&i| overlaps(&prev[i], r)).collect();
            let linked = match ups.as_slice() {
                [i] => {
                    let downs = line.iter().filter(|q| overlaps(&prev[*i], q)).count();
                    (downs == 1).then_some(open[*i]).flatten()
                }
                _ => None,
            };
            let cell = match linked {
                Some(c) => {
                    cells[c].push(r.clone());
                    c
                }
                None => {
                    cells.push(vec![r.clone()]);
                    cells.len() - 1
                }
            };
            next_open[j] = Some(cell);
        }
        open = next_open;
        prev = line;
    }
    cells
}

/// The swaths of `cells` flown back and forth, cells nearest first from `from`: each cell
/// entered at whichever of its four corners is nearest.
pub fn order_cells(cells: &[Vec<Run>], from: P2) -> Vec<Swath> {
    let mut left: Vec<usize> = (0..cells.len()).collect();
    let mut at = from;
    let mut out = Vec::new();
    while !left.is_empty() {
        // (distance, position in `left`, from the last line, reversed first).
        let mut best = (f64::INFINITY, 0, false, false);
        for (k, &c) in left.iter().enumerate() {
            let cell = &cells[c];
            for bottom_up in [true, false] {
                let first = if bottom_up {
                    &cell[0]
                } else {
                    &cell[cell.len() - 1]
                };
                for rev in [false, true] {
                    let start = if rev { first.end() } else { first.start() };
                    let d = dist(at, first.frame.to_xy(start, first.v));
                    if d < best.0 {
                        best = (d, k, !bottom_up, rev);
                    }
                }
            }
        }
        let c = left.remove(best.1);
        let mut runs = cells[c].clone();
        if best.2 {
            runs.reverse();
        }
        let mut rev = best.3;
        for r in runs {
            let s = Swath {
                run: r,
                reversed: rev,
                rings: Vec::new(),
            };
            at = s.ends().1;
            out.push(s);
            rev = !rev;
        }
    }
    out
}

/// Up to this many cells a pattern's cell order and entry corners are found exactly (every
/// order by dynamic programming over subsets); beyond, nearest first.
pub const EXACT_CELLS: usize = 8;

/// A cell flown one way: its swaths, where they start and end, their length.
type CellWay = (Vec<Swath>, P2, P2, f64);

/// A cell flown one of four ways: its swaths (first line first when `bottom_up`, the first
/// swath reversed when `rev`), where it starts and ends, and its length inside.
fn cell_way(cell: &[Run], bottom_up: bool, rev: bool) -> CellWay {
    let mut runs = cell.to_vec();
    if !bottom_up {
        runs.reverse();
    }
    let mut r = rev;
    let swaths: Vec<Swath> = runs
        .into_iter()
        .map(|run| {
            let s = Swath {
                run,
                reversed: r,
                rings: Vec::new(),
            };
            r = !r;
            s
        })
        .collect();
    let mut length = 0.0;
    for (i, s) in swaths.iter().enumerate() {
        length += s.length();
        if i > 0 {
            length += dist(swaths[i - 1].ends().1, s.ends().0);
        }
    }
    let start = swaths[0].ends().0;
    let end = swaths[swaths.len() - 1].ends().1;
    (swaths, start, end, length)
}

/// The swaths of `cells` in the order and entry corners that make the way from `from`
/// through all of them shortest (straight connections): exact up to [`EXACT_CELLS`]
/// cells, else [`order_cells`].
pub fn order_cells_shortest(cells: &[Vec<Run>], from: P2) -> Vec<Swath> {
    let n = cells.len();
    if n == 0 || n > EXACT_CELLS {
        return order_cells(cells, from);
    }
    // Ways: cell c flown as way 2 * bottom_up + rev.
    let ways: Vec<Vec<CellWay>> = cells
        .iter()
        .map(|c| {
            [(true, false), (true, true), (false, false), (false, true)]
                .iter()
                .map(|&(b, r)| cell_way(c, b, r))
                .collect()
        })
        .collect();
    let states = 1usize << n;
    // best[mask][c * 4 + w]: the shortest way through `mask` ending with cell c flown way w.
    let mut best = vec![f64::INFINITY; states * n * 4];
    let mut back = vec![usize::MAX; states * n * 4];
    for (c, cw) in ways.iter().enumerate() {
        for (w, (_, st, _, len)) in cw.iter().enumerate() {
            best[(1 << c) * n * 4 + c * 4 + w] = dist(from, *st) + len;
        }
    }
    for mask in 1..states {
        for c in 0..n {
            if mask & (1 << c) == 0 {
                continue;
            }
            for w in 0..4 {
                let here = best[mask * n * 4 + c * 4 + w];
                if !here.is_finite() {
                    continue;
                }
                let end = ways[c][w].2;
                for (d, dw) in ways.iter().enumerate() {
                    if mask & (1 << d) != 0 {
                        continue;
                    }
                    let m2 = mask | (1 << d);
                    for (v, (_, st, _, len)) in dw.iter().enumerate() {
                        let cand = here + dist(end, *st) + len;
                        let k = m2 * n * 4 + d * 4 + v;
                        if cand < best[k] - 1e-9 {
                            best[k] = cand;
                            back[k] = c * 4 + w;
                        }
                    }
                }
            }
        }
    }
    let full = states - 1;
    let mut last = (0..n * 4)
        .min_by(|&a, &b| best[full * n * 4 + a].total_cmp(&best[full * n * 4 + b]))
        .unwrap_or(0);
    let mut mask = full;
    let mut chain = Vec::with_capacity(n);
    loop {
        chain.push(last);
        let prev = back[mask * n * 4 + last];
        mask &= !(1 << (last / 4));
        if prev == usize::MAX || mask == 0 {
            break;
        }
        last = prev;
    }
    chain.reverse();
    chain
        .into_iter()
        .flat_map(|k| ways[k / 4][k % 4].0.clone())
        .collect()
}
