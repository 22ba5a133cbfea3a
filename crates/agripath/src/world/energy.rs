//! Energy of a multirotor flight: the rotary-wing power model of Zeng, Xu and Zhang (2019,
//! "Energy minimization for wireless communication with rotary-wing UAV", eq. 12), a climb
//! term, a constant wind (optionally by altitude band) and a mass that falls as the UAV
//! sprays.
//!
//! **Power in level flight** at airspeed `V` with take-off weight `W = m g`:
//!
//! ```text
//! P(V) = P0 (1 + 3 V² / U²)                                  blade profile
//!      + Pi (sqrt(1 + V⁴ / (4 v0⁴)) - V² / (2 v0²))^(1/2)    induced
//!      + ½ ρ S V³                                            parasite (fuselage)
//! P0 = δ/8 ρ s A U³,   Pi = (1 + k) W^(3/2) / sqrt(2 ρ A),   v0 = sqrt(W / (2 ρ A))
//! ```
//!
//! with `A` the disc area of all rotors together (`rotors x π R²`: each of N rotors carries
//! W / N, which gives the same sums), `s` the rotor solidity, `δ` the blade profile drag
//! coefficient, `U` the blade tip speed, `k` the induced-power correction and `S` the
//! fuselage's equivalent flat-plate area (`d0 s A` in the paper's notation). Zeng's `Pi` is
//! for the weight his UAV was sized for; here it is recomputed for the weight flown, so a
//! heavier UAV pays induced power as `W^(3/2)`.
//!
//! **Climb and descent.** Climbing at `v_z > 0` adds `W v_z`; descending recovers nothing (a
//! descent costs the level power of its horizontal airspeed: the rotors cannot store the
//! potential energy, and the model takes no credit for the lower induced power of descent).
//!
//! **Electrical power** is the aerodynamic power over `efficiency` (motors, controllers).
//!
//! **Wind.** A segment is flown at the mission's cruise ground speed along the segment; the
//! UAV's horizontal air velocity is its ground velocity minus the wind, and `P` is taken at
//! that airspeed. Hovering in wind is flying at the wind's speed. With no wind the airspeed
//! is the ground speed's horizontal part, computed the same way (zero wind gives the
//! still-air numbers exactly).

use serde::{Deserialize, Serialize};

use crate::path::Point;

/// Standard gravity, m/s².
pub const G: f64 = 9.806_65;

/// `[uav.energy]`: the battery and the rotorcraft's constants. The defaults describe a
/// 20-30 kg agricultural hexacopter (docs/missions.md says where each comes from).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnergySpec {
    /// Battery capacity, Wh (nominal).
    pub battery_wh: f64,
    /// Share of the capacity the battery delivers (age, temperature); percentages of the
    /// battery are of `battery_wh x usable_fraction`.
    #[serde(default = "default_usable")]
    pub usable_fraction: f64,
    /// Share of the usable capacity that must be left at landing (a constraint).
    #[serde(default = "default_reserve")]
    pub reserve_fraction: f64,
    /// Number of rotors.
    #[serde(default = "default_rotors")]
    pub rotors: u32,
    /// Rotor radius R, metres.
    #[serde(default = "default_radius")]
    pub rotor_radius_m: f64,
    /// Rotor solidity s (blade area over disc area).
    #[serde(default = "default_solidity")]
    pub solidity: f64,
    /// Blade profile drag coefficient δ.
    #[serde(default = "default_profile_drag")]
    pub profile_drag: f64,
    /// Blade tip speed U = Ω R, m/s.
    #[serde(default = "default_tip_speed")]
    pub tip_speed_mps: f64,
    /// Induced-power correction k.
    #[serde(default = "default_induced_correction")]
    pub induced_correction: f64,
    /// Fuselage equivalent flat-plate area S, m² (drag = ½ ρ S V²).
    #[serde(default = "default_drag_area")]
    pub drag_area_m2: f64,
    /// Air density ρ, kg/m³.
    #[serde(default = "default_air_density")]
    pub air_density: f64,
    /// Electrical to aerodynamic power (motors and their controllers).
    #[serde(default = "default_efficiency")]
    pub efficiency: f64,
    /// Largest airspeed, m/s: a leg that needs more to hold its ground track against the
    /// wind cannot be flown at the cruise ground speed.
    #[serde(default = "default_max_airspeed")]
    pub max_airspeed_mps: f64,
}

