//! The evaluator every optimizer scores through: it counts evaluations, runs batches in
//! parallel, keeps every cost finite and stops scoring at the run's deadline.

use std::time::Instant;

use rayon::prelude::*;

use crate::{finite_cost, Bounds, Objective, NON_FINITE_COST};

/// Counts evaluations and runs batches in parallel; every cost it hands out is finite.
pub struct Evaluator<'a> {
    objective: &'a dyn Objective,
    evaluations: u64,
    budget: Option<u64>,
    deadline: Option<Instant>,
}

/// Points a batch evaluates between looks at the deadline (with one set).
const DEADLINE_CHUNK: usize = 16;

impl<'a> Evaluator<'a> {
    /// Wraps an objective.
    pub fn new(objective: &'a dyn Objective) -> Self {
        Self {
            objective,
            evaluations: 0,
            budget: None,
            deadline: None,
        }
    }
    /// The same, with the run's wall-clock deadline: once it has passed, no further point
    /// is evaluated (each is given [`NON_FINITE_COST`], uncounted), so that a first
    /// population too large for the time limit ends the run at the limit instead of after
    /// it. Without a deadline, or before it, every cost is what it would be.
    pub fn with_deadline(mut self, deadline: Option<Instant>) -> Self {
        self.deadline = deadline;
        self
    }
    /// Whether the deadline has passed.
    pub fn past_deadline(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }
    /// The same, with the run's evaluation budget known to the optimizer.
    pub fn with_budget(mut self, budget: Option<u64>) -> Self {
        self.budget = budget;
        self
    }
    /// The run's evaluation budget, if it has one.
    pub fn budget(&self) -> Option<u64> {
        self.budget
    }
    /// The objective's bounds.
    pub fn bounds(&self) -> &Bounds {
        self.objective.bounds()
    }
    /// Evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }
    /// Cost of one point; a NaN or infinite cost becomes [`NON_FINITE_COST`].
    pub fn one(&mut self, x: &[f64]) -> f64 {
        if self.evaluations > 0 && self.past_deadline() {
            return NON_FINITE_COST;
        }
        self.evaluations += 1;
        finite_cost(self.objective.cost(x))
    }
    /// Costs of the points stored one after another in `flat` (each `dim` long), written to
    /// `out`. Runs on the current rayon pool; the results do not depend on its size.
    pub fn batch(&mut self, flat: &[f64], out: &mut [f64]) {
        let d = self.bounds().dim();
        debug_assert_eq!(flat.len(), d * out.len());
        let obj = self.objective;
        // In chunks with a deadline, the deadline looked at between them (without one, the
        // whole batch at once): the costs are the same (each is a pure function of its
        // point), only the points after the deadline go unscored.
        let mut done = 0;
        while done < out.len() {
            // At least one point of a run is scored (its first, a warm start's when it has
            // one): its best is then a point it measured.
            let late = self.past_deadline();
            if late && (done > 0 || self.evaluations > 0) {
                out[done..].fill(NON_FINITE_COST);
                break;
            }
            let n = match self.deadline {
                None => out.len(),
                Some(_) if late => 1,
                Some(_) => DEADLINE_CHUNK.min(out.len() - done),
            };
            flat[done * d..(done + n) * d]
                .par_chunks_exact(d)
                .zip(out[done..done + n].par_iter_mut())
                .with_min_len(4)
                .for_each(|(x, o)| *o = finite_cost(obj.cost(x)));
            done += n;
            self.evaluations += n as u64;
        }
    }
}
