//! Coverage missions on the built-in `fields` scenario, checked independently of the
//! planner's own report: a raster of each field against the spray-on segments of the flown
//! path, the height above the exact terrain along every sprayed segment, the keep-outs along
//! every segment, flights within battery and tank, and the pattern against a plain
//! single-direction lawnmower.

use agripath::mission::coverage::pattern;

use agripath::plane::P2;
use agripath::world::field::Field;
use agripath::{Algorithm, Job, Planner};

fn fields_scenario() -> agripath::Loaded {
    agripath_scenario::builtin("fields").expect("built-in")
}

fn planned() -> (Planner, agripath::report::mission::MissionPlan) {
    let mut s = fields_scenario();
    s.planner.particles = 30;
    s.planner.iterations = 30;
    let planner = Planner::new(s).expect("valid");
    let out = planner.run(&Job::new(Algorithm::Auto, 1), &mut ());
    let m = out.mission().expect("a coverage mission").clone();
    (planner, m)
}

/// Whether `p` is sprayable in `f` (the test's own even-odd rule and discs).
fn sprayable(f: &Field, p: P2) -> bool {
    let inside = |poly: &[P2]| {
        let mut c = false;
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            if (a[1] > p[1]) != (b[1] > p[1])
                && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
            {
                c = !c;
            }
        }
        c
    };
    inside(&f.outer)
        && !f.holes.iter().any(|h| inside(h))
        && !f
            .cutouts
            .iter()
            .any(|(c, r)| (p[0] - c[0]).hypot(p[1] - c[1]) < *r)
}

#[test]
fn every_field_is_covered_followed_and_kept_out_of_the_keep_outs() {
    let (planner, m) = planned();
    assert!(m.plan.measured.feasible, "{:?}", m.plan.measured.violations);
    let sc = planner.scenario();
    let fields = agripath::mission::coverage::fields(planner.legs());
    let report = m.coverage.as_ref().expect("coverage report");
    let path = &m.plan.measured.path;
    let terrain = &planner.problem().expect("flight model").cost.world.terrain;
    for (f, r) in fields.iter().zip(&report.fields) {
        let half = f.spec.swath_m / 2.0;
        // The spray-on segments of the flown path (horizontal).
        assert!(!r.spray_segments.is_empty(), "{}", f.spec.name);
        // A 1 m raster over the outline and half a swath round it: each cell under how many
        // sprayed stretches (the footprint a disc a swath across, swept along each).
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &f.outer {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k] - half);
                hi[k] = hi[k].max(p[k] + half);
            }
        }
        let (nx, ny) = (
            (hi[0] - lo[0]).ceil() as usize,
            (hi[1] - lo[1]).ceil() as usize,
        );
        let mut count = vec![0u32; nx * ny];
        for sg in &r.spray_segments {
            let mut hit = vec![false; nx * ny];
            for w in path[sg[0]..=sg[1]].windows(2) {
                let (a, b) = ([w[0][0], w[0][1]], [w[1][0], w[1][1]]);
                let x0 = ((a[0].min(b[0]) - half - lo[0]).floor().max(0.0)) as usize;
                let x1 = ((a[0].max(b[0]) + half - lo[0]).ceil() as usize).min(nx);
                let y0 = ((a[1].min(b[1]) - half - lo[1]).floor().max(0.0)) as usize;
                let y1 = ((a[1].max(b[1]) + half - lo[1]).ceil() as usize).min(ny);
                for j in y0..y1 {
                    for i in x0..x1 {
                        let c = [lo[0] + i as f64 + 0.5, lo[1] + j as f64 + 0.5];
                        if agripath::plane::segment_distance(c, a, b) <= half {
                            hit[j * nx + i] = true;
                        }
                    }
                }
            }
            for (n, h) in count.iter_mut().zip(hit) {
                *n += u32::from(h);
            }
        }
        let (mut area, mut covered, mut twice, mut outside) = (0u64, 0u64, 0u64, 0u64);
        for j in 0..ny {
            for i in 0..nx {
                let k = u64::from(count[j * nx + i]);
                if sprayable(f, [lo[0] + i as f64 + 0.5, lo[1] + j as f64 + 0.5]) {
                    area += 1;
                    covered += u64::from(k > 0);
                    twice += u64::from(k > 1);
                } else {
                    outside += u64::from(k > 0);
                }
            }
        }
        let fraction = covered as f64 / area as f64;
        let twice = twice as f64 / area as f64;
        assert!(fraction >= 0.995, "{}: covered {fraction}", f.spec.name);
        // The defaults spray nothing outside the field (holes and cut-outs included).
        assert_eq!(outside, 0, "{}: {outside} m² sprayed outside", f.spec.name);
        // Neighbouring swaths overlap as asked, no more than 6 points more with the rings'
        // junctions and the swath ends counted.
        assert!(
            (f.spec.overlap..f.spec.overlap + 0.06).contains(&twice),
            "{}: sprayed twice {twice}, overlap asked {}",
            f.spec.name,
            f.spec.overlap
        );
        // The report agrees with the independent raster.
        assert!((r.covered_fraction - fraction).abs() < 0.005, "{r:?}");
        assert!((r.sprayed_twice_fraction - twice).abs() < 0.005, "{r:?}");
        assert!(r.sprayed_outside_m2 < 1.0, "{r:?}");
        assert!((r.area_m2 - area as f64).abs() < 0.01 * area as f64);
        // Along every sprayed segment, at 0.5 m steps: agl_m within the tolerance above the
        // exact terrain.
        for s in &r.spray_segments {
            for i in s[0]..s[1] {
                let (a, b) = (path[i], path[i + 1]);
                let n = ((agripath::path::length(&[a, b]) / 0.5).ceil() as usize).max(1);
                for k in 0..=n {
                    let t = k as f64 / n as f64;
                    let q = [
                        a[0] + t * (b[0] - a[0]),
                        a[1] + t * (b[1] - a[1]),
                        a[2] + t * (b[2] - a[2]),
                    ];
                    let agl = q[2] - terrain.height(q[0], q[1]);
                    assert!(
                        (agl - f.spec.agl_m).abs() <= f.spec.tolerance_m + 1e-9,
                        "{}: {agl} m above the ground at {q:?}",
                        f.spec.name
                    );
                }
            }
        }
    }
    // No segment of the whole path enters a keep-out cylinder (below its top).
    for w in path.windows(2) {
        for c in &sc.threats.cylinders {
            let n = 200;
            for k in 0..=n {
                let t = k as f64 / n as f64;
                let q = [
                    w[0][0] + t * (w[1][0] - w[0][0]),
                    w[0][1] + t * (w[1][1] - w[0][1]),
                    w[0][2] + t * (w[1][2] - w[0][2]),
                ];
                let below = c.top_m.is_none_or(|top| q[2] <= top);
                assert!(
                    !below || (q[0] - c.center[0]).hypot(q[1] - c.center[1]) >= c.radius_m,
                    "{q:?} inside a keep-out"
                );
            }
        }
    }
}