fn default_usable() -> f64 {
    0.9
}
fn default_reserve() -> f64 {
    0.2
}
fn default_rotors() -> u32 {
    6
}
fn default_radius() -> f64 {
    0.5
}
fn default_solidity() -> f64 {
    0.05
}
fn default_profile_drag() -> f64 {
    0.012
}
fn default_tip_speed() -> f64 {
    120.0
}
fn default_induced_correction() -> f64 {
    0.1
}
fn default_drag_area() -> f64 {
    0.3
}
fn default_air_density() -> f64 {
    1.225
}
fn default_efficiency() -> f64 {
    0.8
}
fn default_max_airspeed() -> f64 {
    18.0
}

impl EnergySpec {
    /// The defaults with a battery of `battery_wh`.
    pub fn with_battery(battery_wh: f64) -> Self {
        Self {
            battery_wh,
            usable_fraction: default_usable(),
            reserve_fraction: default_reserve(),
            rotors: default_rotors(),
            rotor_radius_m: default_radius(),
            solidity: default_solidity(),
            profile_drag: default_profile_drag(),
            tip_speed_mps: default_tip_speed(),
            induced_correction: default_induced_correction(),
            drag_area_m2: default_drag_area(),
            air_density: default_air_density(),
            efficiency: default_efficiency(),
            max_airspeed_mps: default_max_airspeed(),
        }
    }

    /// Total rotor disc area A, m².
    pub fn disc_area_m2(&self) -> f64 {
        f64::from(self.rotors) * std::f64::consts::PI * self.rotor_radius_m.powi(2)
    }

    /// Blade profile power in hover P0, W (independent of the weight).
    pub fn profile_power_w(&self) -> f64 {
        self.profile_drag / 8.0
            * self.air_density
            * self.solidity
            * self.disc_area_m2()
            * self.tip_speed_mps.powi(3)
    }

    /// Induced power in hover Pi for a mass of `mass_kg`, W.
    pub fn induced_power_w(&self, mass_kg: f64) -> f64 {
        let w = mass_kg * G;
        (1.0 + self.induced_correction) * w.powf(1.5)
            / (2.0 * self.air_density * self.disc_area_m2()).sqrt()
    }

    /// Mean rotor induced velocity in hover v0, m/s.
    pub fn induced_velocity_mps(&self, mass_kg: f64) -> f64 {
        (mass_kg * G / (2.0 * self.air_density * self.disc_area_m2())).sqrt()
    }

    /// Aerodynamic power of level flight at airspeed `v`, W (the module's P(V)).
    pub fn level_power_w(&self, v: f64, mass_kg: f64) -> f64 {
        let p0 = self.profile_power_w();
        let pi = self.induced_power_w(mass_kg);
        let v0 = self.induced_velocity_mps(mass_kg);
        let (v2, v02) = (v * v, v0 * v0);
        let induced = ((1.0 + v2 * v2 / (4.0 * v02 * v02)).sqrt() - v2 / (2.0 * v02)).sqrt();
        p0 * (1.0 + 3.0 * v2 / self.tip_speed_mps.powi(2))
            + pi * induced
            + 0.5 * self.air_density * self.drag_area_m2 * v2 * v
    }

    /// Electrical power at horizontal airspeed `v` and climb rate `vz`, W (descent adds
    /// nothing).
    pub fn power_w(&self, v: f64, vz: f64, mass_kg: f64) -> f64 {
        (self.level_power_w(v, mass_kg) + mass_kg * G * vz.max(0.0)) / self.efficiency
    }

    /// Energy the battery delivers, Wh.
    pub fn usable_wh(&self) -> f64 {
        self.battery_wh * self.usable_fraction
    }

    /// Energy that must be left at landing, Wh.
    pub fn reserve_wh(&self) -> f64 {
        self.usable_wh() * self.reserve_fraction
    }
}

/// `[wind]`: a constant wind, optionally different above given altitudes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSpec {
    /// Wind speed, m/s.
    pub speed_mps: f64,
    /// Where the wind blows from, degrees clockwise from north (+y): 270 is a west wind,
    /// blowing towards +x.
    pub from_deg: f64,
    /// Other winds above given altitudes, lowest first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub layers: Vec<WindLayer>,
}

/// A wind that holds from an altitude up to the next layer's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindLayer {
    /// From this altitude up (the scenario's z, metres).
    pub above_m: f64,
    /// Wind speed, m/s.
    pub speed_mps: f64,
    /// Where the wind blows from, degrees clockwise from north.
    pub from_deg: f64,
}

/// The wind vector (towards which it blows, x east and y north), m/s, of a speed and the
/// direction it blows from.
pub fn wind_vector(speed_mps: f64, from_deg: f64) -> [f64; 2] {
    let (s, c) = from_deg.to_radians().sin_cos();
    [-speed_mps * s, -speed_mps * c]
}

