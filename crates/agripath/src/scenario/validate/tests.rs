//! Each checker on documents that break one rule.

use super::*;
use crate::scenario::{Endpoint, InspectionPoint, Space, UavSpec};
use crate::world::{Cylinder, Mountain, Radar};

/// A small valid scenario: 4 km square, one hill, start and goal 3.6 km apart.
fn base() -> Scenario {
    Scenario {
        name: "t".into(),
        description: None,
        space: Space {
            x: [0.0, 4000.0],
            y: [0.0, 4000.0],
            z: [0.0, 1000.0],
        },
        start: Endpoint {
            position: [200.0, 2000.0, 100.0],
        },
        goal: Endpoint {
            position: [3800.0, 2000.0, 100.0],
        },
        uav: UavSpec {
            mass_kg: 20.0,
            cargo_kg: 5.0,
            max_cargo_kg: 10.0,
            max_path_m: 10_000.0,
            min_agl_m: 30.0,
            max_alt_m: 1000.0,
            max_agl_m: None,
            max_pitch_deg: 35.0,
            energy: None,
        },
        terrain: Default::default(),
        threats: Default::default(),
        planner: Default::default(),
        weights: Default::default(),
        cost: Default::default(),
        geo: None,
        obstacles: None,
        inspection_points: Vec::new(),
        mission: Default::default(),
        wind: None,
        fields: Vec::new(),
    }
}

/// The keys one checker reports for `s`.
fn keys(check: impl Fn(&Scenario, &mut Checker), s: &Scenario) -> Vec<String> {
    let mut c = Checker { errors: Vec::new() };
    check(s, &mut c);
    c.errors.into_iter().map(|e| e.key).collect()
}

#[test]
fn the_base_scenario_is_valid() {
    assert_eq!(validate(&base(), &Data::default()), Ok(()));
}

#[test]
fn space_names_each_bad_axis() {
    let mut s = base();
    s.name = " ".into();
    s.space.x = [10.0, 10.0];
    s.space.z = [0.0, f64::NAN];
    let got = keys(
        |s, c| {
            space(s, c);
        },
        &s,
    );
    assert_eq!(got, ["name", "space.x", "space.z"]);
}

#[test]
fn uav_limits() {
    let mut s = base();
    s.uav.cargo_kg = 12.0;
    s.uav.max_pitch_deg = 90.0;
    s.uav.max_agl_m = Some(10.0);
    s.uav.max_alt_m = -5.0;
    let got = keys(|s, c| uav(s, true, c), &s);
    assert_eq!(
        got,
        [
            "uav.cargo_kg",
            "uav.max_alt_m",
            "uav.max_agl_m",
            "uav.max_pitch_deg"
        ]
    );
}

#[test]
fn terrain_mountains_and_a_dem_that_was_not_read() {
    let mut s = base();
    s.terrain.grid_m = 0.01;
    s.terrain.mountains.push(Mountain {
        center: [1.0, f64::INFINITY],
        height_m: 10.0,
        spread_m: [100.0, 0.0],
    });
    s.terrain.dem = Some(crate::scenario::DemSpec {
        path: "x.tif".into(),
        origin: None,
        fill: Default::default(),
        vertical_datum: None,
        resample_m: None,
    });
    let got = keys(|s, c| terrain(s, &Data::default(), true, c), &s);
    assert_eq!(
        got,
        [
            "terrain.grid_m",
            "terrain.dem.path",
            "terrain.mountains[0].center",
            "terrain.mountains[0].spread_m"
        ]
    );
}

#[test]
fn threats_radars_and_cylinders() {
    let mut s = base();
    s.threats.radars.push(Radar {
        center: [0.0, 0.0],
        range_m: -1.0,
        k_h: 1.0,
    });
    s.threats.cylinders.push(Cylinder {
        center: [0.0, 0.0],
        radius_m: 0.0,
        top_m: Some(f64::NAN),
    });
    let got = keys(threats, &s);
    assert_eq!(
        got,
        [
            "threats.radars[0].range_m",
            "threats.cylinders[0].radius_m",
            "threats.cylinders[0].top_m"
        ]
    );
}

