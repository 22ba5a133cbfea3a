//! Validation of a loaded scenario: one checker per section of the document, each adding
//! every problem it finds with its key path; [`validate`] runs them in the document's order.
//! Checks that need the data the files hold (the elevation model's coverage and voids, the
//! obstacle grid, the pixels of a `spso2021` DEM) read it from [`Data`].

mod outlines;

use super::{CostKind, Data, Scenario};
use crate::error::{Invalid, InvalidScenario};
use crate::fmt::num;

/// Largest swarm, iteration count and control-point count accepted.
pub const MAX_PARTICLES: usize = 100_000;
/// See [`MAX_PARTICLES`].
pub const MAX_ITERATIONS: usize = 1_000_000;
/// See [`MAX_PARTICLES`].
pub const MAX_CONTROL_POINTS: usize = 64;
/// Smallest sample spacing accepted, metres (finer would only multiply the work).
pub const MIN_SAMPLE_SPACING_M: f64 = 1.0;
/// Largest number of height-field cells the terrain grid may need.
pub const MAX_GRID_CELLS: f64 = 64.0e6;
/// Largest coordinate of the local frame (space, centres, positions), metres: 10,000 km.
pub const MAX_COORDINATE: f64 = 1.0e7;
/// Largest altitude, height or depth (ceilings, heights above the ground, mountain heights,
/// the datum), metres.
pub const MAX_HEIGHT_M: f64 = 1.0e5;
/// Largest mass (UAV, cargo, a dose), kg.
pub const MAX_MASS_KG: f64 = 10_000.0;
/// Largest speed (cruise, coverage, wind, airspeed), m/s.
pub const MAX_SPEED_MPS: f64 = 150.0;
/// Longest path or range, metres: 1,000 km.
pub const MAX_RANGE_M: f64 = 1.0e6;
/// Most wind layers.
pub const MAX_WIND_LAYERS: usize = 64;

/// Collects validation failures, each with its key path.
pub(crate) struct Checker {
    errors: Vec<Invalid>,
}

impl Checker {
    fn fail(&mut self, key: impl Into<String>, reason: impl Into<String>) {
        self.errors.push(Invalid {
            key: key.into(),
            reason: reason.into(),
        });
    }

    /// A finite number; returns whether it was.
    fn finite(&mut self, key: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(key, format!("must be a finite number, got {}", num(v)));
            false
        }
    }

    fn all_finite(&mut self, key: &str, vs: &[f64]) -> bool {
        for (i, v) in vs.iter().enumerate() {
            if !v.is_finite() {
                self.fail(
                    key,
                    format!("element {i} must be a finite number, got {}", num(*v)),
                );
                return false;
            }
        }
        true
    }

    fn non_negative(&mut self, key: &str, v: f64) {
        if self.finite(key, v) && v < 0.0 {
            self.fail(key, format!("must be 0 or more, got {}", num(v)));
        }
    }

    /// A finite number in `[lo, hi]` (`(lo, hi]` when `open_lo`), `unit` after the bounds
    /// in the message; returns whether it was.
    fn within(&mut self, key: &str, v: f64, lo: f64, hi: f64, unit: &str, open_lo: bool) -> bool {
        if !self.finite(key, v) {
            return false;
        }
        let low_ok = if open_lo { v > lo } else { v >= lo };
        if low_ok && v <= hi {
            return true;
        }
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        let lo_text = if open_lo {
            format!("greater than {}", num(lo))
        } else {
            num(lo)
        };
        // The value told apart from the bound it broke.
        let got = crate::fmt::num_beside(v, if v > hi { hi } else { lo });
        let text = if open_lo {
            format!("must be {lo_text} and at most {}{unit}, got {got}", num(hi))
        } else {
            format!("must be between {lo_text} and {}{unit}, got {got}", num(hi))
        };
        self.fail(key, text);
        false
    }

    /// A number in `[lo, hi]`.
    fn between(&mut self, key: &str, v: f64, lo: f64, hi: f64, unit: &str) -> bool {
        self.within(key, v, lo, hi, unit, false)
    }

    /// An altitude or height within ±[`MAX_HEIGHT_M`] metres.
    fn altitude(&mut self, key: &str, v: f64) -> bool {
        self.between(key, v, -MAX_HEIGHT_M, MAX_HEIGHT_M, "m")
    }

    /// A number above 0 and at most `hi`.
    fn positive_to(&mut self, key: &str, v: f64, hi: f64, unit: &str) -> bool {
        self.within(key, v, 0.0, hi, unit, true)
    }

    /// A number in `[0, hi]`.
    fn up_to(&mut self, key: &str, v: f64, hi: f64, unit: &str) -> bool {
        self.within(key, v, 0.0, hi, unit, false)
    }

    /// Every element finite and within `±limit`.
    fn coords(&mut self, key: &str, vs: &[f64], limit: f64) -> bool {
        if !self.all_finite(key, vs) {
            return false;
        }
        for (i, v) in vs.iter().enumerate() {
            if v.abs() > limit {
                self.fail(
                    key,
                    format!(
                        "element {i} must be between -{} and {}, got {}",
                        num(limit),
                        num(limit),
                        num(*v)
                    ),
                );
                return false;
            }
        }
        true
    }

    fn range(&mut self, key: &str, r: [f64; 2]) -> bool {
        if !self.coords(key, &r, MAX_COORDINATE) {
            return false;
        }
        if r[0] >= r[1] {
            self.fail(
                key,
                format!(
                    "is an inverted or empty range: {} is not below {}",
                    num(r[0]),
                    num(r[1])
                ),
            );
            return false;
        }
        true
    }

    fn count(&mut self, key: &str, v: usize, lo: usize, hi: usize) {
        if v < lo || v > hi {
            self.fail(key, format!("must be between {lo} and {hi}, got {v}"));
        }
    }
}