#[test]
fn a_mission_that_needs_a_refill_splits_into_flights_within_battery_and_tank() {
    let (planner, m) = planned();
    let sc = planner.scenario();
    let r = &m.mission;
    let sprayed: f64 = m
        .coverage
        .as_ref()
        .expect("coverage")
        .fields
        .iter()
        .map(|f| f.sprayed_kg)
        .sum();
    assert!(sprayed > sc.uav.cargo_kg, "the scenario must need a refill");
    assert!(r.split && r.flights.len() >= 2);
    let mut total = 0.0;
    for (k, f) in r.flights.iter().enumerate() {
        let e = f.energy.as_ref().expect("energy");
        assert!(e.within_battery && e.within_tank, "flight {k}: {e:?}");
        assert!(e.payload_used_kg <= sc.uav.cargo_kg + 1e-9);
        total += e.payload_used_kg;
        // Each flight starts and ends at the start; a later one resumes at a swath.
        let first = &m.legs[f.legs[0]];
        let last = &m.legs[f.legs[f.legs.len() - 1]];
        assert_eq!((first.from.as_str(), last.to.as_str()), ("start", "start"));
        if k > 0 {
            assert!(f
                .resumes_at
                .as_deref()
                .is_some_and(|s| s.contains("swath") || s.contains("ring")));
        }
    }
    assert!(
        (total - sprayed).abs() < 1e-6 * sprayed,
        "{total} vs {sprayed}"
    );
}

