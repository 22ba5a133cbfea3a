//! What a stage of `auto` works on: the flight model, the `spso2021` model or a model of
//! one's own, behind one set of calls.

use super::*;

/// The model a stage works on: the flight model with some number of control points, or the
/// `spso2021` model.
#[derive(Clone)]
pub(crate) enum Subject<'a> {
    Flight(Problem),
    Spso(&'a Spso2021Model),
    /// A model of one's own ([`plan_model`]).
    Model(&'a dyn PathModel),
}

impl Subject<'_> {
    pub(super) fn bounds(&self) -> &Bounds {
        match self {
            Subject::Flight(p) => p.bounds(),
            Subject::Spso(m) => m.bounds(),
            Subject::Model(m) => m.bounds(),
        }
    }
    pub(super) fn graded(&self, x: &[f64]) -> (f64, f64) {
        match self {
            Subject::Flight(p) => p.graded(x),
            Subject::Spso(m) => m.graded(x),
            Subject::Model(m) => m.graded(x),
        }
    }
    pub(super) fn measure(&self, x: &[f64]) -> Measured {
        match self {
            Subject::Flight(p) => p.measure(x),
            Subject::Spso(m) => m.measure(x),
            Subject::Model(m) => model::measured_of(*m, x),
        }
    }
    pub(super) fn control_points(&self) -> usize {
        match self {
            Subject::Flight(p) => p.control_points(),
            Subject::Spso(m) => m.node_count(),
            Subject::Model(m) => m.control_points(),
        }
    }
}

impl optim::Constrained for Subject<'_> {
    fn bounds(&self) -> &Bounds {
        Subject::bounds(self)
    }
    fn graded(&self, x: &[f64]) -> (f64, f64) {
        Subject::graded(self, x)
    }
}

impl Subject<'_> {
    pub(super) fn endpoints(&self) -> (Point, Point) {
        match self {
            Subject::Flight(p) => p.endpoints(),
            Subject::Spso(m) => m.endpoints(),
            Subject::Model(m) => m.endpoints(),
        }
    }

    /// The lattice's view of the model, breaking none of the rules but `waived` (the
    /// `spso2021` model waives nothing).
    pub(super) fn segments(&self, waived: Waived) -> Box<dyn Segments + '_> {
        match self {
            Subject::Flight(p) => {
                Box::new(FlightSegments::new(&p.cost, p.sample_spacing(), waived))
            }
            Subject::Spso(m) => Box::new(SpsoSegments(m)),
            Subject::Model(m) => m.segments(),
        }
    }
}
