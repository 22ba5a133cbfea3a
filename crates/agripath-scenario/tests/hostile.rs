//! Random bytes and random mutations of a valid scenario never panic the loader, and
//! whatever it accepts is a valid scenario that plans without panicking.

use proptest::prelude::*;

fn paper() -> &'static str {
    agripath_scenario::builtin_text("paper").expect("built-in")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_text_is_refused_or_valid(text in "\\PC{0,400}") {
        if let Ok(s) = agripath_scenario::parse(&text, "random.toml") {
            prop_assert!(s.validate().is_ok());
        }
    }

    #[test]
    fn mutated_scenarios_never_panic(
        edits in proptest::collection::vec((0usize..4000, 0u8..4, "[-0-9a-z.=\\[\\]\" \\n]{0,6}"), 1..6)
    ) {
        let mut text = paper().to_string();
        for (pos, kind, s) in edits {
            let mut at = pos % text.len().max(1);
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            match kind {
                0 => text.insert_str(at, &s),
                1 => {
                    let mut end = (at + s.len() + 1).min(text.len());
                    while !text.is_char_boundary(end) {
                        end -= 1;
                    }
                    text.replace_range(at..end, "");
                }
                _ => {
                    let mut end = (at + s.len()).min(text.len());
                    while !text.is_char_boundary(end) {
                        end -= 1;
                    }
                    text.replace_range(at..end, &s);
                }
            }
        }
        match agripath_scenario::parse(&text, "mutated.toml") {
            Ok(mut s) => {
                // Accepted: it must plan without panicking (a tiny budget keeps this fast).
                s.planner.particles = 4;
                s.planner.iterations = 2;
                s.terrain.grid_m = s.terrain.grid_m.max(100.0);
                if let Ok(planner) = agripath::Planner::new(s) {
                    let plan = planner.plan(&mut ()).into_plan();
                    prop_assert!(plan.measured.cost.total.is_finite());
                }
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("mutated.toml"), "{}", msg);
            }
        }
    }
}
