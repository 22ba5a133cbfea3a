//! Embedding the planner: load the built-in `paper` scenario, adjust it, plan with CGPSO,
//! and read the plan.
//!
//! Run with `cargo run --release -p agripath --example plan_paper`.

use agripath::{Algorithm, Planner};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A built-in scenario; `agripath_scenario::load(path)` reads a TOML file instead.
    let mut scenario = agripath_scenario::builtin("paper").ok_or("no built-in `paper`")?;
    scenario.planner.seed = 42;
    scenario.uav.min_agl_m = 60.0;

    // Validation happens here: a bad value comes back as an error naming its key.
    let planner = Planner::new(scenario)?;

    // Observers see every iteration; here, print every 20th.
    let mut progress = |s: &agripath::optim::IterationState| {
        if s.iteration.is_multiple_of(20) {
            println!("iteration {:>3}: best cost {:.5}", s.iteration, s.best_cost);
        }
    };
    let plan = planner
        .run(&agripath::Job::new(Algorithm::Cgpso, 42), &mut progress)
        .into_plan();

    println!(
        "feasible: {}, length {:.0} m, min clearance {:.1} m, max pitch {:.1} deg",
        plan.measured.feasible,
        plan.measured.length_m,
        plan.measured.min_clearance_m,
        plan.measured.max_pitch_deg
    );
    println!(
        "cost {:.4} = length {:.4} + collision {:.4} + threat {:.4} + elevation {:.4} + penalty {:.4}",
        plan.measured.cost.total,
        plan.measured.cost.length,
        plan.measured.cost.collision,
        plan.measured.cost.threat,
        plan.measured.cost.elevation,
        plan.measured.cost.penalty
    );
    println!(
        "converged at iteration {} after {:.3} s of {:.3} s",
        plan.run.converged_iteration, plan.run.converge_time_s, plan.run.time_s
    );
    for v in &plan.measured.violations {
        println!("violation: {}", v.message);
    }
    Ok(())
}
