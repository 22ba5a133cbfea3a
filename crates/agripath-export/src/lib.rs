//! Files a ground station flies as they are (QGroundControl .plan, QGC WPL), and map files,
//! from thinned agripath waypoints.
//!
//! [`render`] is the export policy (module `policy`): it refuses what must not be flown
//! and turns a plan into the text of one file per flight. The writers below it
//! ([`qgc_plan`], [`wpl`], [`kml`], [`geojson`], [`csv`]) format one flight.
//!
//! Every writer takes a [`FlightFile`]: waypoints and samples in the local frame, the terrain
//! under them, the keep-out cylinders and the [`GeoFrame`] that places the local frame on
//! WGS84. Altitudes are written in the frame asked for and named in every file.

#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

use std::fmt::Write as _;

mod policy;
mod saved;
pub use policy::{
    check_exportable, check_options, datum, flight_file_names, render, render_flights, Datum,
    DatumAt, ExportOptions, Format, Home, Refused, Rendered, DATUM_TOLERANCE_M, MAX_WAYPOINTS,
};
pub use saved::{saved_flights, SavedPlanError};

use agripath::geo::GeoFrame;
use agripath::path::Point;
use agripath::world::Cylinder;
use serde_json::{json, Value};

/// One flight, ready to write as a ground station's file.
#[derive(Debug, Clone)]
pub struct FlightFile<'a> {
    /// Name, for documents.
    pub name: &'a str,
    /// Places the local frame on the Earth.
    pub frame: &'a GeoFrame,
    /// The home position: latitude, longitude (degrees) and altitude AMSL (metres). What a
    /// relative altitude is measured from, the `.plan`'s planned home and the WPL's item 0.
    pub home: [f64; 3],
    /// Waypoints, local frame, start first.
    pub waypoints: &'a [Point],
    /// Terrain height (local z) under each waypoint.
    pub waypoint_ground: &'a [f64],
    /// Seconds to hold at each waypoint (an inspection point's loiter time), one per
    /// waypoint; empty: no holds.
    pub hold_s: &'a [f64],
    /// The flown path's samples, local frame.
    pub samples: &'a [Point],
    /// Terrain height (local z) under each sample.
    pub sample_ground: &'a [f64],
    /// Keep-out cylinders, local frame.
    pub cylinders: &'a [Cylinder],
    /// The sprayer at each waypoint, one per waypoint; empty: the mission sprays nothing.
    pub spray: &'a [Spray],
    /// The ground speed planned from each waypoint to the next, m/s (a field's spraying
    /// speed along its swaths, the cruise speed elsewhere), one per waypoint; empty: no
    /// speed items (the autopilot's own speed).
    pub speed_mps: &'a [f64],
}

/// The sprayer at a waypoint.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Spray {
    /// A dose is sprayed while the UAV holds here (the sprayer on for the hold).
    pub during_hold: bool,
    /// The segment from here to the next waypoint is sprayed.
    pub after: bool,
}

/// How a flight file ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// Return-to-launch where the flight ends over its start, land where it ends elsewhere.
    Auto,
    /// Return-to-launch (MAV_CMD_NAV_RETURN_TO_LAUNCH, 20).
    Rtl,
    /// Land at the last waypoint (MAV_CMD_NAV_LAND, 21).
    Land,
    /// Nothing after the last waypoint (the vehicle holds there).
    None,
}

/// The sprayer's commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sprayer {
    /// ArduPilot's `MAV_CMD_DO_SPRAYER` (216) for ArduPilot; refused for PX4, which has no
    /// sprayer command (give a servo).
    Auto,
    /// `MAV_CMD_DO_SPRAYER` (216), param 1 = 1 on, 0 off (ArduPilot's sprayer library).
    DoSprayer,
    /// `MAV_CMD_DO_SET_SERVO` (183) on output `channel` with `on_pwm` or `off_pwm` µs.
    Servo {
        /// The servo output.
        channel: u16,
        /// PWM that opens the sprayer, µs.
        on_pwm: u16,
        /// PWM that closes it, µs.
        off_pwm: u16,
    },
    /// No sprayer commands (the operator works the sprayer).
    None,
}

/// Which altitude a mission item carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AltitudeFrame {
    /// Above mean sea level (MAVLink frame 0, global).
    Amsl,
    /// Above the home position (MAVLink frame 3, global relative altitude).
    RelativeHome,
    /// Above the terrain (MAVLink frame 10, global terrain altitude; ArduPilot only).
    Terrain,
}