/// Most mountains a scenario may hold (the height field's build grows with their reach).
pub const MAX_MOUNTAINS: usize = 10_000;
/// Most keep-out cylinders a scenario may hold.
pub const MAX_CYLINDERS: usize = 100_000;
/// Most radars a scenario may hold (every path sample is scored against each one in reach).
pub const MAX_RADARS: usize = 1_000;

/// Checks every value of `s` with the data `d` its files hold. On failure returns all
/// problems found, each naming its key path (`uav.max_pitch_deg`,
/// `terrain.mountains[2].spread_m`).
pub(crate) fn validate(s: &Scenario, d: &Data) -> Result<(), InvalidScenario> {
    let mut c = Checker { errors: Vec::new() };
    let space_ok = space(s, &mut c);
    uav(s, space_ok, &mut c);
    terrain(s, d, space_ok, &mut c);
    threats(s, &mut c);
    geo(s, &mut c);
    planner(s, &mut c);
    weights(s, &mut c);
    if s.cost.model == CostKind::Spso2021 {
        spso2021(s, d, &mut c);
    } else {
        mission(s, d, &mut c);
        // Endpoints: inside the space, under the ceiling, clear of terrain and cylinders.
        // These need a sane space and terrain, so only run them when nothing above failed.
        if c.errors.is_empty() {
            endpoints(s, d, &mut c);
        }
        if c.errors.is_empty() {
            reach(s, &mut c);
        }
    }
    if c.errors.is_empty() {
        Ok(())
    } else {
        Err(InvalidScenario { errors: c.errors })
    }
}

/// The name and the planning box; returns whether the box is sane.
fn space(s: &Scenario, c: &mut Checker) -> bool {
    if s.name.trim().is_empty() {
        c.fail("name", "must not be empty");
    }
    let sx = c.range("space.x", s.space.x);
    let sy = c.range("space.y", s.space.y);
    let sz = c.range("space.z", s.space.z);
    sx && sy && sz
}