impl WindSpec {
    /// The wind vector at altitude `z`, m/s.
    pub fn at(&self, z: f64) -> [f64; 2] {
        let (speed, from) = self
            .layers
            .iter()
            .rev()
            .find(|l| z >= l.above_m)
            .map_or((self.speed_mps, self.from_deg), |l| {
                (l.speed_mps, l.from_deg)
            });
        wind_vector(speed, from)
    }
}

/// A scenario's energy model: the rotorcraft, the wind and the cruise ground speed.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyModel {
    /// The rotorcraft and its battery.
    pub spec: EnergySpec,
    /// The wind; none: still air.
    pub wind: Option<WindSpec>,
    /// Ground speed along the path, m/s.
    pub ground_speed_mps: f64,
}

/// What flying a path (or hovering) takes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Use {
    /// Electrical energy, Wh.
    pub energy_wh: f64,
    /// Time, seconds.
    pub time_s: f64,
    /// Highest airspeed flown, m/s.
    pub max_airspeed_mps: f64,
}

impl Use {
    fn add(&mut self, o: Use) {
        self.energy_wh += o.energy_wh;
        self.time_s += o.time_s;
        self.max_airspeed_mps = self.max_airspeed_mps.max(o.max_airspeed_mps);
    }
}

impl EnergyModel {
    /// The model of a UAV of `spec` flying at `ground_speed_mps` in `wind` (`None`: still
    /// air).
    pub fn new(spec: EnergySpec, wind: Option<WindSpec>, ground_speed_mps: f64) -> Self {
        Self {
            spec,
            wind,
            ground_speed_mps,
        }
    }

    fn wind_at(&self, z: f64) -> [f64; 2] {
        self.wind.as_ref().map_or([0.0, 0.0], |w| w.at(z))
    }

    /// Flying the straight segment `a` -> `b` at the ground speed with `mass_kg` on board.
    pub fn segment(&self, a: Point, b: Point, mass_kg: f64) -> Use {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if len <= 0.0 {
            return Use::default();
        }
        let t = len / self.ground_speed_mps;
        let w = self.wind_at(0.5 * (a[2] + b[2]));
        let air = [d[0] / t - w[0], d[1] / t - w[1]];
        let v = (air[0] * air[0] + air[1] * air[1]).sqrt();
        let p = self.spec.power_w(v, d[2] / t, mass_kg);
        Use {
            energy_wh: p * t / 3600.0,
            time_s: t,
            max_airspeed_mps: v,
        }
    }

    /// Hovering for `seconds` at altitude `z` with `mass_kg` on board.
    pub fn hover(&self, seconds: f64, z: f64, mass_kg: f64) -> Use {
        if seconds <= 0.0 {
            return Use::default();
        }
        let w = self.wind_at(z);
        let v = (w[0] * w[0] + w[1] * w[1]).sqrt();
        Use {
            energy_wh: self.spec.power_w(v, 0.0, mass_kg) * seconds / 3600.0,
            time_s: seconds,
            max_airspeed_mps: v,
        }
    }

