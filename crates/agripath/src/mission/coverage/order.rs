//! The order of a coverage mission's fields and the direction each is flown: exhaustive
//! up to [`super::EXACT_FIELDS`] fields, nearest first beyond.

use super::EXACT_FIELDS;
use crate::mission::coverage::pattern::Pattern;
use crate::plane::P2;
use crate::report::mission::Ordering;

/// A field and whether it is flown from its pattern's end.
pub(super) type Choice = (usize, bool);

/// The fields' order and directions (module docs, step 3): indices and whether each is flown
/// reversed; how it was found.
pub(super) fn order_fields(
    patterns: &[(Pattern, Pattern)],
    home: P2,
    cost: &dyn Fn(&[Choice]) -> f64,
) -> (Vec<Choice>, Ordering) {
    let n = patterns.len();
    if n == 0 {
        return (Vec::new(), Ordering::Fixed);
    }
    if n <= EXACT_FIELDS {
        let mut best: (f64, Vec<Choice>) = (f64::INFINITY, Vec::new());
        let mut perm: Vec<usize> = (0..n).collect();
        permutations(&mut perm, 0, &mut |order: &[usize]| {
            for dirs in 0..(1usize << n) {
                let cand: Vec<Choice> = order
                    .iter()
                    .enumerate()
                    .map(|(k, &f)| (f, dirs >> k & 1 == 1))
                    .collect();
                let c = cost(&cand);
                if c < best.0 - 1e-9 {
                    best = (c, cand);
                }
            }
        });
        let how = if n == 1 {
            Ordering::Fixed
        } else {
            Ordering::Exact
        };
        return (best.1, how);
    }
    // Nearest first.
    let ends = |f: usize, rev: bool| -> (P2, P2) {
        let p = if rev { &patterns[f].1 } else { &patterns[f].0 };
        (p.start(), p.end())
    };
    let mut left: Vec<usize> = (0..n).collect();
    let mut at = home;
    let mut out = Vec::new();
    while !left.is_empty() {
        let mut best = (f64::INFINITY, 0, false);
        for (k, &f) in left.iter().enumerate() {
            for rev in [false, true] {
                let d = dist2(at, ends(f, rev).0);
                if d < best.0 {
                    best = (d, k, rev);
                }
            }
        }
        let f = left.remove(best.1);
        at = ends(f, best.2).1;
        out.push((f, best.2));
    }
    (out, Ordering::Heuristic)
}

pub(super) fn permutations(v: &mut Vec<usize>, k: usize, visit: &mut dyn FnMut(&[usize])) {
    if k == v.len() {
        visit(v);
        return;
    }
    for i in k..v.len() {
        v.swap(k, i);
        permutations(v, k + 1, visit);
        v.swap(k, i);
    }
}

pub(super) fn dist2(a: P2, b: P2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}