/// `[uav]`: mass, cargo, range, height band, ceiling, pitch (eq. 1-6).
fn uav(s: &Scenario, space_ok: bool, c: &mut Checker) {
    let u = &s.uav;
    c.positive_to("uav.mass_kg", u.mass_kg, MAX_MASS_KG, "kg");
    c.up_to("uav.cargo_kg", u.cargo_kg, MAX_MASS_KG, "kg");
    c.up_to("uav.max_cargo_kg", u.max_cargo_kg, MAX_MASS_KG, "kg");
    if u.cargo_kg.is_finite() && u.max_cargo_kg.is_finite() && u.cargo_kg > u.max_cargo_kg {
        c.fail(
            "uav.cargo_kg",
            format!(
                "cargo of {} kg exceeds the UAV's maximum cargo of {} kg (eq. 4: n <= n_max)",
                num(u.cargo_kg),
                num(u.max_cargo_kg)
            ),
        );
    }
    c.positive_to("uav.max_path_m", u.max_path_m, MAX_RANGE_M, "m");
    c.up_to("uav.min_agl_m", u.min_agl_m, MAX_HEIGHT_M, "m");
    if c.altitude("uav.max_alt_m", u.max_alt_m) && space_ok && u.max_alt_m <= s.space.z[0] {
        c.fail(
            "uav.max_alt_m",
            format!(
                "ceiling {} m is not above the bottom of the space ({} m)",
                num(u.max_alt_m),
                num(s.space.z[0])
            ),
        );
    }
    if let Some(m) = u.max_agl_m {
        if c.up_to("uav.max_agl_m", m, MAX_HEIGHT_M, "m") && m <= u.min_agl_m {
            c.fail(
                "uav.max_agl_m",
                format!(
                    "must be above uav.min_agl_m ({} m), got {}",
                    num(u.min_agl_m),
                    num(m)
                ),
            );
        }
    }
    if let Some(e) = &u.energy {
        let before = c.errors.len();
        energy(e, c);
        // Each constant in range, the model as a whole must give finite powers: at the
        // take-off mass, in a hover and at the largest airspeed climbing.
        let mass = u.mass_kg + u.cargo_kg;
        if c.errors.len() == before && mass.is_finite() {
            for (what, p) in [
                ("in a hover", e.power_w(0.0, 0.0, mass)),
                (
                    "at max_airspeed_mps climbing 10 m/s",
                    e.power_w(e.max_airspeed_mps, 10.0, mass),
                ),
            ] {
                if !(p.is_finite() && p > 0.0) {
                    c.fail(
                        "uav.energy",
                        format!(
                            "the power model gives {} W {what} for {} kg: its constants do not describe a UAV that flies",
                            num(p),
                            num(mass)
                        ),
                    );
                    break;
                }
            }
        }
    }
    if c.finite("uav.max_pitch_deg", u.max_pitch_deg)
        && !(u.max_pitch_deg > 0.0 && u.max_pitch_deg < 90.0)
    {
        c.fail(
            "uav.max_pitch_deg",
            format!(
                "must be between 0 and 90 degrees (exclusive), got {}",
                num(u.max_pitch_deg)
            ),
        );
    }
}

/// `[uav.energy]`: the battery and the power model's constants.
fn energy(e: &crate::world::energy::EnergySpec, c: &mut Checker) {
    // Above 0 and at most: a 1 MWh battery, 10 m rotors, the speed of sound at the tips,
    // three times sea-level air, an airliner's cruise.
    for (key, v, hi, unit) in [
        ("battery_wh", e.battery_wh, 1.0e6, "Wh"),
        ("solidity", e.solidity, f64::MAX, ""),
        ("profile_drag", e.profile_drag, 1.0, ""),
    ] {
        c.positive_to(&format!("uav.energy.{key}"), v, hi, unit);
    }
    // What the power model divides by has a floor too.
    for (key, v, lo, hi, unit) in [
        ("rotor_radius_m", e.rotor_radius_m, 0.01, 10.0, "m"),
        ("tip_speed_mps", e.tip_speed_mps, 1.0, 343.0, "m/s"),
        ("air_density", e.air_density, 0.01, 3.0, "kg/m³"),
        (
            "max_airspeed_mps",
            e.max_airspeed_mps,
            0.1,
            MAX_SPEED_MPS,
            "m/s",
        ),
    ] {
        c.between(&format!("uav.energy.{key}"), v, lo, hi, unit);
    }
    for (key, v, hi, unit) in [
        ("induced_correction", e.induced_correction, 10.0, ""),
        ("drag_area_m2", e.drag_area_m2, 100.0, "m²"),
    ] {
        c.up_to(&format!("uav.energy.{key}"), v, hi, unit);
    }
    // Shares: the reserve may be 0 but not all of the battery; the others above 0, at most 1.
    for (key, v, reserve) in [
        ("usable_fraction", e.usable_fraction, false),
        ("efficiency", e.efficiency, false),
        ("reserve_fraction", e.reserve_fraction, true),
    ] {
        let key = format!("uav.energy.{key}");
        if c.finite(&key, v) {
            let (ok, range) = if reserve {
                ((0.0..1.0).contains(&v), "[0, 1)")
            } else {
                (v > 0.0 && v <= 1.0, "(0, 1]")
            };
            if !ok {
                c.fail(
                    key,
                    format!("must be a fraction in {range}, got {}", num(v)),
                );
            }
        }
    }
    if e.solidity.is_finite() && e.solidity >= 1.0 {
        c.fail(
            "uav.energy.solidity",
            format!(
                "blade area over disc area must be below 1, got {}",
                num(e.solidity)
            ),
        );
    }
    c.count("uav.energy.rotors", e.rotors as usize, 1, 64);
}

