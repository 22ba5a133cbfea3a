//! Geographic anchoring: the local frame (x east, y north, metres) as a transverse Mercator
//! projection of the WGS84 ellipsoid centred on a home point, and altitudes above mean sea
//! level.
//!
//! The projection is the Krüger series to fourth order in the third flattening (Karney,
//! "Transverse Mercator with an accuracy of a few nanometers", J. Geodesy 85, 2011): far
//! below a millimetre within hundreds of kilometres of home, so a local <-> WGS84 round trip
//! is exact to well under a centimetre over any planning area. The central meridian is the
//! home's, the scale on it 1, and home is the origin. Local `z` is an altitude, not an ENU
//! "up": `AMSL = z + datum_amsl_m`.

use serde::{Deserialize, Serialize};

/// WGS84 semi-major axis, metres.
const A: f64 = 6_378_137.0;
/// WGS84 flattening.
const F: f64 = 1.0 / 298.257_223_563;

/// Where the local frame sits on the Earth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoSpec {
    /// Home `[latitude, longitude, altitude AMSL]` in degrees, degrees, metres: the local
    /// origin horizontally, and the launch point of missions.
    pub home: [f64; 3],
    /// AMSL altitude of local `z = 0`, metres (0: local z is AMSL).
    #[serde(default)]
    pub datum_amsl_m: f64,
    /// The vertical datum of altitudes and terrain, for the record (e.g. "EGM96").
    #[serde(default = "default_datum")]
    pub vertical_datum: String,
}

fn default_datum() -> String {
    "EGM96".to_string()
}

/// The projection of a [`GeoSpec`].
#[derive(Debug, Clone, PartialEq)]
pub struct GeoFrame {
    spec: GeoSpec,
    lon0: f64,
    n0: f64,
    k: Series,
}

#[derive(Debug, Clone, PartialEq)]
struct Series {
    a_rect: f64,
    e: f64,
    alpha: [f64; 4],
    beta: [f64; 4],
    delta: [f64; 4],
}

impl Series {
    fn wgs84() -> Self {
        let n = F / (2.0 - F);
        let (n2, n3, n4) = (n * n, n * n * n, n * n * n * n);
        Self {
            a_rect: A / (1.0 + n) * (1.0 + n2 / 4.0 + n4 / 64.0),
            e: (F * (2.0 - F)).sqrt(),
            alpha: [
                n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0 + 41.0 * n4 / 180.0,
                13.0 * n2 / 48.0 - 3.0 * n3 / 5.0 + 557.0 * n4 / 1440.0,
                61.0 * n3 / 240.0 - 103.0 * n4 / 140.0,
                49561.0 * n4 / 161_280.0,
            ],
            beta: [
                n / 2.0 - 2.0 * n2 / 3.0 + 37.0 * n3 / 96.0 - n4 / 360.0,
                n2 / 48.0 + n3 / 15.0 - 437.0 * n4 / 1440.0,
                17.0 * n3 / 480.0 - 37.0 * n4 / 840.0,
                4397.0 * n4 / 161_280.0,
            ],
            delta: [
                2.0 * n - 2.0 * n2 / 3.0 - 2.0 * n3 + 116.0 * n4 / 45.0,
                7.0 * n2 / 3.0 - 8.0 * n3 / 5.0 - 227.0 * n4 / 45.0,
                56.0 * n3 / 15.0 - 136.0 * n4 / 35.0,
                4279.0 * n4 / 630.0,
            ],
        }
    }

    /// Easting and northing (from the equator) of (lat, lon - lon0), radians.
    fn forward(&self, lat: f64, dlon: f64) -> (f64, f64) {
        let s = lat.sin();
        let t = (s.atanh() - self.e * (self.e * s).atanh()).sinh();
        let xi = t.atan2(dlon.cos());
        let eta = (dlon.sin() / (1.0 + t * t).sqrt()).atanh();
        let (mut x, mut y) = (eta, xi);
        for (j, a) in self.alpha.iter().enumerate() {
            let k = 2.0 * (j + 1) as f64;
            x += a * (k * xi).cos() * (k * eta).sinh();
            y += a * (k * xi).sin() * (k * eta).cosh();
        }
        (self.a_rect * x, self.a_rect * y)
    }