impl AltitudeFrame {
    /// The MAVLink frame number.
    pub fn mav_frame(self) -> u8 {
        match self {
            AltitudeFrame::Amsl => 0,
            AltitudeFrame::RelativeHome => 3,
            AltitudeFrame::Terrain => 10,
        }
    }

    /// A phrase for documents.
    pub fn describe(self) -> &'static str {
        match self {
            AltitudeFrame::Amsl => "metres above mean sea level",
            AltitudeFrame::RelativeHome => "metres above the home position",
            AltitudeFrame::Terrain => "metres above the terrain",
        }
    }
}

/// The autopilot the mission is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Firmware {
    /// ArduPilot (MAV_AUTOPILOT_ARDUPILOTMEGA, 3).
    ArduPilot,
    /// PX4 (MAV_AUTOPILOT_PX4, 12).
    Px4,
}

/// The airframe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Vehicle {
    /// MAV_TYPE_QUADROTOR (2).
    Multirotor,
    /// MAV_TYPE_FIXED_WING (1).
    FixedWing,
}

/// Options of ground-station files.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FileOptions {
    /// Autopilot.
    pub firmware: Firmware,
    /// Airframe.
    pub vehicle: Vehicle,
    /// Altitude frame of every item.
    pub altitude: AltitudeFrame,
    /// Cruise speed, m/s.
    pub cruise_speed: f64,
    /// Hover speed, m/s.
    pub hover_speed: f64,
    /// Start with a takeoff to the first waypoint's altitude.
    pub takeoff: bool,
    /// What follows the last waypoint.
    pub end: End,
    /// The sprayer's commands, where the mission sprays.
    pub sprayer: Sprayer,
}

impl Default for FileOptions {
    fn default() -> Self {
        Self {
            firmware: Firmware::ArduPilot,
            vehicle: Vehicle::Multirotor,
            altitude: AltitudeFrame::Amsl,
            cruise_speed: 10.0,
            hover_speed: 5.0,
            takeoff: true,
            end: End::Auto,
            sprayer: Sprayer::Auto,
        }
    }
}

/// Why a file could not be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// The terrain altitude frame is ArduPilot's alone.
    #[error("the terrain altitude frame (MAVLink frame 10) is ArduPilot only; PX4 missions use amsl or relative")]
    TerrainFrameOnPx4,
    /// Nothing to write.
    #[error("the mission has no waypoints")]
    Empty,
    /// PX4 has no sprayer command.
    #[error("the mission sprays, and PX4 has no sprayer command: give a servo output (--sprayer servo --servo-channel N), or --sprayer none to work the sprayer by hand")]
    NoSprayerOnPx4,
}

const MAV_CMD_NAV_WAYPOINT: u16 = 16;
const MAV_CMD_NAV_LOITER_TIME: u16 = 19;
const MAV_CMD_NAV_RETURN_TO_LAUNCH: u16 = 20;
const MAV_CMD_NAV_LAND: u16 = 21;
const MAV_CMD_NAV_TAKEOFF: u16 = 22;
const MAV_CMD_DO_CHANGE_SPEED: u16 = 178;
const MAV_CMD_DO_SET_SERVO: u16 = 183;
const MAV_CMD_DO_SPRAYER: u16 = 216;
/// MAV_FRAME_MISSION: an item without a position.
const FRAME_MISSION: u8 = 2;

/// DO_CHANGE_SPEED to `v` m/s: speed type 1 (ground speed), throttle -1 (unchanged).
fn speed_item(v: f64) -> Item {
    Item {
        command: MAV_CMD_DO_CHANGE_SPEED,
        frame: FRAME_MISSION,
        params: [1.0, v, -1.0, 0.0, 0.0, 0.0, 0.0],
    }
}

/// One mission item: command, frame, the seven parameters (NaN written as null in .plan).
struct Item {
    command: u16,
    frame: u8,
    params: [f64; 7],
}

/// The mission item number (1-based: the `.plan`'s `doJumpId`, the WPL's sequence number
/// after home's 0) of each waypoint's arrival, as [`qgc_plan`] and [`wpl`] write them.
pub fn waypoint_items(m: &FlightFile<'_>, o: &FileOptions) -> Result<Vec<usize>, ExportError> {
    Ok(items_at(m, o)?.1)
}

fn items(m: &FlightFile<'_>, o: &FileOptions) -> Result<Vec<Item>, ExportError> {
    Ok(items_at(m, o)?.0)
}