/// `[wind]`: speeds, directions and the altitude layers in rising order.
fn wind(s: &Scenario, c: &mut Checker) {
    let Some(w) = &s.wind else { return };
    c.up_to("wind.speed_mps", w.speed_mps, MAX_SPEED_MPS, "m/s");
    c.finite("wind.from_deg", w.from_deg);
    if w.layers.len() > MAX_WIND_LAYERS {
        c.fail(
            "wind.layers",
            format!("at most {MAX_WIND_LAYERS} layers, got {}", w.layers.len()),
        );
        return;
    }
    let mut below = f64::NEG_INFINITY;
    for (i, l) in w.layers.iter().enumerate() {
        let key = format!("wind.layers[{i}]");
        c.up_to(
            &format!("{key}.speed_mps"),
            l.speed_mps,
            MAX_SPEED_MPS,
            "m/s",
        );
        c.finite(&format!("{key}.from_deg"), l.from_deg);
        if c.altitude(&format!("{key}.above_m"), l.above_m) {
            if l.above_m <= below {
                c.fail(
                    format!("{key}.above_m"),
                    format!(
                        "layers must rise: {} m is not above the previous layer's {} m",
                        num(l.above_m),
                        num(below)
                    ),
                );
            }
            below = l.above_m;
        }
    }
    if s.uav.energy.is_none() {
        c.fail(
            "wind",
            "wind only changes energy: give [uav.energy] too (or remove [wind])",
        );
    }
}

/// `[terrain]`: base, height-field grid, the elevation model and the mountains.
fn terrain(s: &Scenario, d: &Data, space_ok: bool, c: &mut Checker) {
    let t = &s.terrain;
    c.altitude("terrain.base_m", t.base_m);
    c.positive_to("terrain.grid_m", t.grid_m, MAX_COORDINATE, "m");
    if space_ok && t.grid_m.is_finite() && t.grid_m > 0.0 {
        let cells = ((s.space.x[1] - s.space.x[0]) / t.grid_m + 2.0)
            * ((s.space.y[1] - s.space.y[0]) / t.grid_m + 2.0);
        if cells > MAX_GRID_CELLS {
            c.fail(
                "terrain.grid_m",
                format!(
                    "a {} m grid over this space needs {} cells, more than the limit of {}; make the grid coarser",
                    num(t.grid_m),
                    num(cells.ceil()),
                    num(MAX_GRID_CELLS)
                ),
            );
        }
    }
    if let Some(spec) = &t.dem {
        match &d.dem {
            None => c.fail(
                "terrain.dem.path",
                format!(
                    "`{}` was not read: load scenarios with a DEM through agripath-scenario",
                    spec.path
                ),
            ),
            Some(g) if !g.is_well_formed() => {
                c.fail("terrain.dem.path", "the elevation grid is malformed")
            }
            Some(g) if space_ok && s.cost.model == CostKind::Agripath => {
                let eps = 1e-6;
                let (sx, sy) = (s.space.x, s.space.y);
                if sx[0] < g.x0 - eps
                    || sx[1] > g.x1() + eps
                    || sy[0] < g.y0 - eps
                    || sy[1] > g.y1() + eps
                {
                    c.fail(
                        "space",
                        format!(
                            "reaches outside the elevation model `{}`, which covers x [{:.1}, {:.1}], y [{:.1}, {:.1}] in the local frame",
                            spec.path, g.x0, g.x1(), g.y0, g.y1()
                        ),
                    );
                } else {
                    let voids = g.voids_in(sx, sy);
                    if voids > 0 {
                        c.fail(
                            "terrain.dem.path",
                            format!(
                                "`{}` has {voids} void (nodata) nodes inside the planning space",
                                spec.path
                            ),
                        );
                    }
                }
            }
            Some(_) => {}
        }
    }
    if t.mountains.len() > MAX_MOUNTAINS {
        c.fail(
            "terrain.mountains",
            format!(
                "{} mountains, more than the limit of {MAX_MOUNTAINS}",
                t.mountains.len()
            ),
        );
        return;
    }
    for (i, m) in t.mountains.iter().enumerate() {
        let k = format!("terrain.mountains[{i}]");
        c.coords(&format!("{k}.center"), &m.center, MAX_COORDINATE);
        c.altitude(&format!("{k}.height_m"), m.height_m);
        for (j, sp) in m.spread_m.iter().enumerate() {
            if !(sp.is_finite() && *sp >= 0.1 && *sp <= MAX_COORDINATE) {
                c.fail(
                    format!("{k}.spread_m"),
                    format!(
                        "element {j} must be a finite number from 0.1 to {}, got {}",
                        num(MAX_COORDINATE),
                        num(*sp)
                    ),
                );
            } else if t.grid_m.is_finite() && *sp < t.grid_m {
                // The height field samples the terrain every grid_m: a narrower mountain
                // falls between its nodes, and its error bound grows past any use.
                c.fail(
                    format!("{k}.spread_m"),
                    format!(
                        "element {j} is {} m, narrower than the height field's cell (terrain.grid_m = {} m), which cannot hold it; widen the mountain or make terrain.grid_m at most {} m",
                        num(*sp),
                        num(t.grid_m),
                        num(*sp)
                    ),
                );
            }
        }
    }
}

