//! The visiting order of an inspection tour: exact (Held-Karp, by length or by a step cost
//! with a state such as the mass flown) up to `mission.exact_max` points, else nearest
//! neighbour improved by 2-opt and Or-opt moves; points pinned to a place stay there; the
//! greedy split of an order into flights.

use crate::report::mission::Ordering;

/// The places a flight visits: start, its points (as place numbers), then the start again,
/// or the goal for the last flight of a mission that does not return.
pub(crate) fn flight_places(points: &[usize], last: bool, n: usize) -> Vec<usize> {
    let mut seq = vec![0];
    seq.extend(points.iter().map(|&p| p + 1));
    seq.push(if last { n + 1 } else { 0 });
    seq
}

/// Sum of estimated leg lengths of visiting `order` (point indices) from place 0 to the
/// last place.
pub(crate) fn tour_length(est: &[Vec<f64>], order: &[usize]) -> f64 {
    let end = est.len() - 1;
    let mut at = 0;
    let mut total = 0.0;
    for &p in order {
        total += est[at][p + 1];
        at = p + 1;
    }
    total + est[at][end]
}

/// Whether `order` puts every pinned point at its place.
pub(crate) fn respects(order: &[usize], pins: &[Option<usize>]) -> bool {
    order
        .iter()
        .enumerate()
        .all(|(pos, &p)| pins[p].is_none_or(|o| o == pos + 1))
}

/// The visiting order of the points (indices) and how it was found.
pub fn order_points(
    est: &[Vec<f64>],
    pins: &[Option<usize>],
    exact_max: usize,
) -> (Vec<usize>, Ordering) {
    let n = pins.len();
    if n == 0 {
        return (Vec::new(), Ordering::Fixed);
    }
    if n == 1 || pins.iter().all(Option::is_some) {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&p| pins[p].unwrap_or(0));
        return (order, Ordering::Fixed);
    }
    if n <= exact_max {
        (held_karp(est, pins), Ordering::Exact)
    } else {
        (heuristic(est, pins), Ordering::Heuristic)
    }
}

/// Exact minimum of the estimated tour (start, every point, end) over the orders that
/// respect the pins: dynamic programming over subsets, O(2^n n^2).
pub(crate) fn held_karp(est: &[Vec<f64>], pins: &[Option<usize>]) -> Vec<usize> {
    held_karp_by(pins, est.len() - 1, 0.0, &|a, b, _| (est[a][b], 0.0))
}

/// [`held_karp`] over steps: `step(a, b, state)` is the cost of going from place `a` to
/// place `b` and the state after it (the mass on board, for energy), `start` the state at
/// the start, `end` the last place. Each subset and last point keeps its cheapest way and
/// that way's state: exact when the state after a subset does not depend on the way (length;
/// energy with doses only), a heuristic otherwise (leg spraying).
pub(crate) fn held_karp_by(
    pins: &[Option<usize>],
    end: usize,
    start: f64,
    step: &dyn Fn(usize, usize, f64) -> (f64, f64),
) -> Vec<usize> {
    let n = pins.len();
    // The point pinned at each position, if any.
    let mut at_pos = vec![None; n + 1];
    for (p, o) in pins.iter().enumerate() {
        if let Some(o) = o {
            at_pos[*o] = Some(p);
        }
    }
    let full = 1usize << n;
    let mut best = vec![f64::INFINITY; full * n];
    let mut state = vec![start; full * n];
    let mut from = vec![usize::MAX; full * n];
    let allowed = |p: usize, pos: usize| match (pins[p], at_pos[pos]) {
        (Some(o), _) => o == pos,
        (None, Some(_)) => false,
        (None, None) => true,
    };
    for p in 0..n {
        if allowed(p, 1) {
            let (c, st) = step(0, p + 1, start);
            best[(1 << p) * n + p] = c;
            state[(1 << p) * n + p] = st;
        }
    }
    for mask in 1..full {
        let pos = mask.count_ones() as usize;
        for last in 0..n {
            let cur = best[mask * n + last];
            if mask & (1 << last) == 0 || !cur.is_finite() {
                continue;
            }
            let here = state[mask * n + last];
            for next in 0..n {
                if mask & (1 << next) != 0 || !allowed(next, pos + 1) {
                    continue;
                }
                let m2 = mask | (1 << next);
                let (d, st) = step(last + 1, next + 1, here);
                let c = cur + d;
                if c < best[m2 * n + next] {
                    best[m2 * n + next] = c;
                    state[m2 * n + next] = st;
                    from[m2 * n + next] = last;
                }
            }
        }
    }
    let mask = full - 1;
    let total = |a: usize| best[mask * n + a] + step(a + 1, end, state[mask * n + a]).0;
    let mut last = (0..n)
        .min_by(|&a, &b| total(a).total_cmp(&total(b)))
        .unwrap_or(0);
    let mut order = Vec::with_capacity(n);
    let mut m = mask;
    while order.len() < n {
        order.push(last);
        let prev = from[m * n + last];
        m &= !(1 << last);
        if prev == usize::MAX {
            break;
        }
        last = prev;
    }
    order.reverse();
    order
}

