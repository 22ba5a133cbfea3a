//! End-to-end tests through the real `agripath` binary, one module per subcommand, all in
//! one test binary (one link, one run). `common` holds the shared command builder and the
//! small-run preset.

mod common;

mod batch;
mod compare;
mod constraints;
mod coverage_truth;
mod evaluate;
mod export;
mod figures;
mod hostile;
mod json_pins;
mod mission;
mod pins;
mod plan;
mod scenario;
mod third_round;