/// `[threats]`: radar domes and keep-out cylinders.
fn threats(s: &Scenario, c: &mut Checker) {
    let (radars, cylinders) = (s.threats.radars.len(), s.threats.cylinders.len());
    if radars > MAX_RADARS {
        c.fail(
            "threats.radars",
            format!("{radars} radars, more than the limit of {MAX_RADARS}"),
        );
        return;
    }
    if cylinders > MAX_CYLINDERS {
        c.fail(
            "threats.cylinders",
            format!("{cylinders} cylinders, more than the limit of {MAX_CYLINDERS}"),
        );
        return;
    }
    for (i, r) in s.threats.radars.iter().enumerate() {
        let k = format!("threats.radars[{i}]");
        c.coords(&format!("{k}.center"), &r.center, MAX_COORDINATE);
        c.positive_to(&format!("{k}.range_m"), r.range_m, MAX_RANGE_M, "m");
        c.positive_to(&format!("{k}.k_h"), r.k_h, 1.0e6, "");
    }
    for (i, cy) in s.threats.cylinders.iter().enumerate() {
        let k = format!("threats.cylinders[{i}]");
        c.coords(&format!("{k}.center"), &cy.center, MAX_COORDINATE);
        c.positive_to(&format!("{k}.radius_m"), cy.radius_m, MAX_RANGE_M, "m");
        if let Some(top) = cy.top_m {
            c.altitude(&format!("{k}.top_m"), top);
        }
    }
}

/// `[geo]`: the geographic anchor.
fn geo(s: &Scenario, c: &mut Checker) {
    if let Some(g) = &s.geo {
        if c.all_finite("geo.home", &g.home) {
            if !(-85.0..=85.0).contains(&g.home[0]) {
                c.fail(
                    "geo.home",
                    format!("latitude {} is outside -85 .. 85 degrees", num(g.home[0])),
                );
            }
            if !(-180.0..=180.0).contains(&g.home[1]) {
                c.fail(
                    "geo.home",
                    format!(
                        "longitude {} is outside -180 .. 180 degrees",
                        num(g.home[1])
                    ),
                );
            }
        }
        c.between(
            "geo.home",
            g.home[2],
            -MAX_HEIGHT_M,
            MAX_HEIGHT_M,
            "m AMSL (its altitude)",
        );
        c.altitude("geo.datum_amsl_m", g.datum_amsl_m);
    }
}

/// `[planner]`: swarm, iterations, weights of the optimizers, sampling, limits.
fn planner(s: &Scenario, c: &mut Checker) {
    let p = &s.planner;
    c.count("planner.particles", p.particles, 2, MAX_PARTICLES);
    c.count("planner.iterations", p.iterations, 1, MAX_ITERATIONS);
    c.count(
        "planner.control_points",
        p.control_points,
        1,
        MAX_CONTROL_POINTS,
    );
    c.count("planner.stagnation_window", p.stagnation_window, 1, 10_000);
    let w_ok = c.between("planner.w_max", p.w_max, -10.0, 10.0, "")
        & c.between("planner.w_min", p.w_min, -10.0, 10.0, "");
    if w_ok && p.w_min > p.w_max {
        c.fail(
            "planner.w_min",
            format!(
                "must not exceed planner.w_max ({}), got {}",
                num(p.w_max),
                num(p.w_min)
            ),
        );
    }
    c.non_negative("planner.w_min", p.w_min);
    c.between("planner.w0", p.w0, -10.0, 10.0, "");
    if c.finite("planner.velocity_limit", p.velocity_limit)
        && !(p.velocity_limit > 0.0 && p.velocity_limit <= 1.0)
    {
        c.fail(
            "planner.velocity_limit",
            format!(
                "must be a fraction of the range in (0, 1], got {}",
                num(p.velocity_limit)
            ),
        );
    }
    c.up_to("planner.c1", p.c1, 100.0, "");
    c.up_to("planner.c2", p.c2, 100.0, "");
    c.up_to("planner.alpha", p.alpha, 100.0, "");
    c.positive_to("planner.mutation_sigma", p.mutation_sigma, 100.0, "");
    c.positive_to(
        "planner.local_search_sigma",
        p.local_search_sigma,
        100.0,
        "",
    );
    if c.finite("planner.sample_spacing_m", p.sample_spacing_m)
        && p.sample_spacing_m < MIN_SAMPLE_SPACING_M
    {
        c.fail(
            "planner.sample_spacing_m",
            format!(
                "must be at least {MIN_SAMPLE_SPACING_M} m, got {}",
                num(p.sample_spacing_m)
            ),
        );
    } else {
        c.up_to("planner.sample_spacing_m", p.sample_spacing_m, 1.0e4, "m");
    }
    c.positive_to("planner.convergence_tol", p.convergence_tol, 1.0e12, "");
    if let Some(t) = p.time_limit_s {
        // A year.
        c.positive_to("planner.time_limit_s", t, 3.2e7, "s");
    }
}