/// Nearest neighbour respecting the pins, then 2-opt and Or-opt (chains of 1 to 3 points)
/// while any move shortens the estimated tour and keeps the pins.
pub(crate) fn heuristic(est: &[Vec<f64>], pins: &[Option<usize>]) -> Vec<usize> {
    let n = pins.len();
    let mut order = Vec::with_capacity(n);
    let mut used = vec![false; n];
    let mut at = 0;
    for pos in 1..=n {
        let pinned = (0..n).find(|&p| pins[p] == Some(pos));
        let next = pinned.unwrap_or_else(|| {
            (0..n)
                .filter(|&p| !used[p] && pins[p].is_none())
                .min_by(|&a, &b| est[at][a + 1].total_cmp(&est[at][b + 1]))
                .unwrap_or(0)
        });
        used[next] = true;
        order.push(next);
        at = next + 1;
    }
    // Moves are scored by the edges they change (the estimates are symmetric: a pair's
    // estimate back is its path reversed), so a pass costs O(n^2), not O(n^3).
    let end = n + 1;
    // Place of position k of `o` (k = -1 the start, k = len the end).
    let place = |o: &[usize], k: isize| -> usize {
        if k < 0 {
            0
        } else if k as usize >= o.len() {
            end
        } else {
            o[k as usize] + 1
        }
    };
    let d = |a: usize, b: usize| est[a][b];
    let mut best = tour_length(est, &order);
    let mut improved = true;
    while improved {
        improved = false;
        // 2-opt: reverse order[i..=j].
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (place(&order, i as isize - 1), place(&order, i as isize));
                let (c, e) = (place(&order, j as isize), place(&order, j as isize + 1));
                let cost = best + d(a, c) + d(b, e) - d(a, b) - d(c, e);
                if cost < best - 1e-9 {
                    let mut cand = order.clone();
                    cand[i..=j].reverse();
                    if respects(&cand, pins) {
                        order = cand;
                        best = tour_length(est, &order);
                        improved = true;
                    }
                }
            }
        }
        // Or-opt: move a chain of 1-3 points elsewhere.
        for len in 1..=3.min(n) {
            for i in 0..=n - len {
                for j in 0..=n - len {
                    if j == i {
                        continue;
                    }
                    let (a, first) = (place(&order, i as isize - 1), place(&order, i as isize));
                    let last = place(&order, (i + len) as isize - 1);
                    let b = place(&order, (i + len) as isize);
                    let removed = d(a, b) - d(a, first) - d(last, b);
                    // Position k of the order without the chain.
                    let rest = |k: isize| -> usize {
                        if k < 0 || k as usize >= n - len {
                            place(&order, if k < 0 { -1 } else { n as isize })
                        } else if (k as usize) < i {
                            order[k as usize] + 1
                        } else {
                            order[k as usize + len] + 1
                        }
                    };
                    let at = j.min(n - len) as isize;
                    let (p, q) = (rest(at - 1), rest(at));
                    let inserted = d(p, first) + d(last, q) - d(p, q);
                    let cost = best + removed + inserted;
                    if cost < best - 1e-9 {
                        let mut cand = order.clone();
                        let chain: Vec<usize> = cand.drain(i..i + len).collect();
                        let at = j.min(cand.len());
                        cand.splice(at..at, chain);
                        if respects(&cand, pins) {
                            order = cand;
                            best = tour_length(est, &order);
                            improved = true;
                        }
                    }
                }
            }
        }
    }
    order
}