fn items_at(m: &FlightFile<'_>, o: &FileOptions) -> Result<(Vec<Item>, Vec<usize>), ExportError> {
    if m.waypoints.is_empty() {
        return Err(ExportError::Empty);
    }
    if o.altitude == AltitudeFrame::Terrain && o.firmware == Firmware::Px4 {
        return Err(ExportError::TerrainFrameOnPx4);
    }
    let home_amsl = m.home[2];
    let alt = |i: usize| -> f64 {
        let p = m.waypoints[i];
        match o.altitude {
            AltitudeFrame::Amsl => m.frame.amsl(p[2]),
            AltitudeFrame::RelativeHome => m.frame.amsl(p[2]) - home_amsl,
            AltitudeFrame::Terrain => p[2] - m.waypoint_ground[i],
        }
    };
    let frame = o.altitude.mav_frame();
    let mut out = Vec::new();
    if o.takeoff {
        let g = m.frame.to_wgs84(m.waypoints[0]);
        out.push(Item {
            command: MAV_CMD_NAV_TAKEOFF,
            frame,
            params: [0.0, 0.0, 0.0, f64::NAN, g[0], g[1], alt(0)],
        });
    }
    let sprays = m.spray.iter().any(|s| s.during_hold || s.after);
    let sprayer = match (o.sprayer, o.firmware) {
        (Sprayer::Auto, Firmware::Px4) if sprays => return Err(ExportError::NoSprayerOnPx4),
        (Sprayer::Auto, _) => Sprayer::DoSprayer,
        (s, _) => s,
    };
    let switch = |on: bool| -> Option<Item> {
        let params = match sprayer {
            Sprayer::Auto | Sprayer::DoSprayer => {
                [f64::from(u8::from(on)), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
            }
            Sprayer::Servo {
                channel,
                on_pwm,
                off_pwm,
            } => [
                f64::from(channel),
                f64::from(if on { on_pwm } else { off_pwm }),
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
            ],
            Sprayer::None => return None,
        };
        Some(Item {
            command: if matches!(sprayer, Sprayer::Servo { .. }) {
                MAV_CMD_DO_SET_SERVO
            } else {
                MAV_CMD_DO_SPRAYER
            },
            frame: FRAME_MISSION,
            params,
        })
    };
    let nav = |i: usize, hold: f64| -> Item {
        let g = m.frame.to_wgs84(m.waypoints[i]);
        match o.vehicle {
            // A fixed wing ignores a waypoint's hold time: it circles instead, at the
            // autopilot's default radius.
            Vehicle::FixedWing if hold > 0.0 => Item {
                command: MAV_CMD_NAV_LOITER_TIME,
                frame,
                params: [hold, 0.0, 0.0, 0.0, g[0], g[1], alt(i)],
            },
            // Param 1 of a waypoint: seconds to hold there (rotary wing); param 4, the yaw,
            // unset (the autopilot's own heading behaviour).
            _ => Item {
                command: MAV_CMD_NAV_WAYPOINT,
                frame,
                params: [hold, 0.0, 0.0, f64::NAN, g[0], g[1], alt(i)],
            },
        }
    };
    // The ground speed of the way from waypoint `i` on, where it changes: DO_CHANGE_SPEED,
    // speed type 1 (ground speed, as ArduPilot and PX4 read it for a multirotor), throttle
    // -1 (unchanged). A command after a navigation item runs once that item is reached.
    let mut speed = f64::NAN;
    let mut set_speed = |i: usize, out: &mut Vec<Item>| {
        if let Some(&v) = m.speed_mps.get(i).filter(|&&v| v != speed) {
            speed = v;
            out.push(speed_item(v));
        }
    };
    // The sprayer is off at take-off. A hold whose sprayer differs from the way in is
    // flown as a waypoint without hold, the switch, then the hold at the same place (a
    // command between two navigation items runs once the first is done).
    let mut on = false;
    let mut at = Vec::with_capacity(m.waypoints.len());
    for i in 0..m.waypoints.len() {
        let hold = m.hold_s.get(i).copied().unwrap_or(0.0);
        let sp = m.spray.get(i).copied().unwrap_or_default();
        if hold > 0.0 && sp.during_hold != on {
            out.push(nav(i, 0.0));
            out.extend(switch(sp.during_hold));
            on = sp.during_hold;
        }
        if i == 0 {
            // The way to the first waypoint (from the takeoff) at its own speed.
            set_speed(0, &mut out);
        }
        out.push(nav(i, hold));
        at.push(out.len());
        // The speed of the way on first, then the sprayer: a sprayed way starts at its speed.
        if i + 1 < m.waypoints.len() {
            set_speed(i, &mut out);
        }
        if sp.after != on {
            out.extend(switch(sp.after));
            on = sp.after;
        }
    }
    if on {
        out.extend(switch(false));
    }
    out.extend(end_item(m, o, frame));
    Ok((out, at))
}

/// What follows the last waypoint (`o.end`): return-to-launch, a landing on the ground under
/// it in the items' altitude frame `frame`, or nothing.
fn end_item(m: &FlightFile<'_>, o: &FileOptions, frame: u8) -> Option<Item> {
    let home_amsl = m.home[2];
    let (first, last) = (m.waypoints[0], m.waypoints[m.waypoints.len() - 1]);
    let back = (first[0] - last[0]).hypot(first[1] - last[1]) <= 1.0;
    match (o.end, back) {
        (End::Rtl, _) | (End::Auto, true) => Some(Item {
            command: MAV_CMD_NAV_RETURN_TO_LAUNCH,
            frame: FRAME_MISSION,
            params: [0.0; 7],
        }),
        (End::Land, _) | (End::Auto, false) => {
            let g = m.frame.to_wgs84(last);
            // The autopilot descends to the ground whatever the altitude says; written as
            // the ground under the last waypoint in the item's frame, not 0 (which in the
            // AMSL frame lies below any ground above the sea).
            let ground = m.waypoint_ground[m.waypoints.len() - 1];
            let alt = match o.altitude {
                AltitudeFrame::Amsl => m.frame.amsl(ground),
                AltitudeFrame::RelativeHome => m.frame.amsl(ground) - home_amsl,
                AltitudeFrame::Terrain => 0.0,
            };
            Some(Item {
                command: MAV_CMD_NAV_LAND,
                frame,
                params: [0.0, 0.0, 0.0, f64::NAN, g[0], g[1], alt],
            })
        }
        (End::None, _) => None,
    }
}

fn num(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// A QGroundControl `.plan` file (JSON): mission items, keep-out circles as an exclusion
/// geofence, and (empty) rally points.
pub fn qgc_plan(m: &FlightFile<'_>, o: &FileOptions) -> Result<String, ExportError> {
    let items = items(m, o)?;
    let home = m.home;
    let qgc_items: Vec<Value> = items
        .iter()
        .enumerate()
        .map(|(i, it)| {
            json!({
                "type": "SimpleItem",
                "command": it.command,
                "frame": it.frame,
                "params": it.params.iter().map(|&v| num(v)).collect::<Vec<_>>(),
                "autoContinue": true,
                "doJumpId": i + 1,
            })
        })
        .collect();
    let circles: Vec<Value> = m
        .cylinders
        .iter()
        .map(|c| {
            let g = m.frame.to_wgs84([c.center[0], c.center[1], 0.0]);
            json!({"circle": {"center": [g[0], g[1]], "radius": c.radius_m}, "inclusion": false, "version": 1})
        })
        .collect();
    let plan = json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "agripath",
        "mission": {
            "version": 2,
            "firmwareType": match o.firmware { Firmware::ArduPilot => 3, Firmware::Px4 => 12 },
            "vehicleType": match o.vehicle { Vehicle::Multirotor => 2, Vehicle::FixedWing => 1 },
            "cruiseSpeed": o.cruise_speed,
            "hoverSpeed": o.hover_speed,
            "plannedHomePosition": [home[0], home[1], home[2]],
            "items": qgc_items,
        },
        "geoFence": {"version": 2, "circles": circles, "polygons": []},
        "rallyPoints": {"version": 2, "points": []},
    });
    Ok(serde_json::to_string_pretty(&plan).unwrap_or_default() + "\n")
}

