//! `auto` on a model of one's own, through the public [`PathModel`] trait: a ground rover
//! on a 2D terrain of hills, whose cost is the energy of the climb rather than anything of
//! agripath's flight model, kept out of lakes.

use agripath::optim::{Bounds, Constrained};
use agripath::{plan_model, PathModel, PlannerSpec, Segments};

type Point = [f64; 3];

/// A rover crossing a 10 km x 6 km terrain from west to east: nodes `(x, y)` in the plane,
/// energy `length (1 + 8 |slope|)` sampled every 20 m, lakes it must keep out of.
struct Rover {
    nodes: usize,
    bounds: Bounds,
    start: Point,
    goal: Point,
    /// Hills: centre x, centre y, height, spread (m).
    hills: Vec<[f64; 4]>,
    /// Lakes: centre x, centre y, radius (m).
    lakes: Vec<[f64; 3]>,
}

impl Rover {
    fn new(nodes: usize) -> Self {
        let mut lo = Vec::new();
        let mut hi = Vec::new();
        for _ in 0..nodes {
            lo.extend([0.0, 0.0]);
            hi.extend([10_000.0, 6_000.0]);
        }
        Rover {
            nodes,
            bounds: Bounds::new(lo, hi),
            start: [500.0, 3_000.0, 0.0],
            goal: [9_500.0, 3_000.0, 0.0],
            hills: vec![
                [3_000.0, 4_500.0, 300.0, 900.0],
                [7_000.0, 1_500.0, 250.0, 800.0],
            ],
            // One lake across the straight line, a second closing most of the north.
            lakes: vec![[5_000.0, 3_000.0, 1_200.0], [5_500.0, 5_200.0, 900.0]],
        }
    }

    fn height(&self, x: f64, y: f64) -> f64 {
        self.hills
            .iter()
            .map(|h| {
                h[2] * (-((x - h[0]).powi(2) + (y - h[1]).powi(2)) / (2.0 * h[3] * h[3])).exp()
            })
            .sum()
    }

    /// Energy of the straight leg a-b.
    fn energy(&self, a: Point, b: Point) -> f64 {
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let steps = ((len / 20.0).ceil() as usize).max(1);
        let mut e = 0.0;
        let mut prev = self.height(a[0], a[1]);
        for k in 1..=steps {
            let t = k as f64 / steps as f64;
            let h = self.height(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
            let run = len / steps as f64;
            let slope = if run > 0.0 { (h - prev) / run } else { 0.0 };
            e += run * (1.0 + 8.0 * slope.abs());
            prev = h;
        }
        e
    }

    /// How far the leg a-b enters the lakes (0 when it stays out).
    fn intrusion(&self, a: Point, b: Point) -> f64 {
        self.lakes
            .iter()
            .map(|l| (l[2] - agripath::path::horizontal_distance(a, b, [l[0], l[1]])).max(0.0))
            .sum()
    }

    fn polyline(&self, x: &[f64]) -> Vec<Point> {
        let mut p = vec![self.start];
        p.extend(x.chunks_exact(2).map(|c| [c[0], c[1], 0.0]));
        p.push(self.goal);
        p
    }
}

impl Constrained for Rover {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn graded(&self, x: &[f64]) -> (f64, f64) {
        let p = self.polyline(x);
        let energy = p.windows(2).map(|w| self.energy(w[0], w[1])).sum();
        let wet = p.windows(2).map(|w| self.intrusion(w[0], w[1])).sum();
        (energy, wet)
    }
}

/// The lattice's view: a segment is allowed when it stays out of every lake, and costs its
/// energy; energy is never less than the distance, so the distance is an admissible bound.
struct RoverSegments<'a>(&'a Rover);

impl Segments for RoverSegments<'_> {
    fn frame(&self) -> (Point, Point) {
        ([0.0, 0.0, 0.0], [10_000.0, 6_000.0, 0.0])
    }
    fn clear(&mut self, p: Point) -> bool {
        self.0.intrusion(p, p) == 0.0
    }
    fn segment(&mut self, a: Point, b: Point) -> Option<f64> {
        (self.0.intrusion(a, b) == 0.0).then(|| self.0.energy(a, b))
    }
    fn lower_bound(&self, a: Point, b: Point) -> f64 {
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
    }
}