/// `[weights]`: the cost terms' weights.
fn weights(s: &Scenario, c: &mut Checker) {
    let w = &s.weights;
    for (k, v) in [
        ("weights.length", w.length),
        ("weights.collision", w.collision),
        ("weights.threat", w.threat),
        ("weights.elevation", w.elevation),
        ("weights.penalty", w.penalty),
        ("weights.infeasible", w.infeasible),
    ] {
        c.up_to(k, v, 1.0e12, "");
    }
}

/// The start-goal line fits the longest path (unless a mission returns to the start).
fn reach(s: &Scenario, c: &mut Checker) {
    let u = &s.uav;
    // A mission that returns to the start never flies to the goal.
    let goal_flown =
        (s.inspection_points.is_empty() && s.fields.is_empty()) || !s.mission.return_to_start;
    if goal_flown {
        let (a, g) = (s.start.position, s.goal.position);
        let straight =
            ((g[0] - a[0]).powi(2) + (g[1] - a[1]).powi(2) + (g[2] - a[2]).powi(2)).sqrt();
        if straight > u.max_path_m {
            c.fail(
                "uav.max_path_m",
                format!(
                    "goal unreachable: the straight line from start to goal is {straight:.1} m, longer than the maximum path of {} m",
                    u.max_path_m
                ),
            );
        }
        if straight < 1.0 {
            c.fail(
                "goal.position",
                "start and goal coincide (less than 1 m apart)",
            );
        }
    }
}

/// The rules of the `spso2021` cost model: pixel coordinates on a DEM, heights above the
/// ground within `[uav.min_agl_m, uav.max_agl_m]`, cylinders as its threats.
fn spso2021(s: &Scenario, d: &Data, c: &mut Checker) {
    let Some(grid) = d.dem.as_ref() else {
        if s.terrain.dem.is_none() {
            c.fail(
                "cost.model",
                "`spso2021` needs an elevation model: add [terrain] dem",
            );
        }
        return;
    };
    if !s.terrain.mountains.is_empty() {
        c.fail(
            "terrain.mountains",
            "`spso2021` reads its terrain from the DEM alone",
        );
    }
    if !s.threats.radars.is_empty() {
        c.fail("threats.radars", "`spso2021` has no radar term");
    }
    let Some(top) = s.uav.max_agl_m else {
        c.fail("uav.max_agl_m", "`spso2021` needs the height band's top");
        return;
    };
    for (key, p) in [
        ("start.position", s.start.position),
        ("goal.position", s.goal.position),
    ] {
        if !c.all_finite(key, &p) {
            continue;
        }
        let inside =
            p[0] >= 1.0 && p[0] <= grid.cols as f64 && p[1] >= 1.0 && p[1] <= grid.rows as f64;
        if !inside {
            c.fail(
                key,
                format!(
                    "({}, {}) is not a pixel of the {} x {} DEM (spso2021 works in columns and rows from 1)",
                    num(p[0]),
                    num(p[1]),
                    grid.cols,
                    grid.rows
                ),
            );
        }
        if p[2] < s.uav.min_agl_m || p[2] > top {
            c.fail(
                key,
                format!(
                    "height above ground {} m is outside the band {} .. {} m",
                    num(p[2]),
                    num(s.uav.min_agl_m),
                    num(top)
                ),
            );
        }
    }
}

