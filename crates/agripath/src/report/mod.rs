//! What planning reports, as plain data: the [`Plan`] of one flight (what its path
//! [`Measured`], how the run went, [`RunSummary`]), the cost terms and violations, `auto`'s
//! stages, an inspection or coverage mission's tour, legs, flights and energy, and the
//! [`Outcome`] of a job. This layer computes nothing but the assembly of a plan from its
//! parts and the joining of legs into flights; the JSON contract (docs/contract.md) is the
//! serialisation of these types.

pub mod auto;
pub mod coverage;
pub mod mission;
mod outcome;
mod plan;
mod terms;

pub use outcome::Outcome;
pub use plan::{Measured, Plan, Progress, RunSummary};
pub use terms::{Breakdown, RawTerms, Violation, ViolationKind};