/// Splits the order into flights that return to the start, each one that `fits` (given
/// its points and whether it is the last flight, which ends at the end place).
pub(crate) fn greedy_split(
    order: &[usize],
    fits: &dyn Fn(&[usize], bool) -> bool,
) -> Vec<Vec<usize>> {
    let mut flights: Vec<Vec<usize>> = Vec::new();
    let mut cur: Vec<usize> = Vec::new();
    for (k, &p) in order.iter().enumerate() {
        let last = k + 1 == order.len();
        let mut with = cur.clone();
        with.push(p);
        if cur.is_empty() || fits(&with, last) {
            cur = with;
        } else {
            flights.push(std::mem::take(&mut cur));
            cur.push(p);
        }
    }
    flights.push(cur);
    flights
}

/// Range a flight visiting `pts` uses by the estimates: legs plus loiter, metres.
pub(crate) fn estimated_use(
    est: &[Vec<f64>],
    pts: &[usize],
    last: bool,
    loiter: &[f64],
    cruise: f64,
    n: usize,
) -> f64 {
    let seq = flight_places(pts, last, n);
    seq.windows(2).map(|w| est[w[0]][w[1]]).sum::<f64>()
        + pts.iter().map(|&p| loiter[p] * cruise).sum::<f64>()
}

/// Improves `order` by 2-opt and Or-opt moves (chains of 1-3 points) while one lowers
/// `cost` of the whole order and keeps the pins, each move scored by the whole order (the
/// energy of a leg depends on what was sprayed before it, so moves are not scored by the
/// edges they change). At most `passes` passes.
pub(crate) fn polish(
    mut order: Vec<usize>,
    pins: &[Option<usize>],
    cost: &dyn Fn(&[usize]) -> f64,
    passes: usize,
) -> Vec<usize> {
    let n = order.len();
    let mut best = cost(&order);
    for _ in 0..passes {
        let mut improved = false;
        let try_move = |cand: Vec<usize>, order: &mut Vec<usize>, best: &mut f64| {
            if respects(&cand, pins) {
                let c = cost(&cand);
                if c < *best - 1e-9 {
                    *order = cand;
                    *best = c;
                    return true;
                }
            }
            false
        };
        for i in 0..n {
            for j in i + 1..n {
                let mut cand = order.clone();
                cand[i..=j].reverse();
                improved |= try_move(cand, &mut order, &mut best);
            }
        }
        for len in 1..=3.min(n) {
            for i in 0..=n - len {
                for j in 0..=n - len {
                    if j == i {
                        continue;
                    }
                    let mut cand = order.clone();
                    let chain: Vec<usize> = cand.drain(i..i + len).collect();
                    let at = j.min(cand.len());
                    cand.splice(at..at, chain);
                    improved |= try_move(cand, &mut order, &mut best);
                }
            }
        }
        if !improved {
            break;
        }
    }
    order
}

/// Most points whose energy order is polished by [`polish`] (a pass costs O(n³) steps:
/// 60 points, 13 million).
pub(crate) const POLISH_MAX: usize = 60;

#[cfg(test)]
mod tests {
    use super::*;

