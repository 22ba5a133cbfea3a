//! Where the cost model's passes put the rules a path breaks: nowhere on the hot path
//! (`()`), or a [`ViolationLog`] that merges each rule's stretches into the report's
//! [`Violation`]s with their messages.

use crate::path::Point;
use crate::report::{Violation, ViolationKind};

/// Receives violations as the cost pass finds them.
pub trait ViolationSink {
    /// Whether this sink wants violations and path statistics; the hot path (`()`) does not,
    /// and skips the work that only reports need.
    const DETAILED: bool = true;

    /// Segment `segment` (from sample `segment` to `segment + 1`, starting `along_m` metres
    /// into the path, at point `at`) breaks `kind` by `amount`; `object` names the cylinder.
    fn record(
        &mut self,
        kind: ViolationKind,
        segment: usize,
        along_m: f64,
        at: Point,
        amount: f64,
        object: Option<usize>,
    );
}

/// The hot path: violations are not recorded.
impl ViolationSink for () {
    const DETAILED: bool = false;
    #[inline(always)]
    fn record(&mut self, _: ViolationKind, _: usize, _: f64, _: Point, _: f64, _: Option<usize>) {}
}

/// Collects violations and merges consecutive segments of the same kind into runs.
#[derive(Debug, Default)]
pub struct ViolationLog {
    runs: Vec<(Violation, usize)>,
}

impl ViolationSink for ViolationLog {
    fn record(
        &mut self,
        kind: ViolationKind,
        segment: usize,
        along_m: f64,
        at: Point,
        amount: f64,
        object: Option<usize>,
    ) {
        if let Some((v, last)) = self
            .runs
            .iter_mut()
            .rev()
            .find(|(v, _)| v.kind == kind && v.object == object)
        {
            if *last + 1 == segment || *last == segment {
                *last = segment;
                v.to_m = along_m;
                if amount > v.amount {
                    v.amount = amount;
                    v.at = at;
                }
                return;
            }
        }
        self.runs.push((
            Violation {
                kind,
                object,
                from_m: along_m,
                to_m: along_m,
                at,
                amount,
                unit: kind.unit(),
                message: String::new(),
            },
            segment,
        ));
    }
}

impl ViolationLog {
    /// The merged violations, with messages.
    pub fn finish(self) -> Vec<Violation> {
        let mut out: Vec<Violation> = self.runs.into_iter().map(|(v, _)| v).collect();
        for v in &mut out {
            let what = match v.kind {
                ViolationKind::TerrainCollision => "below the terrain by".to_string(),
                ViolationKind::CylinderCollision => format!(
                    "inside keep-out cylinder {} by",
                    v.object.unwrap_or_default()
                ),
                ViolationKind::ObstacleCollision => {
                    "inside a scanned obstacle (or its margin), depth".to_string()
                }
                ViolationKind::Clearance => "short of the minimum clearance by".to_string(),
                ViolationKind::MaxAgl => "above the maximum height above ground by".to_string(),
                ViolationKind::Ceiling => "above the ceiling by".to_string(),
                ViolationKind::OutsideSpace => "outside the planning space by".to_string(),
                ViolationKind::Pitch => "steeper than the pitch limit by".to_string(),
                ViolationKind::Length => "longer than the longest path by".to_string(),
                ViolationKind::Energy => "short of the battery's reserve by".to_string(),
                ViolationKind::Tank => "short of cargo by".to_string(),
                ViolationKind::Coverage => "nothing to cover:".to_string(),
            };
            v.message = format!(
                "{what} {:.2} {} at ({:.0}, {:.0}, {:.0}), {:.0}-{:.0} m along the path",
                v.amount, v.unit, v.at[0], v.at[1], v.at[2], v.from_m, v.to_m
            );
        }
        out
    }
}