/// `[obstacles]` settings, inspection-point shapes and `[mission]` settings.
fn mission(s: &Scenario, d: &Data, c: &mut Checker) {
    if let Some(o) = &s.obstacles {
        for e in o.grid_problems(&s.space) {
            c.fail(e.key, e.reason);
        }
        if o.scans.is_empty() {
            c.fail("obstacles.scans", "lists no scan file");
        }
        for (i, sc) in o.scans.iter().enumerate() {
            if let Some(p) = sc.sensor {
                c.coords(&format!("obstacles.scans[{i}].sensor"), &p, MAX_COORDINATE);
            }
            c.finite(&format!("obstacles.scans[{i}].heading_deg"), sc.heading_deg);
        }
        if d.obstacles.is_none() && c.errors.is_empty() {
            c.fail(
                "obstacles.scans",
                "the scans were not read (load the scenario from its file)",
            );
        }
        if s.cost.model == CostKind::Spso2021 {
            c.fail(
                "obstacles",
                "the `spso2021` cost model has no obstacle grid",
            );
        }
    }
    let m = &s.mission;
    c.between(
        "mission.cruise_speed_mps",
        m.cruise_speed_mps,
        0.1,
        MAX_SPEED_MPS,
        "m/s",
    );
    if let Some(r) = m.range_empty_m {
        c.positive_to("mission.range_empty_m", r, MAX_RANGE_M, "m");
        if s.uav.energy.is_some() {
            c.fail(
                "mission.range_empty_m",
                "give one range model: range_empty_m (by length) or [uav.energy] (by energy), not both",
            );
        }
    }
    if let Some(h) = m.transit_agl_m {
        let key = "mission.transit_agl_m";
        if c.up_to(key, h, MAX_HEIGHT_M, "m") {
            if s.fields.is_empty() {
                c.fail(
                    key,
                    "is the height of a coverage mission's transits; this scenario covers no fields",
                );
            } else if h < s.uav.min_agl_m {
                c.fail(
                    key,
                    format!(
                        "{} m is below uav.min_agl_m ({} m)",
                        num(h),
                        num(s.uav.min_agl_m)
                    ),
                );
            } else if let Some(top) = s.uav.max_agl_m.filter(|&top| h > top) {
                c.fail(
                    key,
                    format!("{} m is above uav.max_agl_m ({} m)", num(h), num(top)),
                );
            }
        }
    }
    wind(s, c);
    outlines::fields(s, d, c);
    if m.exact_max > 13 {
        c.fail(
            "mission.exact_max",
            format!("exact search is limited to 13 points, got {}", m.exact_max),
        );
    }
    let n = s.inspection_points.len();
    if n > 500 {
        c.fail(
            "inspection_points",
            format!("at most 500 inspection points, got {n}"),
        );
    }
    let mut orders = std::collections::BTreeMap::new();
    for (i, p) in s.inspection_points.iter().enumerate() {
        let key = format!("inspection_points[{i}]");
        match (p.position.len(), p.agl_m) {
            (3, None) => {
                c.coords(&format!("{key}.position"), &p.position, MAX_COORDINATE);
            }
            (2, Some(agl)) => {
                c.coords(&format!("{key}.position"), &p.position, MAX_COORDINATE);
                c.up_to(&format!("{key}.agl_m"), agl, MAX_HEIGHT_M, "m");
            }
            (3, Some(_)) => c.fail(
                format!("{key}.agl_m"),
                "give either position = [x, y, z] or position = [x, y] with agl_m, not both",
            ),
            (2, None) => c.fail(
                format!("{key}.position"),
                "[x, y] needs agl_m, the height above the ground there",
            ),
            (k, _) => c.fail(
                format!("{key}.position"),
                format!("must be [x, y, z] or [x, y], got {k} numbers"),
            ),
        }
        // A day's hold at most.
        c.up_to(&format!("{key}.loiter_s"), p.loiter_s, 86_400.0, "s");
        c.up_to(
            &format!("{key}.spray_kg_per_km"),
            p.spray_kg_per_km,
            MAX_MASS_KG,
            "kg/km",
        );
        if c.finite(&format!("{key}.payload_kg"), p.payload_kg) {
            if p.payload_kg < 0.0 {
                c.fail(
                    format!("{key}.payload_kg"),
                    format!("must be 0 or more, got {}", num(p.payload_kg)),
                );
            } else if p.payload_kg > s.uav.cargo_kg {
                c.fail(
                    format!("{key}.payload_kg"),
                    format!("a dose of {} kg is more than the {} kg of cargo the UAV takes off with (uav.cargo_kg)", num(p.payload_kg), num(s.uav.cargo_kg)),
                );
            } else if p.payload_kg > 0.0 && p.loiter_s <= 0.0 {
                c.fail(
                    format!("{key}.payload_kg"),
                    "a dose is sprayed while the UAV holds at the point: give loiter_s too",
                );
            }
        }
        if let Some(o) = p.order {
            if o == 0 || o > n {
                c.fail(
                    format!("{key}.order"),
                    format!("must be between 1 and {n} (the number of points), got {o}"),
                );
            } else if let Some(j) = orders.insert(o, i) {
                c.fail(
                    format!("{key}.order"),
                    format!("place {o} is already taken by inspection_points[{j}]"),
                );
            }
        }
    }
    if n > 0 && s.cost.model == CostKind::Spso2021 {
        c.fail(
            "inspection_points",
            "missions are planned with agripath's cost model, not `spso2021`",
        );
    }
}