/// A QGC WPL 110 waypoint file: tab-separated, home as item 0.
pub fn wpl(m: &FlightFile<'_>, o: &FileOptions) -> Result<String, ExportError> {
    let items = items(m, o)?;
    let home = m.home;
    let mut s = String::from("QGC WPL 110\n");
    let _ = writeln!(
        s,
        "0\t1\t0\t{MAV_CMD_NAV_WAYPOINT}\t0\t0\t0\t0\t{:.8}\t{:.8}\t{:.3}\t1",
        home[0], home[1], home[2]
    );
    for (i, it) in items.iter().enumerate() {
        // An unset parameter (NaN; null in a .plan) is written `nan`, as QGroundControl
        // writes it: not 0, which is a heading (north) for the yaw of a waypoint.
        let p = it.params;
        let text = |v: f64| {
            if v.is_finite() {
                v.to_string()
            } else {
                "nan".to_string()
            }
        };
        let _ = writeln!(
            s,
            "{}\t0\t{}\t{}\t{}\t{}\t{}\t{}\t{:.8}\t{:.8}\t{:.3}\t1",
            i + 1,
            it.frame,
            it.command,
            text(p[0]),
            text(p[1]),
            text(p[2]),
            text(p[3]),
            p[4],
            p[5],
            p[6]
        );
    }
    Ok(s)
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Points of a circle of `radius` around `center`, closed, in the local frame.
fn ring(center: [f64; 2], radius: f64, z: f64) -> Vec<Point> {
    (0..=64)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 64.0;
            [
                center[0] + radius * a.cos(),
                center[1] + radius * a.sin(),
                z,
            ]
        })
        .collect()
}