#[test]
fn geo_home_in_range() {
    let mut s = base();
    s.geo = Some(crate::geo::GeoSpec {
        home: [89.0, 190.0, 0.0],
        datum_amsl_m: 0.0,
        vertical_datum: "EGM96".into(),
    });
    assert_eq!(keys(geo, &s), ["geo.home", "geo.home"]);
}

#[test]
fn planner_settings() {
    let mut s = base();
    s.planner.particles = 1;
    s.planner.w_min = 2.0;
    s.planner.velocity_limit = 1.5;
    s.planner.sample_spacing_m = 0.5;
    s.planner.time_limit_s = Some(0.0);
    let got = keys(planner, &s);
    assert_eq!(
        got,
        [
            "planner.particles",
            "planner.w_min",
            "planner.velocity_limit",
            "planner.sample_spacing_m",
            "planner.time_limit_s"
        ]
    );
}

#[test]
fn weights_are_not_negative() {
    let mut s = base();
    s.weights.threat = -1.0;
    assert_eq!(keys(weights, &s), ["weights.threat"]);
}

#[test]
fn reach_needs_a_goal_within_range_and_apart_from_the_start() {
    let mut s = base();
    s.uav.max_path_m = 1000.0;
    assert_eq!(keys(reach, &s), ["uav.max_path_m"]);
    let mut s = base();
    s.goal.position = s.start.position;
    assert_eq!(keys(reach, &s), ["goal.position"]);
    // A mission that returns to the start never flies to the goal.
    s.inspection_points.push(InspectionPoint {
        payload_kg: 0.0,
        spray_kg_per_km: 0.0,
        position: vec![1000.0, 1000.0, 200.0],
        agl_m: None,
        loiter_s: 0.0,
        order: None,
        name: None,
    });
    assert!(keys(reach, &s).is_empty());
}

#[test]
fn endpoints_inside_above_the_ground_and_clear_of_cylinders() {
    let mut s = base();
    s.start.position = [200.0, 2000.0, 10.0];
    s.goal.position = [5000.0, 2000.0, 100.0];
    s.threats.cylinders.push(Cylinder {
        center: [200.0, 2000.0],
        radius_m: 50.0,
        top_m: None,
    });
    let got = keys(|s, c| endpoints(s, &Data::default(), c), &s);
    assert_eq!(got, ["start.position", "start.position", "goal.position"]);
}

#[test]
fn mission_points_and_settings() {
    let mut s = base();
    s.mission.exact_max = 14;
    s.inspection_points.push(InspectionPoint {
        payload_kg: 0.0,
        spray_kg_per_km: 0.0,
        position: vec![1000.0, 1000.0],
        agl_m: None,
        loiter_s: -1.0,
        order: Some(2),
        name: None,
    });
    let got = keys(|s, c| mission(s, &Data::default(), c), &s);
    assert_eq!(
        got,
        [
            "mission.exact_max",
            "inspection_points[0].position",
            "inspection_points[0].loiter_s",
            "inspection_points[0].order"
        ]
    );
}

