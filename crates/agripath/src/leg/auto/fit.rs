//! The fit stage of `auto`: a lattice path in the optimizer's encoding, as control points at
//! even fractions of its length or at its corners with points between, for counts grown from
//! the scenario's; the stage that scores them and chooses the later stages' subject.

use std::time::Instant;

use super::{rank, Best, Fitted, Subject, MAX_FIT_CANDIDATES, RANK_BASE};
use crate::model::spso2021::Spso2021Model;
use crate::optim;
use crate::path::Point;
use crate::report::auto::StageKind;

/// Candidate fits of the lattice path `waypoints` (start first, goal last), fewest control
/// points first: control points at even fractions of its length, the scenario's count and
/// more; and at its corners, with points between them. Under `spso2021` the node count is
/// the scenario's: nodes at the corners with the rest spread along the segments (the
/// polyline exactly) when there are few enough corners, and at even fractions.
pub(super) fn fit_candidates<'a>(
    base: &Subject<'a>,
    waypoints: &[Point],
) -> Vec<(Subject<'a>, Vec<f64>)> {
    let corners = waypoints.len().saturating_sub(2);
    let mut out: Vec<(Subject<'a>, Vec<f64>)> = Vec::new();
    match base {
        Subject::Flight(p) => {
            let max = crate::scenario::MAX_CONTROL_POINTS;
            let n0 = p.control_points();
            for n in n0..=(n0 + 2 * corners + 4).min(max) {
                let q = p.with_control_points(n);
                let x = q.encode_polyline(waypoints);
                out.push((Subject::Flight(q), x));
            }
            for between in 0..=3 {
                let pts = corners_with(waypoints, between);
                if !pts.is_empty() && pts.len() <= max {
                    let q = p.with_control_points(pts.len());
                    if q.encoding() == crate::model::problem::Encoding::Cartesian {
                        out.push((Subject::Flight(q), pts.concat()));
                    }
                }
            }
            let flanked = flanked_corners(waypoints);
            if !flanked.is_empty() && flanked.len() <= max {
                let q = p.with_control_points(flanked.len());
                out.push((Subject::Flight(q), flanked.concat()));
            }
            out.sort_by_key(|(s, _)| s.control_points());
            out.truncate(MAX_FIT_CANDIDATES);
        }
        Subject::Spso(m) => {
            out.extend(
                spso_fits(m, waypoints)
                    .into_iter()
                    .map(|x| (Subject::Spso(m), x)),
            );
        }
        Subject::Model(m) => {
            out.extend(
                m.fit(waypoints)
                    .into_iter()
                    .map(|x| (Subject::Model(*m), x)),
            );
        }
    }
    out
}

/// Fits of the `spso2021` model at its node count: nodes at the corners of `waypoints`
/// with the rest spread along the segments (the polyline exactly) when there are few
/// enough corners, and at even fractions; every node at the middle of the height band.
pub(super) fn spso_fits(m: &Spso2021Model, waypoints: &[Point]) -> Vec<Vec<f64>> {
    let corners = waypoints.len().saturating_sub(2);
    let n = m.node_count();
    let h = m.mid_height();
    let at_mid =
        |pts: Vec<Point>| -> Vec<f64> { pts.into_iter().flat_map(|q| [q[0], q[1], h]).collect() };
    let mut out = Vec::new();
    if corners <= n {
        out.push(at_mid(spread_nodes(waypoints, n)));
    }
    out.push(at_mid(crate::path::points_along(waypoints, n)));
    out
}

/// The interior corners of `w` with `between` points evenly inside every segment.
pub(super) fn corners_with(w: &[Point], between: usize) -> Vec<Point> {
    let mut out = Vec::new();
    for (s, pair) in w.windows(2).enumerate() {
        if s > 0 {
            out.push(pair[0]);
        }
        for k in 1..=between {
            out.push(lerp(pair[0], pair[1], k as f64 / (between + 1) as f64));
        }
    }
    out
}

/// Each interior corner of `w` flanked by points a fifth of the shorter adjacent segment
/// before and after it, so the spline turns close to the corner.
pub(super) fn flanked_corners(w: &[Point]) -> Vec<Point> {
    let mut out = Vec::new();
    for i in 1..w.len().saturating_sub(1) {
        let (a, c, b) = (w[i - 1], w[i], w[i + 1]);
        let (la, lb) = (dist(a, c), dist(c, b));
        let d = 0.2 * la.min(lb);
        if la > 0.0 && lb > 0.0 {
            out.push(lerp(c, a, d / la));
            out.push(c);
            out.push(lerp(c, b, d / lb));
        } else {
            out.push(c);
        }
    }
    out
}

/// `n` nodes on the polyline `w`: its interior corners (at most `n`), the others spread
/// over the segments in proportion to their lengths, so that the nodes joined by straight
/// segments are the polyline itself.
pub(super) fn spread_nodes(w: &[Point], n: usize) -> Vec<Point> {
    let segs = w.len() - 1;
    let extra = n.saturating_sub(segs - 1);
    let lens: Vec<f64> = w.windows(2).map(|p| dist(p[0], p[1])).collect();
    let total: f64 = lens.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    // Largest remainders.
    let exact: Vec<f64> = lens.iter().map(|l| extra as f64 * l / total).collect();
    let mut per: Vec<usize> = exact.iter().map(|e| e.floor() as usize).collect();
    let mut order: Vec<usize> = (0..segs).collect();
    order.sort_by(|&a, &b| (exact[b] - exact[b].floor()).total_cmp(&(exact[a] - exact[a].floor())));
    let mut left = extra - per.iter().sum::<usize>();
    for &s in &order {
        if left == 0 {
            break;
        }
        per[s] += 1;
        left -= 1;
    }
    let mut out = Vec::with_capacity(n);
    for (s, pair) in w.windows(2).enumerate() {
        if s > 0 {
            out.push(pair[0]);
        }
        for k in 1..=per[s] {
            out.push(lerp(pair[0], pair[1], k as f64 / (per[s] + 1) as f64));
        }
    }
    out
}

pub(super) fn lerp(a: Point, b: Point, t: f64) -> Point {
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}

pub(super) fn dist(a: Point, b: Point) -> f64 {
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
}

/// Stage 2 itself, on the stages' context.
impl super::Ctx<'_> {
    /// Stage 2, the fit: the lattice path in the optimizer's encoding, the count of control
    /// points grown from the scenario's until the spline through them is feasible; each
    /// candidate costs one evaluation.
    pub(super) fn fit_stage<'a>(
        &mut self,
        base: &Subject<'a>,
        waypoints: Option<&[Point]>,
    ) -> Fitted<'a> {
        let t_fit = Instant::now();
        let candidates = waypoints.map_or_else(Vec::new, |w| fit_candidates(base, w));
        let mut fit_evals = 0u64;
        let mut scored: Vec<(f64, usize)> = Vec::new();
        for (i, (s, x)) in candidates.iter().enumerate() {
            // Within the budget's quarter and the time limit (one candidate at least).
            if fit_evals >= self.budget / 4 || (fit_evals > 0 && self.remaining() == Some(0.0)) {
                break;
            }
            let (c, v) = s.graded(x);
            fit_evals += 1;
            scored.push((rank(optim::finite_cost(c), v), i));
        }
        let chosen = choose_fit(&candidates, &scored);
        let (subject, mut warm) = match chosen {
            Some(i) => {
                let n = candidates[i].0.control_points();
                // Other feasible fits of the same count join the warm start.
                let mut warm = vec![candidates[i].1.clone()];
                for &(r, j) in &scored {
                    let (t, y) = &candidates[j];
                    if j != i && r < RANK_BASE && t.control_points() == n && warm.len() < 8 {
                        warm.push(y.clone());
                    }
                }
                (candidates[i].0.clone(), warm)
            }
            None => (base.clone(), Vec::new()),
        };
        if let Some(i) = chosen {
            let r = scored
                .iter()
                .find(|s| s.1 == i)
                .map_or(f64::INFINITY, |s| s.0);
            Best::offer_x(
                &mut self.best,
                &subject,
                &candidates[i].1,
                r,
                StageKind::Fit,
            );
        }
        // A mission leg's own warm start (paths of the flight model).
        if let Subject::Flight(p) = &subject {
            warm.extend(
                self.job
                    .initial_paths
                    .iter()
                    .map(|path| p.encode_polyline(path)),
            );
        }
        self.push_stage(
            StageKind::Fit,
            fit_evals,
            t_fit.elapsed().as_secs_f64(),
            format!(
                "{} candidate fits, {} control points chosen",
                scored.len(),
                subject.control_points()
            ),
        );
        Fitted {
            subject,
            warm,
            evaluations: fit_evals,
            feasible: scored.iter().any(|&(r, _)| r < RANK_BASE),
        }
    }
}

/// The subject of the later stages: the fewest control points whose fit is feasible (the
/// cheapest of those with up to two more), else the least-violating fit, else none (the
/// scenario's own).
fn choose_fit(candidates: &[(Subject<'_>, Vec<f64>)], scored: &[(f64, usize)]) -> Option<usize> {
    let feasible_fit = scored.iter().filter(|(r, _)| *r < RANK_BASE);
    let fewest = feasible_fit
        .clone()
        .map(|&(_, i)| candidates[i].0.control_points())
        .min();
    match fewest {
        Some(n) => feasible_fit
            .filter(|&&(_, i)| candidates[i].0.control_points() <= n + 2)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|&(_, i)| i),
        None => scored
            .iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|&(_, i)| i),
    }
}