/// A KML 2.2 document: the waypoint line at absolute altitudes (AMSL) and each keep-out
/// cylinder as an extruded polygon up to its top.
pub fn kml(m: &FlightFile<'_>) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n");
    let _ = writeln!(s, "<name>{}</name>", xml_escape(m.name));
    let _ = writeln!(
        s,
        "<description>Altitudes in {}, {}.</description>",
        AltitudeFrame::Amsl.describe(),
        xml_escape(&m.frame.spec().vertical_datum)
    );
    s.push_str("<Placemark>\n<name>flight path</name>\n<LineString>\n<altitudeMode>absolute</altitudeMode>\n<coordinates>\n");
    for p in m.waypoints {
        let g = m.frame.to_wgs84(*p);
        let _ = writeln!(s, "{:.8},{:.8},{:.3}", g[1], g[0], g[2]);
    }
    s.push_str("</coordinates>\n</LineString>\n</Placemark>\n");
    for (i, c) in m.cylinders.iter().enumerate() {
        let _ = writeln!(
            s,
            "<Placemark>\n<name>keep-out {i}</name>\n<Polygon>\n<extrude>1</extrude>"
        );
        let top = c.top_m;
        match top {
            Some(_) => s.push_str("<altitudeMode>absolute</altitudeMode>\n"),
            None => s.push_str("<altitudeMode>clampToGround</altitudeMode>\n"),
        }
        s.push_str("<outerBoundaryIs>\n<LinearRing>\n<coordinates>\n");
        for p in ring(c.center, c.radius_m, top.unwrap_or(0.0)) {
            let g = m.frame.to_wgs84(p);
            let _ = writeln!(
                s,
                "{:.8},{:.8},{:.3}",
                g[1],
                g[0],
                if top.is_some() { g[2] } else { 0.0 }
            );
        }
        s.push_str("</coordinates>\n</LinearRing>\n</outerBoundaryIs>\n</Polygon>\n</Placemark>\n");
    }
    s.push_str("</Document>\n</kml>\n");
    s
}

/// A GeoJSON FeatureCollection (RFC 7946): the waypoint line as `[longitude, latitude]`
/// positions with the AMSL altitudes in a property (RFC 7946's third value is an ellipsoidal
/// height, which needs a geoid model this file does not assume), and keep-out polygons.
pub fn geojson(m: &FlightFile<'_>) -> String {
    let coords: Vec<Value> = m
        .waypoints
        .iter()
        .map(|p| {
            let g = m.frame.to_wgs84(*p);
            json!([g[1], g[0]])
        })
        .collect();
    let amsl: Vec<f64> = m.waypoints.iter().map(|p| m.frame.amsl(p[2])).collect();
    let agl: Vec<f64> = m
        .waypoints
        .iter()
        .zip(m.waypoint_ground)
        .map(|(p, g)| p[2] - g)
        .collect();
    let mut features = vec![json!({
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": coords},
        "properties": {
            "name": m.name,
            "altitudes_amsl_m": amsl,
            "heights_agl_m": agl,
            "altitude_reference": format!("metres above mean sea level ({}); positions carry no height", m.frame.spec().vertical_datum),
        }
    })];
    for (i, c) in m.cylinders.iter().enumerate() {
        let ring: Vec<Value> = ring(c.center, c.radius_m, 0.0)
            .into_iter()
            .map(|p| {
                let g = m.frame.to_wgs84(p);
                json!([g[1], g[0]])
            })
            .collect();
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Polygon", "coordinates": [ring]},
            "properties": {
                "name": format!("keep-out {i}"),
                "radius_m": c.radius_m,
                "top_amsl_m": c.top_m.map(|t| m.frame.amsl(t)),
            }
        }));
    }
    serde_json::to_string_pretty(&json!({"type": "FeatureCollection", "features": features}))
        .unwrap_or_default()
        + "\n"
}