/// Start, goal and inspection points: inside the space, under the ceiling, within the
/// height band over the terrain, clear of cylinders and scanned obstacles.
fn endpoints(s: &Scenario, d: &Data, c: &mut Checker) {
    let terrain = d.terrain_model(s);
    // A coverage mission's transits leave the start at their own height: under the ceiling.
    if let (Some(h), false) = (s.mission.transit_agl_m, s.fields.is_empty()) {
        let p = s.start.position;
        let ground = terrain.height(p[0], p[1]);
        if ground + h > s.uav.max_alt_m {
            c.fail(
                "mission.transit_agl_m",
                format!(
                    "{} m above the ground at the start ({} m) is {} m, above the ceiling uav.max_alt_m = {} m; lower it or raise the ceiling",
                    num(h),
                    num((ground * 10.0).round() / 10.0),
                    num(((ground + h) * 10.0).round() / 10.0),
                    num(s.uav.max_alt_m)
                ),
            );
        }
    }
    let mut points: Vec<(String, [f64; 3])> = vec![
        ("start.position".to_string(), s.start.position),
        ("goal.position".to_string(), s.goal.position),
    ];
    for (i, p) in s.inspection_points.iter().enumerate() {
        points.push((
            format!("inspection_points[{i}].position"),
            p.resolve(&terrain),
        ));
    }
    let grid = d.obstacles.as_ref();
    for (key, p) in &points {
        let (key, p) = (key.as_str(), *p);
        if let Some(g) = grid {
            if g.blocks(p) {
                c.fail(
                    key,
                    format!(
                        "({:.0}, {:.0}, {:.0}) lies in an obstacle of the radar scan (or its {} m margin)",
                        p[0], p[1], p[2], s.obstacles.as_ref().map_or(0.0, |o| o.inflate_m)
                    ),
                );
            }
        }
        if !c.all_finite(key, &p) {
            continue;
        }
        let inside = p[0] >= s.space.x[0]
            && p[0] <= s.space.x[1]
            && p[1] >= s.space.y[0]
            && p[1] <= s.space.y[1]
            && p[2] >= s.space.z[0]
            && p[2] <= s.space.z[1];
        if !inside {
            c.fail(
                key,
                format!(
                    "({}, {}, {}) lies outside the space x {:?}, y {:?}, z {:?}",
                    num(p[0]),
                    num(p[1]),
                    num(p[2]),
                    s.space.x,
                    s.space.y,
                    s.space.z
                ),
            );
            continue;
        }
        if p[2] > s.uav.max_alt_m {
            c.fail(
                key,
                format!(
                    "altitude {} m is above the ceiling uav.max_alt_m = {} m",
                    num(p[2]),
                    num(s.uav.max_alt_m)
                ),
            );
        }
        let ground = terrain.height(p[0], p[1]);
        if p[2] < ground {
            c.fail(
                key,
                format!(
                    "altitude {} m is under the terrain ({ground:.1} m at this point)",
                    num(p[2])
                ),
            );
        } else if p[2] - ground < s.uav.min_agl_m {
            c.fail(
                key,
                format!(
                    "only {:.1} m above the terrain ({ground:.1} m), less than uav.min_agl_m = {} m",
                    p[2] - ground,
                    s.uav.min_agl_m
                ),
            );
        }
        if let Some(max_agl) = s.uav.max_agl_m {
            if p[2] - ground > max_agl {
                c.fail(
                    key,
                    format!(
                        "{:.1} m above the terrain, more than uav.max_agl_m = {max_agl} m",
                        p[2] - ground
                    ),
                );
            }
        }
        for (i, cy) in s.threats.cylinders.iter().enumerate() {
            if cy.contains(p) {
                c.fail(
                    key,
                    format!("lies inside keep-out cylinder threats.cylinders[{i}]"),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests;