#[test]
fn energy_wind_and_payload_name_each_bad_key() {
    let mut s = base();
    let mut e = crate::world::energy::EnergySpec::with_battery(0.0);
    e.usable_fraction = 1.5;
    e.reserve_fraction = 1.0;
    e.efficiency = 0.0;
    e.rotors = 0;
    e.solidity = 1.2;
    e.drag_area_m2 = -0.1;
    s.uav.energy = Some(e);
    assert_eq!(
        keys(|s, c| uav(s, true, c), &s),
        [
            "uav.energy.battery_wh",
            "uav.energy.drag_area_m2",
            "uav.energy.usable_fraction",
            "uav.energy.efficiency",
            "uav.energy.reserve_fraction",
            "uav.energy.solidity",
            "uav.energy.rotors"
        ]
    );
    // A good spec passes; the two range models together do not; wind needs energy and
    // rising layers; a dose needs a hold and fits the cargo.
    s.uav.energy = Some(crate::world::energy::EnergySpec::with_battery(1500.0));
    assert!(keys(|s, c| uav(s, true, c), &s).is_empty());
    s.mission.range_empty_m = Some(10_000.0);
    s.wind = Some(crate::world::energy::WindSpec {
        speed_mps: -1.0,
        from_deg: f64::NAN,
        layers: vec![
            crate::world::energy::WindLayer {
                above_m: 100.0,
                speed_mps: 5.0,
                from_deg: 0.0,
            },
            crate::world::energy::WindLayer {
                above_m: 100.0,
                speed_mps: 5.0,
                from_deg: 0.0,
            },
        ],
    });
    for (payload, loiter, spray) in [(1.0, 0.0, -1.0), (6.0, 10.0, 0.0)] {
        s.inspection_points.push(InspectionPoint {
            payload_kg: payload,
            spray_kg_per_km: spray,
            position: vec![1000.0, 1000.0, 100.0],
            agl_m: None,
            loiter_s: loiter,
            order: None,
            name: None,
        });
    }
    assert_eq!(
        keys(|s, c| mission(s, &Data::default(), c), &s),
        [
            "mission.range_empty_m",
            "wind.speed_mps",
            "wind.from_deg",
            "wind.layers[1].above_m",
            "inspection_points[0].spray_kg_per_km",
            "inspection_points[0].payload_kg",
            "inspection_points[1].payload_kg"
        ]
    );
    s.uav.energy = None;
    s.mission.range_empty_m = None;
    assert!(keys(|s, c| mission(s, &Data::default(), c), &s).contains(&"wind".to_string()));
}

#[test]
fn fields_name_each_bad_key() {
    let mut s = base();
    let good = crate::world::field::FieldSpec {
        name: "f".into(),
        polygon: vec![
            [100.0, 100.0],
            [400.0, 100.0],
            [400.0, 300.0],
            [100.0, 300.0],
        ],
        agl_m: 40.0,
        ..crate::world::field::fixtures::spec()
    };
    s.fields.push(good.clone());
    s.goal.position = s.start.position;
    let check = |s: &Scenario| keys(|s, c| outlines::fields(s, &Data::default(), c), s);
    assert!(check(&s).is_empty(), "{:?}", check(&s));
    let mut bad = good.clone();
    bad.polygon = vec![
        [100.0, 100.0],
        [400.0, 300.0],
        [400.0, 100.0],
        [100.0, 300.0],
    ];
    let mut low = good.clone();
    low.agl_m = 30.5;
    low.overlap = 0.95;
    low.heading_deg = crate::world::field::Heading::Named("north".into());
    let mut hole = good.clone();
    hole.holes = vec![vec![[350.0, 150.0], [450.0, 150.0], [450.0, 250.0]]];
    // A 20 km field in 0.1 m swaths: far more work than a field may ask for.
    let mut huge = good.clone();
    huge.polygon = vec![
        [0.0, 0.0],
        [20_000.0, 0.0],
        [20_000.0, 20_000.0],
        [0.0, 20_000.0],
    ];
    huge.swath_m = 0.1;
    s.space.x = [0.0, 20_000.0];
    s.space.y = [0.0, 20_000.0];
    s.fields = vec![bad, low, hole, huge];
    for (k, f) in s.fields.iter_mut().enumerate() {
        f.name = format!("f{k}");
    }
    assert_eq!(
        check(&s),
        [
            "fields[0].polygon",
            "fields[1].overlap",
            "fields[1].heading_deg",
            "fields[1].agl_m",
            "fields[2].holes[0]",
            "fields[3].swath_m"
        ]
    );
    // Two fields of one name: the second is named (reports and spray go by name).
    let mut twin = good.clone();
    twin.polygon = vec![
        [500.0, 100.0],
        [800.0, 100.0],
        [800.0, 300.0],
        [500.0, 300.0],
    ];
    s.fields = vec![good.clone(), twin];
    assert_eq!(check(&s), ["fields[1].name"]);
    s.fields[1].name = "g".into();
    assert!(check(&s).is_empty(), "{:?}", check(&s));
    // `parts` picks polygons of a file: refused without one.
    s.fields[1].parts = vec![1];
    assert_eq!(check(&s), ["fields[1].parts"]);
}

#[test]
fn spso2021_needs_its_dem_and_band() {
    let mut s = base();
    s.cost.model = CostKind::Spso2021;
    assert_eq!(
        keys(|s, c| spso2021(s, &Data::default(), c), &s),
        ["cost.model"]
    );
}