/// Every sample of the flown path: local x, y, z, latitude, longitude, AMSL and AGL.
pub fn csv(m: &FlightFile<'_>) -> String {
    let mut s = String::from("index,x_m,y_m,z_m,lat_deg,lon_deg,amsl_m,agl_m\n");
    for (i, (p, g)) in m.samples.iter().zip(m.sample_ground).enumerate() {
        let w = m.frame.to_wgs84(*p);
        let _ = writeln!(
            s,
            "{i},{:.3},{:.3},{:.3},{:.8},{:.8},{:.3},{:.3}",
            p[0],
            p[1],
            p[2],
            w[0],
            w[1],
            w[2],
            p[2] - g
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use agripath::geo::GeoSpec;

    fn mission<'a>(
        frame: &'a GeoFrame,
        wps: &'a [Point],
        ground: &'a [f64],
        cyl: &'a [Cylinder],
    ) -> FlightFile<'a> {
        FlightFile {
            name: "t & <u>",
            frame,
            home: frame.spec().home,
            waypoints: wps,
            waypoint_ground: ground,
            hold_s: &[],
            samples: wps,
            sample_ground: ground,
            cylinders: cyl,
            spray: &[],
            speed_mps: &[],
        }
    }

    /// Each item of a `.plan`'s mission: its command and its parameter `k` (NaN for null).
    fn commands(v: &Value, k: usize) -> Vec<(u64, f64)> {
        v["mission"]["items"]
            .as_array()
            .unwrap()
            .iter()
            .map(|it| {
                (
                    it["command"].as_u64().unwrap(),
                    it["params"][k].as_f64().unwrap_or(f64::NAN),
                )
            })
            .collect()
    }

    fn frame() -> GeoFrame {
        GeoFrame::new(GeoSpec {
            home: [45.0, 7.0, 300.0],
            datum_amsl_m: 0.0,
            vertical_datum: "EGM96".into(),
        })
    }

    #[test]
    fn altitude_frames_are_written_on_every_item() {
        let f = frame();
        let wps = [[0.0, 0.0, 350.0], [1000.0, 500.0, 420.0]];
        let ground = [300.0, 310.0];
        let cyl = [Cylinder {
            center: [500.0, 0.0],
            radius_m: 50.0,
            top_m: Some(400.0),
        }];
        let m = mission(&f, &wps, &ground, &cyl);
        for (alt, frame_no, expect) in [
            (AltitudeFrame::Amsl, 0, [350.0, 420.0]),
            (AltitudeFrame::RelativeHome, 3, [50.0, 120.0]),
            (AltitudeFrame::Terrain, 10, [50.0, 110.0]),
        ] {
            let o = FileOptions {
                altitude: alt,
                end: End::Rtl,
                ..Default::default()
            };
            let v: Value = serde_json::from_str(&qgc_plan(&m, &o).unwrap()).unwrap();
            let items = v["mission"]["items"].as_array().unwrap();
            assert_eq!(items.len(), 4);
            assert_eq!(items[0]["command"], 22);
            assert_eq!(items[3]["command"], 20);
            for (i, it) in items[1..3].iter().enumerate() {
                assert_eq!(it["frame"], frame_no);
                assert!((it["params"][6].as_f64().unwrap() - expect[i]).abs() < 1e-9);
                assert!(it["params"][3].is_null(), "yaw left to the autopilot");
            }
            assert_eq!(v["geoFence"]["circles"][0]["inclusion"], false);
            let w = wpl(&m, &o).unwrap();
            let line: Vec<&str> = w.lines().nth(2).unwrap().split('\t').collect();
            assert_eq!(line.len(), 12);
            assert_eq!(line[2], frame_no.to_string());
        }
        let px4 = FileOptions {
            firmware: Firmware::Px4,
            altitude: AltitudeFrame::Terrain,
            ..Default::default()
        };
        assert_eq!(qgc_plan(&m, &px4), Err(ExportError::TerrainFrameOnPx4));
        let k = kml(&m);
        assert!(k.contains("<name>t &amp; &lt;u&gt;</name>"));
        assert!(k.contains("xmlns=\"http://www.opengis.net/kml/2.2\""));
        let g: Value = serde_json::from_str(&geojson(&m)).unwrap();
        let first = &g["features"][0]["geometry"]["coordinates"][0];
        assert!(
            (first[0].as_f64().unwrap() - 7.0).abs() < 1e-9,
            "longitude first"
        );
        assert!((first[1].as_f64().unwrap() - 45.0).abs() < 1e-9);
        assert_eq!(csv(&m).lines().count(), 3);
    }

    #[test]
    fn relative_altitudes_are_above_the_home_given() {
        let f = frame();
        let wps = [[0.0, 0.0, 350.0], [1000.0, 500.0, 420.0]];
        let ground = [300.0, 310.0];
        let m = FlightFile {
            home: [45.01, 7.01, 250.0],
            ..mission(&f, &wps, &ground, &[])
        };
        let o = FileOptions {
            altitude: AltitudeFrame::RelativeHome,
            takeoff: false,
            ..Default::default()
        };
        let v: Value = serde_json::from_str(&qgc_plan(&m, &o).unwrap()).unwrap();
        assert_eq!(
            v["mission"]["plannedHomePosition"],
            json!([45.01, 7.01, 250.0])
        );
        let items = v["mission"]["items"].as_array().unwrap();
        assert!((items[1]["params"][6].as_f64().unwrap() - 170.0).abs() < 1e-9);
        let w = wpl(&m, &o).unwrap();
        let home: Vec<&str> = w.lines().nth(1).unwrap().split('\t').collect();
        assert_eq!(
            (home[8], home[9], home[10]),
            ("45.01000000", "7.01000000", "250.000")
        );
    }

    #[test]
    fn holds_become_hold_times_or_loiter_items() {
        let f = frame();
        let wps = [[0.0, 0.0, 350.0], [1000.0, 500.0, 420.0], [0.0, 0.0, 350.0]];
        let ground = [300.0, 310.0, 300.0];
        let hold = [0.0, 45.0, 0.0];
        let m = FlightFile {
            hold_s: &hold,
            ..mission(&f, &wps, &ground, &[])
        };
        for (vehicle, command) in [(Vehicle::Multirotor, 16), (Vehicle::FixedWing, 19)] {
            let o = FileOptions {
                vehicle,
                takeoff: false,
                end: End::None,
                ..Default::default()
            };
            let v: Value = serde_json::from_str(&qgc_plan(&m, &o).unwrap()).unwrap();
            let items = v["mission"]["items"].as_array().unwrap();
            assert_eq!(items.len(), 3);
            assert_eq!(items[1]["command"], command);
            assert_eq!(items[1]["params"][0], 45.0);
            assert!((items[1]["params"][6].as_f64().unwrap() - 420.0).abs() < 1e-9);
            for i in [0, 2] {
                assert_eq!(items[i]["command"], 16);
                assert_eq!(items[i]["params"][0], 0.0);
            }
            let w = wpl(&m, &o).unwrap();
            let line: Vec<&str> = w.lines().nth(3).unwrap().split('\t').collect();
            assert_eq!((line[3], line[4]), (command.to_string().as_str(), "45"));
        }
    }

    #[test]
    fn flights_take_off_and_end_by_default_and_yaw_is_left_unset() {
        let f = frame();
        let back = [[0.0, 0.0, 350.0], [1000.0, 500.0, 420.0], [0.0, 0.0, 350.0]];
        let away = [[0.0, 0.0, 350.0], [1000.0, 500.0, 420.0]];
        let ground = [300.0, 310.0, 300.0];
        for (wps, end) in [(&back[..], 20), (&away[..], 21)] {
            let m = mission(&f, wps, &ground[..wps.len()], &[]);
            let o = FileOptions::default();
            let v: Value = serde_json::from_str(&qgc_plan(&m, &o).unwrap()).unwrap();
            let items = v["mission"]["items"].as_array().unwrap();
            assert_eq!(items.len(), wps.len() + 2);
            assert_eq!(items[0]["command"], 22);
            assert_eq!(items[items.len() - 1]["command"], end);
            // The WPL writes the unset yaw as nan, like the .plan's null, never 0 (north).
            let w = wpl(&m, &o).unwrap();
            for line in w.lines().skip(3).take(wps.len()) {
                let fields: Vec<&str> = line.split('\t').collect();
                assert_eq!((fields[3], fields[7]), ("16", "nan"), "{line}");
            }
            let none = FileOptions {
                takeoff: false,
                end: End::None,
                ..o
            };
            let v: Value = serde_json::from_str(&qgc_plan(&m, &none).unwrap()).unwrap();
            assert_eq!(v["mission"]["items"].as_array().unwrap().len(), wps.len());
        }
    }

    #[test]
    fn the_sprayer_is_switched_at_the_right_items() {
        let f = frame();
        // Start, A (a dose while holding 30 s), B (sprayed on the way in from A), start.
        let wps = [
            [0.0, 0.0, 350.0],
            [1000.0, 0.0, 350.0],
            [1500.0, 0.0, 350.0],
            [2000.0, 0.0, 350.0],
            [0.0, 0.0, 350.0],
        ];
        let ground = [300.0; 5];
        let hold = [0.0, 30.0, 0.0, 0.0, 0.0];
        let spray = [
            Spray::default(),
            Spray {
                during_hold: true,
                after: true,
            },
            Spray {
                during_hold: false,
                after: true,
            },
            Spray::default(),
            Spray::default(),
        ];
        let m = FlightFile {
            hold_s: &hold,
            spray: &spray,
            speed_mps: &[],
            ..mission(&f, &wps, &ground, &[])
        };
        let o = FileOptions::default();
        let v: Value = serde_json::from_str(&qgc_plan(&m, &o).unwrap()).unwrap();
        let got = commands(&v, 0);
        assert_eq!(
            got,
            vec![
                (22, 0.0),
                (16, 0.0),
                // Arrive at A, sprayer on, hold 30 s spraying, fly on spraying to B.
                (16, 0.0),
                (216, 1.0),
                (16, 30.0),
                (16, 0.0),
                (16, 0.0),
                // At B the sprayer goes off.
                (216, 0.0),
                (16, 0.0),
                (20, 0.0),
            ]
        );
        assert_eq!(waypoint_items(&m, &o).unwrap(), vec![2, 5, 6, 7, 9]);
        // A servo instead, on output 10 at 1950 / 1050 µs.
        let servo = FileOptions {
            sprayer: Sprayer::Servo {
                channel: 10,
                on_pwm: 1950,
                off_pwm: 1050,
            },
            ..o
        };
        let v: Value = serde_json::from_str(&qgc_plan(&m, &servo).unwrap()).unwrap();
        let items = v["mission"]["items"].as_array().unwrap();
        assert_eq!(items[3]["command"], 183);
        assert_eq!(
            (
                items[3]["params"][0].as_f64(),
                items[3]["params"][1].as_f64()
            ),
            (Some(10.0), Some(1950.0))
        );
        assert_eq!(items[7]["params"][1].as_f64(), Some(1050.0));
        // PX4 has no sprayer command: refused unless a servo (or none) is given.
        let px4 = FileOptions {
            firmware: Firmware::Px4,
            ..o
        };
        assert_eq!(qgc_plan(&m, &px4), Err(ExportError::NoSprayerOnPx4));
        assert!(qgc_plan(
            &m,
            &FileOptions {
                sprayer: Sprayer::None,
                ..px4
            }
        )
        .is_ok());
    }

    #[test]
    fn the_planned_speeds_are_set_where_they_change() {
        let f = frame();
        let wps = [
            [0.0, 0.0, 20.0],
            [100.0, 0.0, 20.0],
            [200.0, 0.0, 20.0],
            [300.0, 0.0, 20.0],
            [0.0, 0.0, 20.0],
        ];
        let ground = [0.0; 5];
        // Cruise to A, 6 m/s from A to C, cruise home.
        let speed = [8.0, 6.0, 6.0, 8.0, 8.0];
        let m = FlightFile {
            speed_mps: &speed,
            ..mission(&f, &wps, &ground, &[])
        };
        let v: Value =
            serde_json::from_str(&qgc_plan(&m, &FileOptions::default()).unwrap()).unwrap();
        let got = commands(&v, 1);
        assert_eq!(
            got,
            vec![
                (22, 0.0),
                (178, 8.0),
                (16, 0.0),
                // At A (the second waypoint) the swath starts: 6 m/s on to C.
                (16, 0.0),
                (178, 6.0),
                (16, 0.0),
                (16, 0.0),
                // At C, the cruise speed home.
                (178, 8.0),
                (16, 0.0),
                (20, 0.0),
            ]
        );
        // Ground speed (speed type 1), throttle unchanged (-1).
        let it = &v["mission"]["items"][1]["params"];
        assert_eq!((it[0].as_f64(), it[2].as_f64()), (Some(1.0), Some(-1.0)));
        // The waypoints' item numbers skip the speed items.
        assert_eq!(
            waypoint_items(&m, &FileOptions::default()).unwrap(),
            vec![3, 4, 6, 7, 9]
        );
    }
}
