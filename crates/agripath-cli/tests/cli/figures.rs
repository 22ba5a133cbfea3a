//! Figures and the 3D view of plans and comparisons.

use crate::common::*;

#[test]
fn plan_and_compare_draw_their_figures() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("plan");
    let o = agripath(&[
        "plan",
        "-q",
        "--particles",
        "30",
        "--iterations",
        "30",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let track = [220, 20, 60];
    for name in [
        "environment",
        "path-3d",
        "top-view",
        "profile",
        "convergence",
    ] {
        let img = figure(&out.join(format!("{name}.png")));
        if name != "environment" {
            assert!(
                has_colour(&img, track) || name == "profile",
                "{name}: the path's colour is missing"
            );
        }
    }
    // The environment figure has no path; the profile draws the path in the second colour.
    assert!(!has_colour(&figure(&out.join("environment.png")), track));
    assert!(has_colour(&figure(&out.join("profile.png")), [30, 90, 230]));
    let names: Vec<String> = std::fs::read_dir(&out)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");

    let cmp = dir.path().join("cmp");
    let o = agripath(&[
        "compare",
        "-q",
        "--algos",
        "pso,cgpso",
        "--runs",
        "3",
        "--particles",
        "20",
        "--iterations",
        "15",
        "--no-reference",
        "--out",
        cmp.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in [
        "paths-top-view",
        "paths-3d",
        "convergence",
        "cost-boxplot",
        "length-boxplot",
    ] {
        let img = figure(&cmp.join(format!("{name}.png")));
        // One colour per algorithm: the first two of the palette.
        assert!(has_colour(&img, track), "{name}: pso's colour missing");
        assert!(
            has_colour(&img, [30, 90, 230]),
            "{name}: cgpso's colour missing"
        );
    }
}

#[test]
fn view_pages_are_self_contained_and_carry_the_scene() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("plan");
    let o = agripath(&[
        "plan",
        "-q",
        "--particles",
        "20",
        "--iterations",
        "10",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("view.html")).expect("view.html");
    assert!(
        !html.contains("<script src"),
        "the page must not load anything"
    );
    assert!(
        html.contains("Plotly.newPlot") && html.len() > 1_000_000,
        "plotly is embedded"
    );
    for needle in [
        "\"terrain\"",
        "\"radar 0\"",
        "\"keep-out 2\"",
        "\"cgpso\"",
        "AGL %{customdata",
        "elevation",
    ] {
        assert!(html.contains(needle), "{needle} missing");
    }
    // From a plan file, and from a comparison folder.
    let again = dir.path().join("again.html");
    let o = agripath(&[
        "view",
        out.join("plan.json").to_str().expect("utf-8"),
        "-o",
        again.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cmp = dir.path().join("cmp");
    let o = agripath(&[
        "compare",
        "-q",
        "--algos",
        "pso,de",
        "--runs",
        "2",
        "--particles",
        "12",
        "--iterations",
        "5",
        "--no-reference",
        "--out",
        cmp.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let page = std::fs::read_to_string(cmp.join("view.html")).expect("view.html");
    assert!(page.contains("\"pso\"") && page.contains("\"de\""));
    let o = agripath(&[
        "view",
        cmp.to_str().expect("utf-8"),
        "-o",
        dir.path().join("c.html").to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = agripath(&[
        "view",
        dir.path().join("nothing.json").to_str().expect("utf-8"),
    ]);
    assert!(!o.status.success());
}