    /// Estimates from points in the plane: place 0 and the last are the origin.
    fn plane(points: &[[f64; 2]]) -> Vec<Vec<f64>> {
        let mut places = vec![[0.0, 0.0]];
        places.extend_from_slice(points);
        places.push([0.0, 0.0]);
        places
            .iter()
            .map(|a| {
                places
                    .iter()
                    .map(|b| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
                    .collect()
            })
            .collect()
    }

    /// Every permutation's length, the smallest (brute force).
    fn brute(est: &[Vec<f64>], pins: &[Option<usize>]) -> f64 {
        fn rec(
            est: &[Vec<f64>],
            pins: &[Option<usize>],
            order: &mut Vec<usize>,
            used: &mut Vec<bool>,
            best: &mut f64,
        ) {
            if order.len() == pins.len() {
                if respects(order, pins) {
                    *best = best.min(tour_length(est, order));
                }
                return;
            }
            for p in 0..pins.len() {
                if !used[p] {
                    used[p] = true;
                    order.push(p);
                    rec(est, pins, order, used, best);
                    order.pop();
                    used[p] = false;
                }
            }
        }
        let mut best = f64::INFINITY;
        rec(
            est,
            pins,
            &mut Vec::new(),
            &mut vec![false; pins.len()],
            &mut best,
        );
        best
    }

    fn random_points(seed: u64, n: usize) -> Vec<[f64; 2]> {
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut r = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 100_000) as f64 / 10.0
        };
        (0..n).map(|_| [r() - 5000.0, r() - 5000.0]).collect()
    }

    #[test]
    fn exact_order_is_the_optimum() {
        for seed in 0..30 {
            let n = 3 + (seed as usize % 6);
            let est = plane(&random_points(seed, n));
            let mut pins = vec![None; n];
            if seed % 3 == 0 {
                pins[1] = Some(1);
            }
            if seed % 5 == 0 {
                pins[0] = Some(n);
            }
            let (order, how) = order_points(&est, &pins, 10);
            assert_eq!(how, Ordering::Exact);
            assert!(respects(&order, &pins));
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..n).collect::<Vec<_>>());
            let b = brute(&est, &pins);
            assert!((tour_length(&est, &order) - b).abs() < 1e-6, "seed {seed}");
        }
    }

    /// The heuristic against the exact optimum on random instances of 9 points: stated in
    /// docs/missions.md as within 5 % on average and 15 % at worst (measured here).
    #[test]
    fn heuristic_is_close_to_the_optimum() {
        let (mut sum, mut worst) = (0.0, 0.0f64);
        let runs = 40;
        for seed in 0..runs {
            let est = plane(&random_points(1000 + seed, 9));
            let pins = vec![None; 9];
            let exact = tour_length(&est, &held_karp(&est, &pins));
            let h = tour_length(&est, &heuristic(&est, &pins));
            assert!(h >= exact - 1e-6);
            let gap = h / exact - 1.0;
            sum += gap;
            worst = worst.max(gap);
        }
        let mean = sum / runs as f64;
        assert!(mean < 0.05 && worst < 0.15, "mean {mean}, worst {worst}");
    }

    #[test]
    fn split_keeps_each_flight_within_range() {
        let est = plane(&[[1000.0, 0.0], [2000.0, 0.0], [0.0, 3000.0]]);
        let order = [0, 1, 2];
        let split = |loiter: &[f64], range: f64| {
            greedy_split(&order, &|pts: &[usize], last: bool| {
                estimated_use(&est, pts, last, loiter, 10.0, 3) <= range
            })
        };
        // 0 -> 1000 -> 2000 -> 0 is 4000; adding the third point makes 2000 + 3606 + 3000.
        assert_eq!(split(&[0.0; 3], 6500.0), vec![vec![0, 1], vec![2]]);
        // Loiter uses range too: 300 s at 10 m/s at the second point makes 7000 m.
        assert_eq!(
            split(&[0.0, 300.0, 0.0], 6500.0),
            vec![vec![0], vec![1], vec![2]]
        );
        assert_eq!(split(&[0.0, 300.0, 0.0], 7500.0), vec![vec![0, 1], vec![2]]);
        assert_eq!(split(&[0.0; 3], 100_000.0), vec![vec![0, 1, 2]]);
    }
}
