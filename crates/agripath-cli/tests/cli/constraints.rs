//! `planner.constraints`: how the optimizers treat the model's rules.

use crate::common::*;

fn plan(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["spso-christmas", "--algo", "pso", "--seed", "2", "--quiet"];
    all.extend_from_slice(args);
    plan_json(&all)
}

#[test]
fn the_rules_lead_pso_to_a_feasible_path_where_the_flat_penalty_leaves_it_stuck() {
    // Seed 2 of the 30 in docs/results.md: PSO under the reference's flat 1e15 ends
    // infeasible; under the epsilon method (the default) and Deb's rules it ends feasible.
    let penalty = plan(&["--set", "planner.constraints=\"penalty\""]);
    assert_eq!(penalty["feasible"], false, "{}", penalty["cost"]);
    assert_eq!(penalty["cost"]["total"].as_f64(), Some(1e15));
    for method in ["", "planner.constraints=\"feasibility\""] {
        let v = if method.is_empty() {
            plan(&[])
        } else {
            plan(&["--set", method])
        };
        assert_eq!(v["feasible"], true, "{method}: {}", v["cost"]);
        let cost = v["cost"]["total"].as_f64().expect("cost");
        assert!(cost < 1e5, "{method}: {cost}");
        // The history is told in the model's units and ends at the plan's cost.
        let history = v["history"].as_array().expect("history");
        assert_eq!(history.last().and_then(|h| h.as_f64()), Some(cost));
    }
}

#[test]
fn an_unknown_method_is_refused_naming_the_key_and_the_choices() {
    let o = agripath(&[
        "plan",
        "paper",
        "--set",
        "planner.constraints=\"deb\"",
        "--quiet",
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("planner.constraints") && e.contains("`penalty`, `feasibility`, `epsilon`"),
        "{e}"
    );
}