    /// Latitude and longitude offset (radians) of an easting and northing.
    fn inverse(&self, e: f64, n: f64) -> (f64, f64) {
        let xi = n / self.a_rect;
        let eta = e / self.a_rect;
        let (mut xp, mut ep) = (xi, eta);
        for (j, b) in self.beta.iter().enumerate() {
            let k = 2.0 * (j + 1) as f64;
            xp -= b * (k * xi).sin() * (k * eta).cosh();
            ep -= b * (k * xi).cos() * (k * eta).sinh();
        }
        let chi = (xp.sin() / ep.cosh()).asin();
        let mut lat = chi;
        for (j, d) in self.delta.iter().enumerate() {
            let k = 2.0 * (j + 1) as f64;
            lat += d * (k * chi).sin();
        }
        (lat, ep.sinh().atan2(xp.cos()))
    }
}

impl GeoFrame {
    /// The frame anchored at `spec.home`.
    pub fn new(spec: GeoSpec) -> Self {
        let k = Series::wgs84();
        let (_, n0) = k.forward(spec.home[0].to_radians(), 0.0);
        Self {
            lon0: spec.home[1].to_radians(),
            n0,
            k,
            spec,
        }
    }

    /// The anchor.
    pub fn spec(&self) -> &GeoSpec {
        &self.spec
    }

    /// `[latitude, longitude, AMSL]` (degrees, degrees, metres) of a local point.
    pub fn to_wgs84(&self, p: [f64; 3]) -> [f64; 3] {
        let (lat, dlon) = self.k.inverse(p[0], p[1] + self.n0);
        let mut lon = (self.lon0 + dlon).to_degrees();
        if lon > 180.0 {
            lon -= 360.0;
        } else if lon < -180.0 {
            lon += 360.0;
        }
        [lat.to_degrees(), lon, p[2] + self.spec.datum_amsl_m]
    }

    /// The local point of `[latitude, longitude, AMSL]`.
    pub fn to_local(&self, g: [f64; 3]) -> [f64; 3] {
        let mut dlon = g[1].to_radians() - self.lon0;
        let pi = std::f64::consts::PI;
        if dlon > pi {
            dlon -= 2.0 * pi;
        } else if dlon < -pi {
            dlon += 2.0 * pi;
        }
        let (x, n) = self.k.forward(g[0].to_radians(), dlon);
        [x, n - self.n0, g[2] - self.spec.datum_amsl_m]
    }

    /// AMSL altitude of a local altitude.
    pub fn amsl(&self, z: f64) -> f64 {
        z + self.spec.datum_amsl_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(lat: f64, lon: f64) -> GeoFrame {
        GeoFrame::new(GeoSpec {
            home: [lat, lon, 100.0],
            datum_amsl_m: 0.0,
            vertical_datum: "EGM96".into(),
        })
    }

    #[test]
    fn round_trips_under_a_centimetre_over_20_km() {
        for lat in [0.0, 45.0, 60.0, -33.9] {
            let f = frame(lat, 105.6);
            for i in -4..=4 {
                for j in -4..=4 {
                    let p = [i as f64 * 5000.0, j as f64 * 5000.0, 250.0];
                    let q = f.to_local(f.to_wgs84(p));
                    let err = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                    // The fourth-order series leaves a few micrometres; the target is 1 cm.
                    assert!(err < 1e-4, "lat {lat}: {err} m at {p:?}");
                    assert_eq!(q[2], 250.0);
                }
            }
        }
    }

    #[test]
    fn distances_match_the_ellipsoid() {
        // Home maps to the origin; a degree of latitude at 45 degrees is
        // 111132.954 - 559.822 cos 2φ + 1.175 cos 4φ = 111131.78 m long.
        let f = frame(45.0, 10.0);
        let home = f.to_wgs84([0.0, 0.0, 0.0]);
        assert!(
            (home[0] - 45.0).abs() < 1e-9 && (home[1] - 10.0).abs() < 1e-9,
            "{home:?}"
        );
        let north = f.to_wgs84([0.0, 1000.0, 0.0]);
        let per_degree = 1000.0 / (north[0] - 45.0);
        assert!((per_degree - 111_131.78).abs() < 0.2, "{per_degree}");
        // 1 km east at 45 degrees: the parallel's radius is N cos(lat), N = a / sqrt(1 - e2 sin2).
        let east = f.to_wgs84([1000.0, 0.0, 0.0]);
        let e2 = F * (2.0 - F);
        let n = A / (1.0 - e2 * 0.5).sqrt();
        let expect = (1000.0 / (n * 45f64.to_radians().cos())).to_degrees();
        assert!(
            ((east[1] - 10.0) - expect).abs() < 1e-9,
            "{}",
            east[1] - 10.0
        );
    }
}