impl PathModel for Rover {
    fn endpoints(&self) -> (Point, Point) {
        (self.start, self.goal)
    }
    fn control_points(&self) -> usize {
        self.nodes
    }
    fn segments(&self) -> Box<dyn Segments + '_> {
        Box::new(RoverSegments(self))
    }
    /// Nodes at the polyline's corners when there are few enough (the rest halfway along
    /// its longest legs), else at even fractions of its length.
    fn fit(&self, waypoints: &[Point]) -> Vec<Vec<f64>> {
        let total = agripath::path::length(waypoints);
        let even: Vec<f64> = (1..=self.nodes)
            .flat_map(|k| {
                let target = total * k as f64 / (self.nodes + 1) as f64;
                let mut run = 0.0;
                for w in waypoints.windows(2) {
                    let l = agripath::path::length(w);
                    if run + l >= target {
                        let t = if l > 0.0 { (target - run) / l } else { 0.0 };
                        return [
                            w[0][0] + t * (w[1][0] - w[0][0]),
                            w[0][1] + t * (w[1][1] - w[0][1]),
                        ];
                    }
                    run += l;
                }
                [self.goal[0], self.goal[1]]
            })
            .collect();
        vec![even]
    }
    fn path(&self, x: &[f64]) -> Vec<Point> {
        self.polyline(x)
    }
}

#[test]
fn auto_plans_a_model_of_its_own_around_the_lakes() {
    let rover = Rover::new(6);
    // The straight line crosses the first lake: the planner has to find the way round.
    let straight: Vec<f64> = (1..=6)
        .flat_map(|k| [500.0 + 9_000.0 * k as f64 / 7.0, 3_000.0])
        .collect();
    assert!(rover.graded(&straight).1 > 0.0);

    let spec = PlannerSpec {
        particles: 40,
        ..PlannerSpec::default()
    };
    let plan = plan_model(&rover, &spec, 7, Some(20_000));
    assert!(plan.feasible, "violation {}", plan.violation);
    assert_eq!(rover.graded(&plan.decision), (plan.cost, 0.0));
    assert!(plan.evaluations <= 20_000);
    let stages: Vec<String> = plan
        .report
        .stages
        .iter()
        .map(|s| format!("{:?}", s.stage))
        .collect();
    assert!(stages.iter().any(|s| s == "Lattice"), "{stages:?}");
    assert!(stages.iter().any(|s| s == "Polish"), "{stages:?}");
    // Round the lake, either side: the detour by the south edge of the lake at its
    // closest (a polyline through (5000, 1800)) is the yardstick the plan must beat.
    let (start, goal) = rover.endpoints();
    let round = [start, [5_000.0, 1_700.0, 0.0], goal];
    let yardstick: f64 = round.windows(2).map(|w| rover.energy(w[0], w[1])).sum();
    assert!(
        plan.cost < yardstick,
        "plan {} against the detour's {yardstick}",
        plan.cost
    );
    assert_eq!(plan.path.first(), Some(&start));
    assert_eq!(plan.path.last(), Some(&goal));

    // The same seed plans the same path.
    let again = plan_model(&rover, &spec, 7, Some(20_000));
    assert_eq!(again.decision, plan.decision);
}

#[test]
fn the_flight_model_plans_through_the_same_public_entry() {
    let scenario = agripath_scenario::builtin("paper").expect("built in");
    let planner = agripath::Planner::new(scenario).expect("valid");
    let problem = planner.problem().expect("flight model");
    let plan = plan_model(problem, &planner.scenario().planner, 1, None);
    assert!(plan.feasible);
    // The command line's auto plan of paper costs about 1.35; the public entry lacks its
    // sampling stage, its margined lattice search and its growing fit, not its stages.
    assert!(plan.cost < 1.6, "{}", plan.cost);
}