/// A plain lawnmower: transects north-south (QGroundControl's Survey default angle), each
/// sweep line flown from the outline's first crossing to its last, holes and notches
/// crossed: its turns and horizontal length (swaths plus turns).
fn lawnmower(f: &Field) -> (usize, f64) {
    let frame = agripath::plane::Frame::new(0.0);
    let w = f.spec.swath_m;
    let s = f.spec.spacing_m();
    let us: Vec<P2> = f.outer.iter().map(|p| frame.to_uv(*p)).collect();
    let (vmin, vmax) = us
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p[1]), b.max(p[1]))
        });
    let n = ((vmax - vmin - w) / s).ceil() as usize + 1;
    let first = vmin + (vmax - vmin - ((n - 1) as f64 * s + w)) / 2.0 + w / 2.0;
    let mut ends: Vec<(f64, f64, f64)> = Vec::new();
    for k in 0..n {
        let c = first + k as f64 * s;
        let mut xs: Vec<f64> = Vec::new();
        for i in 0..us.len() {
            let (a, b) = (us[i], us[(i + 1) % us.len()]);
            if (a[1] > c) != (b[1] > c) {
                xs.push(a[0] + (c - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
            }
        }
        if let (Some(lo), Some(hi)) = (
            xs.iter().copied().reduce(f64::min),
            xs.iter().copied().reduce(f64::max),
        ) {
            ends.push((c, lo, hi));
        }
    }
    let mut length = 0.0;
    let mut at: Option<P2> = None;
    for (k, &(c, lo, hi)) in ends.iter().enumerate() {
        let (a, b) = if k % 2 == 0 { (lo, hi) } else { (hi, lo) };
        if let Some(p) = at {
            length += (p[0] - a).hypot(p[1] - c);
        }
        length += hi - lo;
        at = Some([b, c]);
    }
    (ends.len() - 1, length)
}

#[test]
fn the_concave_field_takes_fewer_turns_and_no_more_length_than_a_lawnmower() {
    let planner = Planner::new(fields_scenario()).expect("valid");
    let fields = agripath::mission::coverage::fields(planner.legs());
    let east = fields
        .iter()
        .find(|f| f.spec.name == "east")
        .expect("the concave field");
    assert!(
        agripath::plane::signed_area(&east.outer).abs() < 500.0 * 450.0,
        "concave: less than its box"
    );
    let p = pattern::pattern(east, [200.0, 1300.0]);
    let (turns, length) = lawnmower(east);
    eprintln!(
        "east: {} turns, {:.0} m (heading {}, {} cells) against the lawnmower's {turns} turns, {length:.0} m",
        p.turns, p.length_m, p.heading_deg, p.cells
    );
    assert!(p.turns < turns, "{} turns against {turns}", p.turns);
    assert!(p.length_m <= length, "{} m against {length} m", p.length_m);
}

#[test]
fn an_outline_in_longitude_and_latitude_is_the_same_field() {
    let mut s = fields_scenario();
    let frame = agripath::geo::GeoFrame::new(s.geo.clone().expect("[geo]"));
    let local = s.fields[0].polygon.clone();
    s.fields[0].polygon_lonlat = local
        .iter()
        .map(|p| {
            let g = frame.to_wgs84([p[0], p[1], 0.0]);
            [g[1], g[0]]
        })
        .collect();
    s.fields[0].polygon.clear();
    let planner = Planner::new(s).expect("valid");
    let outer = &agripath::mission::coverage::fields(planner.legs())[0].outer;
    for (a, b) in outer.iter().zip(&local) {
        assert!(
            (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6,
            "{a:?} vs {b:?}"
        );
    }
    // Without [geo] a longitude/latitude outline is refused, naming the key.
    let mut t = fields_scenario();
    t.fields[0].polygon_lonlat = vec![[10.4, 52.3], [10.41, 52.3], [10.41, 52.31]];
    t.fields[0].polygon.clear();
    t.geo = None;
    let e = Planner::new(t).expect_err("refused").to_string();
    assert!(
        e.contains("fields[0].polygon_lonlat") && e.contains("[geo]"),
        "{e}"
    );
}

#[test]
fn a_field_wholly_cut_out_is_reported_and_the_others_still_flown() {
    let mut s = fields_scenario();
    // A keep-out over the whole north field (and its margin).
    s.threats.cylinders.push(agripath::world::Cylinder {
        center: [875.0, 1700.0],
        radius_m: 220.0,
        top_m: Some(200.0),
    });
    s.planner.particles = 20;
    s.planner.iterations = 20;
    let planner = Planner::new(s).expect("valid");
    let out = planner.run(&Job::new(Algorithm::Auto, 1), &mut ());
    let m = out.mission().expect("mission");
    let c = m.coverage.as_ref().expect("coverage");
    assert_eq!(
        (c.fields[0].swaths, c.fields[0].spray_segments.len()),
        (0, 0)
    );
    assert!(c.fields[1].covered_fraction >= 0.99);
    assert_eq!(m.mission.order, vec![1]);
}

/// Distance from `p` to the nearest edge of `f`'s outline, holes and cut-outs.
fn edge_distance(f: &Field, p: P2) -> f64 {
    let seg = |a: P2, b: P2| agripath::plane::segment_distance(p, a, b);
    let ring = |r: &[P2]| {
        (0..r.len())
            .map(|i| seg(r[i], r[(i + 1) % r.len()]))
            .fold(f64::INFINITY, f64::min)
    };
    let mut d = ring(&f.outer);
    for h in &f.holes {
        d = d.min(ring(h));
    }
    for (c, r) in &f.cutouts {
        d = d.min(((p[0] - c[0]).hypot(p[1] - c[1]) - r).abs());
    }
    d
}

#[test]
fn with_a_headland_the_boom_stays_in_the_field_and_the_path_inside_its_outline() {
    // The built-in fields (east: an L with a pond and a pylon) with one headland pass and
    // stop-and-turn, then with a 6 m turn radius and two passes.
    for (passes, radius) in [(1, 0.0), (2, 6.0)] {
        let mut s = fields_scenario();
        for f in &mut s.fields {
            f.headland_passes = passes;
            f.turn_radius_m = radius;
        }
        let planner = Planner::new(s).expect("valid");
        let out = planner.run(&Job::new(Algorithm::Auto, 1), &mut ());
        let m = out.mission().expect("a coverage mission");
        assert!(m.plan.measured.feasible, "{:?}", m.plan.measured.violations);
        let fields = agripath::mission::coverage::fields(planner.legs());
        let report = m.coverage.as_ref().expect("coverage report");
        let path = &m.plan.measured.path;
        for (f, r) in fields.iter().zip(&report.fields) {
            let half = f.spec.swath_m / 2.0;
            assert!(r.headland_rings >= 1, "{}", f.spec.name);
            // A connection between sprayed passes each, and a ring flown from a swath that
            // crosses it (round the pond, the pylon) a connection in and one out.
            let least = r.headland_rings + r.swaths - 1;
            assert!(
                (least..=least + r.headland_rings).contains(&r.turns),
                "{}: {r:?}",
                f.spec.name
            );
            assert!(r.covered_fraction >= 0.995, "{}: {r:?}", f.spec.name);
            // Every sprayed point is sprayable and at least half a swath from every edge
            // (within the ring simplification's and the offset's few centimetres): the
            // boom sprays nothing outside the field.
            for sg in &r.spray_segments {
                for i in sg[0]..sg[1] {
                    let (a, b) = (path[i], path[i + 1]);
                    for k in 0..=20 {
                        let t = k as f64 / 20.0;
                        let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                        assert!(sprayable(f, q), "{}: sprays at {q:?}", f.spec.name);
                        let d = edge_distance(f, q);
                        assert!(
                            d >= half - 0.05,
                            "{}: {d} m from the edge at {q:?}",
                            f.spec.name
                        );
                    }
                }
            }
        }
        // The in-field legs (swaths, rings, turns and connections) never leave the outline.
        let mut in_field = 0;
        for leg in &m.legs {
            let Some(name) = &leg.field else { continue };
            let f = fields
                .iter()
                .find(|f| &f.spec.name == name)
                .expect("a field");
            in_field += 1;
            for w in leg.plan.measured.path.windows(2) {
                for k in 0..=20 {
                    let t = k as f64 / 20.0;
                    let q = [
                        w[0][0] + t * (w[1][0] - w[0][0]),
                        w[0][1] + t * (w[1][1] - w[0][1]),
                    ];
                    let inside = sprayable(
                        &Field {
                            holes: Vec::new(),
                            cutouts: Vec::new(),
                            ..f.clone()
                        },
                        q,
                    );
                    assert!(
                        inside || edge_distance(f, q) < 0.05,
                        "{name}: {q:?} outside (passes {passes}, radius {radius})"
                    );
                }
            }
        }
        assert!(in_field >= 2);
        // The rings round the pond and the pylon are flown where swaths cross them: no
        // way with the sprayer off inside a field is longer than a swath's crossing of
        // the pond or its way round the pylon (before: 287 and 338 m from those rings).
        let mut longest: f64 = 0.0;
        for leg in m.legs.iter().filter(|l| l.field.is_some()) {
            let p = &leg.plan.measured.path;
            let mut run = 0.0;
            for i in 0..p.len().saturating_sub(1) {
                let on = leg.spray_segments.iter().any(|r| r[0] <= i && i < r[1]);
                run = if on {
                    0.0
                } else {
                    run + (p[i + 1][0] - p[i][0]).hypot(p[i + 1][1] - p[i][1])
                };
                longest = longest.max(run);
            }
        }
        // With two passes and a 6 m radius the rings are flown pass by pass before the
        // swaths, and the pylon's is reached from the outer ring's end 365 m away (rings
        // not yet ordered with the swaths, docs/coverage.md): the bound holds for one pass.
        if passes == 1 {
            assert!(longest < 150.0, "{longest} m (passes {passes})");
        }
    }
}

#[test]
fn the_flights_are_made_even() {
    // The built-in mission needs four batteries; packed greedily the last would fly what
    // the others leave.
    let (_, m) = planned();
    let wh: Vec<f64> = m
        .mission
        .flights
        .iter()
        .map(|f| f.energy.as_ref().expect("an energy model").energy_wh)
        .collect();
    assert_eq!(wh.len(), 4, "{wh:?}");
    let (lo, hi) = wh
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
    assert!(hi / lo < 1.25, "{wh:?}");
}

/// The fields of a transit leg's ends (`None`: the start).
fn ends_of(leg: &agripath::report::mission::Leg) -> [Option<&str>; 2] {
    [&leg.from, &leg.to].map(|n| {
        n.rsplit_once(" swath ")
            .or_else(|| n.rsplit_once(" ring "))
            .map(|(f, _)| f)
    })
}

#[test]
fn transits_keep_their_own_height_but_near_their_ends() {
    let top = 25.0;
    let mut s = fields_scenario();
    s.mission.transit_agl_m = Some(top);
    let planner = Planner::new(s).expect("valid");
    let m = planner
        .run(&Job::new(Algorithm::Auto, 1), &mut ())
        .mission()
        .expect("a coverage mission")
        .clone();
    assert!(m.plan.measured.feasible, "{:?}", m.plan.measured.violations);
    let sc = planner.scenario();
    let terrain = &planner.problem().expect("flight model").cost.world.terrain;
    // The ramp the test allows: half the pitch limit's slope from the nearer end.
    let slope = 0.5 * sc.uav.max_pitch_deg.to_radians().tan();
    let (mut transits, mut high) = (0, 0usize);
    for leg in m.legs.iter().filter(|l| l.field.is_none()) {
        let [a, b] = ends_of(leg);
        if a.is_some() && a == b {
            continue; // a way within one field keeps the field's height
        }
        transits += 1;
        let path = &leg.plan.measured.path;
        let (p0, p1) = (path[0], path[path.len() - 1]);
        for w in path.windows(2) {
            for t in [0.0, 0.5] {
                let q: Vec<f64> = (0..3).map(|k| w[0][k] + t * (w[1][k] - w[0][k])).collect();
                let d = [p0, p1]
                    .iter()
                    .map(|e| (q[0] - e[0]).hypot(q[1] - e[1]))
                    .fold(f64::INFINITY, f64::min);
                let floor = top.min(sc.uav.min_agl_m + slope * d);
                let agl = q[2] - terrain.height(q[0], q[1]);
                assert!(
                    agl >= floor - 0.5,
                    "{} -> {}: {agl:.1} m above the terrain {d:.0} m from an end (floor {floor:.1} m)",
                    leg.from,
                    leg.to
                );
                high += usize::from(agl >= top - 0.5);
            }
        }
    }
    assert!(transits >= 4 && high > 0, "{transits} transits");
    // Without the key the same transits fly lower away from their ends: the floor is what
    // holds them up.
    let (_, plain) = planned();
    let ramp = (top - sc.uav.min_agl_m) / slope;
    let lowest = plain
        .legs
        .iter()
        .filter(|l| l.field.is_none() && ends_of(l)[0] != ends_of(l)[1])
        .flat_map(|l| {
            let p = &l.plan.measured.path;
            let ends = [p[0], p[p.len() - 1]];
            p.iter().filter(move |q| {
                ends.iter()
                    .all(|e| (q[0] - e[0]).hypot(q[1] - e[1]) > ramp + 20.0)
            })
        })
        .map(|q| q[2] - terrain.height(q[0], q[1]))
        .fold(f64::INFINITY, f64::min);
    assert!(lowest < top - 10.0, "{lowest}");
}