    /// Flying `path` starting with `mass_kg` on board and spraying `kg_per_m` along it (the
    /// mass falls linearly with distance, each segment flown with the mass at its middle,
    /// never below `empty_kg`). Returns the use and the mass at the end.
    pub fn path(&self, path: &[Point], mass_kg: f64, kg_per_m: f64, empty_kg: f64) -> (Use, f64) {
        let mut u = Use::default();
        let mut m = mass_kg;
        for w in path.windows(2) {
            let len = crate::path::length(w);
            let sprayed = (kg_per_m * len).min(m - empty_kg).max(0.0);
            u.add(self.segment(w[0], w[1], m - 0.5 * sprayed));
            m -= sprayed;
        }
        (u, m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The UAV of Zeng, Xu and Zhang 2019 (Table I): W = 20 N, ρ = 1.225, s = 0.05,
    /// A = 0.503 m² (one rotor of R = 0.4 m), Ω = 300 rad/s (U = 120 m/s), k = 0.1,
    /// δ = 0.012, d0 = 0.6 (S = d0 s A), aerodynamic power only.
    fn zeng() -> EnergySpec {
        EnergySpec {
            battery_wh: 100.0,
            usable_fraction: 1.0,
            reserve_fraction: 0.0,
            rotors: 1,
            rotor_radius_m: (0.503 / std::f64::consts::PI).sqrt(),
            solidity: 0.05,
            profile_drag: 0.012,
            tip_speed_mps: 120.0,
            induced_correction: 0.1,
            drag_area_m2: 0.6 * 0.05 * 0.503,
            air_density: 1.225,
            efficiency: 1.0,
            max_airspeed_mps: 30.0,
        }
    }

    const ZENG_MASS: f64 = 20.0 / G;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    #[test]
    fn hover_power_is_the_papers() {
        let e = zeng();
        // By hand: P0 = 0.012/8 x 1.225 x 0.05 x 0.503 x 120³ = 79.8563 W;
        // Pi = 1.1 x 20^1.5 / sqrt(2 x 1.225 x 0.503) = 88.6279 W (the paper's 79.86, 88.63).
        assert!(
            close(e.profile_power_w(), 79.856_3, 1e-5),
            "{}",
            e.profile_power_w()
        );
        assert!(close(e.induced_power_w(ZENG_MASS), 88.627_9, 1e-5));
        // v0 = sqrt(20 / (2 x 1.225 x 0.503)) = 4.0285 m/s.
        assert!(close(e.induced_velocity_mps(ZENG_MASS), 4.028_5, 1e-4));
        assert!(close(e.level_power_w(0.0, ZENG_MASS), 168.484_2, 1e-5));
        // Induced power grows as W^1.5: twice the weight, 2^1.5 the induced power.
        assert!(close(
            e.induced_power_w(2.0 * ZENG_MASS),
            88.627_9 * 2f64.powf(1.5),
            1e-5
        ));
    }

    #[test]
    fn minimum_power_speed_is_where_the_derivative_vanishes() {
        let e = zeng();
        // By hand (dP/dV = 0 solved by bisection in a separate calculation from the
        // formulas): V_mp = 10.21 m/s, P(V_mp) = 126.0 W.
        let p = |v: f64| e.level_power_w(v, ZENG_MASS);
        let (vmp, pmp) = (10.2117, 125.9908);
        assert!(close(p(vmp), pmp, 1e-5), "{}", p(vmp));
        for dv in [0.5, 1.0, 3.0] {
            assert!(p(vmp - dv) > p(vmp) && p(vmp + dv) > p(vmp));
        }
        // P(30 m/s) by hand: 79.856 (1 + 3 x 900/14400) + 88.628 x 0.1378 + 0.5 x 1.225 x
        // 0.01509 x 27000 = 94.83 + 12.21 + 249.55 = 356.28 W.
        assert!(close(p(30.0), 356.28, 1e-5), "{}", p(30.0));
    }

    #[test]
    fn a_climb_adds_weight_times_climb_rate() {
        let e = zeng();
        let m = EnergyModel {
            spec: e,
            wind: None,
            ground_speed_mps: 10.0,
        };
        // 100 m along, 100 m up at 10 m/s along the segment: t = 14.142 s, horizontal
        // 7.071 m/s, climb 7.071 m/s: P = P(7.071) + 20 x 7.071.
        let u = m.segment([0.0, 0.0, 0.0], [100.0, 0.0, 100.0], ZENG_MASS);
        let t = 20_000f64.sqrt() / 10.0;
        let v = 100.0 / t;
        let by_hand = (e.level_power_w(v, ZENG_MASS) + 20.0 * v) * t / 3600.0;
        assert!(close(u.time_s, t, 1e-12));
        assert!(close(u.energy_wh, by_hand, 1e-12));
        // P(7.071) = 79.856 (1 + 3 x 50/14400) + 88.628 x 0.5442 + 0.5 x 1.225 x 0.01509 x
        // 353.6 = 80.69 + 48.23 + 3.27 = 132.18 W; climb 141.42 W; 14.142 s: 1.07483 Wh.
        assert!(close(u.energy_wh, 1.074_83, 1e-5), "{}", u.energy_wh);
        // Descending the same segment costs only the level power.
        let d = m.segment([100.0, 0.0, 100.0], [0.0, 0.0, 0.0], ZENG_MASS);
        assert!(close(
            d.energy_wh,
            e.level_power_w(v, ZENG_MASS) * t / 3600.0,
            1e-12
        ));
    }

    fn windy(speed: f64, from: f64) -> EnergyModel {
        EnergyModel {
            spec: EnergySpec::with_battery(1000.0),
            wind: Some(WindSpec {
                speed_mps: speed,
                from_deg: from,
                layers: Vec::new(),
            }),
            ground_speed_mps: 10.0,
        }
    }

    #[test]
    fn zero_wind_gives_the_still_air_numbers_exactly() {
        let still = EnergyModel {
            wind: None,
            ..windy(0.0, 0.0)
        };
        let calm = windy(0.0, 123.0);
        let path = [
            [0.0, 0.0, 50.0],
            [300.0, 120.0, 80.0],
            [-40.0, 500.0, 60.0],
            [0.0, 0.0, 50.0],
        ];
        let a = still.path(&path, 25.0, 0.001, 20.0);
        let b = calm.path(&path, 25.0, 0.001, 20.0);
        assert_eq!(a.0.energy_wh.to_bits(), b.0.energy_wh.to_bits());
        assert_eq!(a.1.to_bits(), b.1.to_bits());
        assert_eq!(
            still.hover(60.0, 50.0, 25.0).energy_wh.to_bits(),
            calm.hover(60.0, 50.0, 25.0).energy_wh.to_bits()
        );
    }

    #[test]
    fn a_round_trip_in_wind_costs_more_than_in_still_air() {
        let still = windy(0.0, 0.0);
        let (a, b) = ([0.0, 0.0, 50.0], [2000.0, 0.0, 50.0]);
        let trip =
            |m: &EnergyModel| m.segment(a, b, 25.0).energy_wh + m.segment(b, a, 25.0).energy_wh;
        for speed in [3.0, 6.0, 9.0] {
            // Along the track (a west wind blows towards +x) and across it.
            for from in [270.0, 0.0] {
                assert!(
                    trip(&windy(speed, from)) > trip(&still),
                    "{speed} from {from}"
                );
            }
        }
    }

    #[test]
    fn a_legs_energy_depends_on_its_heading_against_the_wind() {
        // A west wind of 6 m/s (blowing towards +x).
        let m = windy(6.0, 270.0);
        let leg = |to: [f64; 2]| m.segment([0.0, 0.0, 50.0], [to[0], to[1], 50.0], 25.0);
        let downwind = leg([1000.0, 0.0]);
        let upwind = leg([-1000.0, 0.0]);
        let across = leg([0.0, 1000.0]);
        // Airspeeds: 4 m/s downwind, 16 upwind, sqrt(100 + 36) across.
        assert!(close(downwind.max_airspeed_mps, 4.0, 1e-12));
        assert!(close(upwind.max_airspeed_mps, 16.0, 1e-12));
        assert!(close(across.max_airspeed_mps, 136f64.sqrt(), 1e-12));
        // Each at its airspeed's power for the 100 s the leg takes; into the wind dearest,
        // across cheapest (nearest the minimum-power speed of this UAV, about 10 m/s).
        for (u, v) in [(downwind, 4.0), (upwind, 16.0), (across, 136f64.sqrt())] {
            assert!(close(
                u.energy_wh,
                m.spec.power_w(v, 0.0, 25.0) * 100.0 / 3600.0,
                1e-12
            ));
        }
        assert!(upwind.energy_wh > downwind.energy_wh && downwind.energy_wh > across.energy_wh);
        // Hovering in the wind is flying at its speed.
        let h = m.hover(3600.0, 50.0, 25.0);
        assert!(close(h.energy_wh, m.spec.power_w(6.0, 0.0, 25.0), 1e-12));
    }

    #[test]
    fn wind_layers_hold_from_their_altitude_up() {
        let mut w = WindSpec {
            speed_mps: 2.0,
            from_deg: 0.0,
            layers: vec![WindLayer {
                above_m: 100.0,
                speed_mps: 8.0,
                from_deg: 90.0,
            }],
        };
        // From the north: blows towards -y.
        let low = w.at(50.0);
        assert!(low[0].abs() < 1e-12 && close(low[1], -2.0, 1e-12));
        // From the east: blows towards -x.
        let high = w.at(100.0);
        assert!(close(high[0], -8.0, 1e-12) && high[1].abs() < 1e-12);
        w.layers.clear();
        assert_eq!(w.at(500.0), low);
    }

    #[test]
    fn spraying_lightens_the_uav_along_the_path() {
        let m = windy(0.0, 0.0);
        let path = [[0.0, 0.0, 50.0], [500.0, 0.0, 50.0], [1000.0, 0.0, 50.0]];
        // 10 kg over 1 km: 5 kg per segment, each flown at its middle mass.
        let (u, end) = m.path(&path, 30.0, 0.01, 20.0);
        assert!(close(end, 20.0, 1e-12));
        let by_hand = m.segment(path[0], path[1], 27.5).energy_wh
            + m.segment(path[1], path[2], 22.5).energy_wh;
        assert!(close(u.energy_wh, by_hand, 1e-12));
        // Never below the empty mass: only 2 kg left to spray.
        let (_, end) = m.path(&path, 22.0, 0.01, 20.0);
        assert!(close(end, 20.0, 1e-12));
        let heavy = m.path(&path, 30.0, 0.0, 20.0).0.energy_wh;
        assert!(heavy > u.energy_wh);
    }
}
