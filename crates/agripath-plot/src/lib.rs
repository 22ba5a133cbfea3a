//! Figures of agripath plans and comparisons, each written as PNG and SVG: the environment
//! and 3D paths (the paper's Fig. 1, 3 and 5), a top view, convergence curves (Fig. 2 and 4;
//! median and interquartile band over runs), the altitude profile, and box plots.
//!
//! Text is drawn with an embedded DejaVu Sans font (`fonts/`, with its licence), so nothing
//! needs system font libraries.

#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

use std::path::{Path, PathBuf};
use std::sync::Once;

use agripath::path::Point;
use agripath::world::World;
use agripath::Space;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Width and height of every figure, pixels.
pub const SIZE: (u32, u32) = (1200, 900);

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("{file}: cannot draw the figure: {reason}")]
pub struct PlotError {
    /// The file.
    pub file: String,
    /// What went wrong.
    pub reason: String,
}

/// One path in a figure.
#[derive(Debug, Clone, Copy)]
pub struct Track<'a> {
    /// Legend label.
    pub name: &'a str,
    /// The sampled path, local frame.
    pub path: &'a [Point],
}

/// The convergence of one algorithm: per iteration, the median best cost and the 25th and
/// 75th percentiles over runs (all three equal for a single run).
#[derive(Debug, Clone)]
pub struct Convergence<'a> {
    /// Legend label.
    pub name: &'a str,
    /// `(iteration, q25, median, q75)`.
    pub points: Vec<(f64, f64, f64, f64)>,
}

fn register() {
    REGISTER.call_once(|| {
        // The font is embedded, so this cannot fail for a valid build; a failure only leaves
        // text undrawn.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Palette of the tracks, chosen to read on the terrain shading.
pub const TRACK_COLORS: [RGBColor; 6] = [
    RGBColor(220, 20, 60),
    RGBColor(30, 90, 230),
    RGBColor(255, 140, 0),
    RGBColor(150, 40, 200),
    RGBColor(0, 150, 120),
    RGBColor(20, 20, 20),
];

type Draw<'f> = dyn Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<(), String> + 'f;
type DrawSvg<'f> = dyn Fn(&DrawingArea<SVGBackend, Shift>) -> Result<(), String> + 'f;

/// Draws `draw` twice, into `stem.png` and `stem.svg`.
fn both(stem: &Path, png: &Draw<'_>, svg: &DrawSvg<'_>) -> Result<Vec<PathBuf>, PlotError> {
    register();
    let png_path = stem.with_extension("png");
    let svg_path = stem.with_extension("svg");
    let err = |p: &Path, reason: String| PlotError {
        file: p.display().to_string(),
        reason,
    };
    {
        let area = BitMapBackend::new(&png_path, SIZE).into_drawing_area();
        png(&area).map_err(|e| err(&png_path, e))?;
        area.present().map_err(|e| err(&png_path, e.to_string()))?;
    }
    {
        let area = SVGBackend::new(&svg_path, SIZE).into_drawing_area();
        svg(&area).map_err(|e| err(&svg_path, e))?;
        area.present().map_err(|e| err(&svg_path, e.to_string()))?;
    }
    Ok(vec![png_path, svg_path])
}

macro_rules! figure {
    ($stem:expr, |$area:ident| $body:block) => {
        both(
            $stem,
            &|$area: &DrawingArea<BitMapBackend, Shift>| -> Result<(), String> { $body },
            &|$area: &DrawingArea<SVGBackend, Shift>| -> Result<(), String> { $body },
        )
    };
}

fn e<E: std::fmt::Display>(x: E) -> String {
    x.to_string()
}

/// Terrain colour: green lowland to brown to pale grey summits.
fn shade(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        (0.0, (70.0, 140.0, 70.0)),
        (0.4, (170.0, 170.0, 90.0)),
        (0.7, (150.0, 110.0, 70.0)),
        (1.0, (235.0, 235.0, 235.0)),
    ];
    let mut k = 0;
    while k + 2 < stops.len() && t > stops[k + 1].0 {
        k += 1;
    }
    let (t0, c0) = stops[k];
    let (t1, c1) = stops[k + 1];
    let u = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + u * (b - a)) as u8;
    RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
}

fn height_range(world: &World, space: &Space, n: usize) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for i in 0..=n {
        for j in 0..=n {
            let x = space.x[0] + (space.x[1] - space.x[0]) * i as f64 / n as f64;
            let y = space.y[0] + (space.y[1] - space.y[0]) * j as f64 / n as f64;
            let h = world.terrain.height(x, y);
            if h.is_finite() {
                lo = lo.min(h);
                hi = hi.max(h);
            }
        }
    }
    if !(lo.is_finite() && hi > lo) {
        (0.0, 1.0)
    } else {
        (lo, hi)
    }
}

/// A closed circle of `n` segments around `center` (metres), in kilometres.
fn circle_km(center: [f64; 2], radius: f64, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            (
                (center[0] + radius * a.cos()) / 1000.0,
                (center[1] + radius * a.sin()) / 1000.0,
            )
        })
        .collect()
}

/// Top view: shaded terrain with a height legend, radar ranges, keep-out cylinders,
/// obstacles of a radar scan, the tracks, start and goal, and numbered inspection points
/// (`points`, in visiting order), in kilometres.
#[allow(clippy::too_many_arguments)]
pub fn top_view(
    stem: &Path,
    title: &str,
    world: &World,
    space: &Space,
    start: Point,
    goal: Point,
    tracks: &[Track<'_>],
    points: &[(String, Point)],
) -> Result<Vec<PathBuf>, PlotError> {
    let n = 150;
    let (lo, hi) = height_range(world, space, n);
    let km = |v: f64| v / 1000.0;
    figure!(stem, |area| {
        area.fill(&WHITE).map_err(e)?;
        let (main, bar) = area.split_horizontally(SIZE.0 - 140);
        let mut chart = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 28))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(
                km(space.x[0])..km(space.x[1]),
                km(space.y[0])..km(space.y[1]),
            )
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("x east (km)")
            .y_desc("y north (km)")
            .label_style(("sans-serif", 18))
            .disable_mesh()
            .draw()
            .map_err(e)?;
        let (dx, dy) = (
            (space.x[1] - space.x[0]) / n as f64,
            (space.y[1] - space.y[0]) / n as f64,
        );
        chart
            .draw_series(
                (0..n)
                    .flat_map(|i| (0..n).map(move |j| (i, j)))
                    .map(|(i, j)| {
                        let x = space.x[0] + i as f64 * dx;
                        let y = space.y[0] + j as f64 * dy;
                        let h = world.terrain.height(x + dx / 2.0, y + dy / 2.0);
                        Rectangle::new(
                            [(km(x), km(y)), (km(x + dx), km(y + dy))],
                            shade((h - lo) / (hi - lo)).filled(),
                        )
                    }),
            )
            .map_err(e)?;
        for r in &world.radars {
            let ring = circle_km(r.center, r.range_m, 96);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    ring,
                    RGBColor(200, 0, 200).stroke_width(3),
                )))
                .map_err(e)?;
        }
        for c in &world.cylinders {
            let ring = circle_km(c.center, c.radius_m, 64);
            chart
                .draw_series(std::iter::once(Polygon::new(
                    ring,
                    RGBColor(180, 0, 0).mix(0.55).filled(),
                )))
                .map_err(e)?;
        }
        if let Some(g) = &world.obstacles {
            // Scanned obstacles: each cluster's footprint, outlined so that small ones show.
            for c in &g.report().clusters {
                let ring = circle_km(c.center, c.radius_m.max(60.0), 32);
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        ring,
                        RGBColor(90, 0, 0).mix(0.7).filled(),
                    )))
                    .map_err(e)?;
            }
        }
        for (k, t) in tracks.iter().enumerate() {
            let color = TRACK_COLORS[k % TRACK_COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    t.path.iter().map(|p| (km(p[0]), km(p[1]))),
                    color.stroke_width(4),
                ))
                .map_err(e)?
                .label(t.name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 25, y)], color.stroke_width(4))
                });
        }
        for (label, p) in points {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((km(p[0]), km(p[1])))
                        + Circle::new((0, 0), 9, RGBColor(255, 200, 0).filled())
                        + Circle::new((0, 0), 9, BLACK.stroke_width(2))
                        + Text::new(label.clone(), (12, 4), ("sans-serif", 20)),
                ))
                .map_err(e)?;
        }
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((km(start[0]), km(start[1])))
                    + TriangleMarker::new((0, 0), 12, GREEN.filled())
                    + Text::new(
                        if goal == start {
                            "start and goal"
                        } else {
                            "start"
                        },
                        (12, -12),
                        ("sans-serif", 20),
                    ),
            ))
            .map_err(e)?;
        // A start that is the goal (a coverage mission's, a round trip's) is one mark.
        if goal != start {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((km(goal[0]), km(goal[1])))
                        + Circle::new((0, 0), 10, BLACK.filled())
                        + Text::new("goal", (12, -12), ("sans-serif", 20)),
                ))
                .map_err(e)?;
        }
        if !tracks.is_empty() {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 18))
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(e)?;
        }
        // Height legend: a colour bar with its range.
        let mut legend = ChartBuilder::on(&bar)
            .margin_top(80)
            .margin_bottom(60)
            .margin_right(20)
            .y_label_area_size(70)
            .caption("terrain (m)", ("sans-serif", 16))
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(e)?;
        legend
            .configure_mesh()
            .disable_x_axis()
            .disable_mesh()
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(e)?;
        let steps = 100;
        legend
            .draw_series((0..steps).map(|k| {
                let a = lo + (hi - lo) * k as f64 / steps as f64;
                let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
                Rectangle::new(
                    [(0.0, a), (1.0, b)],
                    shade(k as f64 / steps as f64).filled(),
                )
            }))
            .map_err(e)?;
        Ok(())
    })
}

/// Best cost per iteration: a line per algorithm (the median over runs) with a band from
/// the 25th to the 75th percentile. Costs are drawn on a logarithmic axis.
pub fn convergence(
    stem: &Path,
    title: &str,
    series: &[Convergence<'_>],
) -> Result<Vec<PathBuf>, PlotError> {
    let max_it = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold(1.0, f64::max);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in series.iter().flat_map(|s| s.points.iter()) {
        lo = lo.min(p.1.max(1e-12));
        hi = hi.max(p.3);
    }
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        lo = 1e-3;
        hi = 1.0;
    }
    figure!(stem, |area| {
        area.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 28))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(
                1.0..max_it,
                (lo * 0.95..hi * 1.05)
                    .log_scale()
                    .with_key_points(log_ticks(lo * 0.95, hi * 1.05)),
            )
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("iteration")
            .y_desc("best cost (log scale)")
            .y_label_formatter(&|v| three_digits(*v))
            .label_style(("sans-serif", 18))
            .draw()
            .map_err(e)?;
        for (k, s) in series.iter().enumerate() {
            let color = TRACK_COLORS[k % TRACK_COLORS.len()];
            let mut band: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.3)).collect();
            band.extend(s.points.iter().rev().map(|p| (p.0, p.1.max(lo * 0.95))));
            chart
                .draw_series(std::iter::once(Polygon::new(band, color.mix(0.2).filled())))
                .map_err(e)?;
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().map(|p| (p.0, p.2)),
                    color.stroke_width(3),
                ))
                .map_err(e)?
                .label(s.name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 25, y)], color.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 18))
            .draw()
            .map_err(e)?;
        Ok(())
    })
}

/// Battery over a mission: one line per flight, the share of the usable battery left
/// against the mission's flight time (minutes, flights back to back, each from a full
/// battery), and the reserve as a dashed line.
pub fn battery(
    stem: &Path,
    title: &str,
    flights: &[Vec<(f64, f64)>],
    reserve_pct: f64,
) -> Result<Vec<PathBuf>, PlotError> {
    let t_max = flights
        .iter()
        .flat_map(|f| f.iter().map(|p| p.0))
        .fold(1.0, f64::max);
    let lo = flights
        .iter()
        .flat_map(|f| f.iter().map(|p| p.1))
        .fold(0.0, f64::min);
    figure!(stem, |area| {
        area.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 28))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..t_max * 1.02, lo..105.0)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("flight time (min)")
            .y_desc("battery left (% of usable)")
            .label_style(("sans-serif", 18))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, reserve_pct), (t_max * 1.02, reserve_pct)],
                10,
                6,
                RED.stroke_width(2),
            ))
            .map_err(e)?
            .label("reserve")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 25, y)], RED.stroke_width(2)));
        for (k, f) in flights.iter().enumerate() {
            let color = TRACK_COLORS[k % TRACK_COLORS.len()];
            chart
                .draw_series(LineSeries::new(f.iter().copied(), color.stroke_width(3)))
                .map_err(e)?
                .label(format!("flight {}", k + 1))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 25, y)], color.stroke_width(3))
                });
            chart
                .draw_series(f.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(e)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 18))
            .draw()
            .map_err(e)?;
        Ok(())
    })
}

/// Altitude along the distance flown: the path, the terrain under it, the minimum clearance
/// line and the ceiling; samples closer to the terrain than the minimum are marked red.
pub fn profile(
    stem: &Path,
    title: &str,
    world: &World,
    path: &[Point],
    min_agl: f64,
    ceiling: f64,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut along = Vec::with_capacity(path.len());
    let mut d = 0.0;
    for (i, p) in path.iter().enumerate() {
        if i > 0 {
            let q = path[i - 1];
            d += ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        }
        along.push((d / 1000.0, p[2], world.terrain.height(p[0], p[1])));
    }
    let top = along.iter().map(|a| a.1.max(a.2)).fold(ceiling, f64::max) * 1.05;
    let bottom = along
        .iter()
        .map(|a| a.2)
        .fold(f64::INFINITY, f64::min)
        .min(0.0);
    let length = d.max(1.0) / 1000.0;
    figure!(stem, |area| {
        area.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 28))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..length, bottom..top)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("distance flown (km)")
            .y_desc("altitude (m)")
            .label_style(("sans-serif", 18))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(AreaSeries::new(
                along.iter().map(|a| (a.0, a.2)),
                bottom,
                RGBColor(150, 110, 70).mix(0.6),
            ))
            .map_err(e)?
            .label("terrain")
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x, y - 6), (x + 25, y + 6)],
                    RGBColor(150, 110, 70).filled(),
                )
            });
        chart
            .draw_series(LineSeries::new(
                along.iter().map(|a| (a.0, a.2 + min_agl)),
                RGBColor(200, 120, 0).stroke_width(2),
            ))
            .map_err(e)?
            .label(format!("minimum clearance ({min_agl:.0} m)"))
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 25, y)],
                    RGBColor(200, 120, 0).stroke_width(2),
                )
            });
        chart
            .draw_series(LineSeries::new(
                [(0.0, ceiling), (length, ceiling)],
                BLACK.stroke_width(2),
            ))
            .map_err(e)?
            .label(format!("ceiling ({ceiling:.0} m)"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 25, y)], BLACK.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(
                along.iter().map(|a| (a.0, a.1)),
                TRACK_COLORS[1].stroke_width(3),
            ))
            .map_err(e)?
            .label("path")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 25, y)], TRACK_COLORS[1].stroke_width(3))
            });
        chart
            .draw_series(
                along
                    .iter()
                    .filter(|a| a.1 - a.2 < min_agl)
                    .map(|a| Circle::new((a.0, a.1), 5, RED.filled())),
            )
            .map_err(e)?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 18))
            .draw()
            .map_err(e)?;
        Ok(())
    })
}

/// The environment in 3D: the terrain surface, keep-out cylinders, radar domes, start and
/// goal, and the tracks (none: the paper's Fig. 1; some: Fig. 3 and 5).
#[allow(clippy::too_many_arguments)]
pub fn view_3d(
    stem: &Path,
    title: &str,
    world: &World,
    space: &Space,
    start: Point,
    goal: Point,
    tracks: &[Track<'_>],
) -> Result<Vec<PathBuf>, PlotError> {
    let n = 45;
    let (lo, hi) = height_range(world, space, n);
    let km = |v: f64| v / 1000.0;
    let ztop = space.z[1].max(hi);
    figure!(stem, |area| {
        area.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 28))
            .margin(20)
            .build_cartesian_3d(
                km(space.x[0])..km(space.x[1]),
                space.z[0].min(lo)..ztop,
                km(space.y[0])..km(space.y[1]),
            )
            .map_err(e)?;
        chart.with_projection(|mut p| {
            p.pitch = 0.55;
            p.yaw = 0.7;
            p.scale = 0.85;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(e)?;
        let xs: Vec<f64> = (0..=n)
            .map(|i| km(space.x[0] + (space.x[1] - space.x[0]) * i as f64 / n as f64))
            .collect();
        let ys: Vec<f64> = (0..=n)
            .map(|j| km(space.y[0] + (space.y[1] - space.y[0]) * j as f64 / n as f64))
            .collect();
        chart
            .draw_series(
                SurfaceSeries::xoz(xs.iter().copied(), ys.iter().copied(), |x, y| {
                    world.terrain.height(x * 1000.0, y * 1000.0)
                })
                .style_func(&|&h| shade((h - lo) / (hi - lo)).mix(0.85).filled()),
            )
            .map_err(e)?;
        for c in &world.cylinders {
            let top = c.top_m.unwrap_or(ztop);
            for z in [world.terrain.height(c.center[0], c.center[1]), top] {
                let ring: Vec<(f64, f64, f64)> = (0..=32)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / 32.0;
                        (
                            km(c.center[0] + c.radius_m * a.cos()),
                            z,
                            km(c.center[1] + c.radius_m * a.sin()),
                        )
                    })
                    .collect();
                chart
                    .draw_series(LineSeries::new(ring, RGBColor(180, 0, 0).stroke_width(2)))
                    .map_err(e)?;
            }
            for k in 0..8 {
                let a = std::f64::consts::TAU * k as f64 / 8.0;
                let (x, y) = (
                    km(c.center[0] + c.radius_m * a.cos()),
                    km(c.center[1] + c.radius_m * a.sin()),
                );
                chart
                    .draw_series(LineSeries::new(
                        [
                            (x, world.terrain.height(x * 1000.0, y * 1000.0), y),
                            (x, top, y),
                        ],
                        RGBColor(180, 0, 0).stroke_width(1),
                    ))
                    .map_err(e)?;
            }
        }
        for r in &world.radars {
            for k in 0..6 {
                let a = std::f64::consts::PI * k as f64 / 6.0;
                let arc: Vec<(f64, f64, f64)> = (-20..=20)
                    .map(|s| {
                        let t = r.range_m * s as f64 / 20.0;
                        let (x, y) = (r.center[0] + t * a.cos(), r.center[1] + t * a.sin());
                        (km(x), r.dome_altitude(x, y).unwrap_or(0.0), km(y))
                    })
                    .collect();
                chart
                    .draw_series(LineSeries::new(arc, RGBColor(200, 0, 200).stroke_width(1)))
                    .map_err(e)?;
            }
        }
        for (k, t) in tracks.iter().enumerate() {
            let color = TRACK_COLORS[k % TRACK_COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    t.path.iter().map(|p| (km(p[0]), p[2], km(p[1]))),
                    color.stroke_width(4),
                ))
                .map_err(e)?
                .label(t.name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 25, y)], color.stroke_width(4))
                });
        }
        chart
            .draw_series([
                Circle::new((km(start[0]), start[2], km(start[1])), 8, GREEN.filled()),
                Circle::new((km(goal[0]), goal[2], km(goal[1])), 8, BLACK.filled()),
            ])
            .map_err(e)?;
        if !tracks.is_empty() {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 18))
                .draw()
                .map_err(e)?;
        }
        Ok(())
    })
}

/// Quartiles by linear interpolation of sorted values.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (i, t) = (pos.floor() as usize, pos - pos.floor());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + t * (sorted[j] - sorted[i])
}

/// Box plots of one quantity per algorithm: the box from the 25th to the 75th percentile,
/// the median, whiskers to the farthest values within 1.5 interquartile ranges, and the
/// values beyond as points.
pub fn boxplots(
    stem: &Path,
    title: &str,
    y_desc: &str,
    data: &[(&str, Vec<f64>)],
) -> Result<Vec<PathBuf>, PlotError> {
    let values: Vec<f64> = data
        .iter()
        .flat_map(|d| d.1.iter().copied())
        .filter(|v| v.is_finite())
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() && hi > lo {
        let pad = (hi - lo) * 0.08;
        (lo - pad, hi + pad)
    } else if lo.is_finite() {
        (lo - 1.0, lo + 1.0)
    } else {
        (0.0, 1.0)
    };
    let n = data.len().max(1) as f64;
    figure!(stem, |area| {
        area.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 28))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(0.0..n, lo..hi)
            .map_err(e)?;
        chart
            .configure_mesh()
            .y_desc(y_desc)
            .x_labels(data.len() * 2 + 1)
            .x_label_formatter(&|x| {
                let k = x.floor() as usize;
                if (x - k as f64 - 0.5).abs() < 1e-6 {
                    data.get(k).map_or(String::new(), |d| d.0.to_string())
                } else {
                    String::new()
                }
            })
            .disable_x_mesh()
            .label_style(("sans-serif", 18))
            .draw()
            .map_err(e)?;
        for (k, (_, v)) in data.iter().enumerate() {
            let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
            if s.is_empty() {
                continue;
            }
            s.sort_by(f64::total_cmp);
            let (q1, q2, q3) = (quantile(&s, 0.25), quantile(&s, 0.5), quantile(&s, 0.75));
            let iqr = q3 - q1;
            let low = s
                .iter()
                .copied()
                .find(|&x| x >= q1 - 1.5 * iqr)
                .unwrap_or(q1);
            let high = s
                .iter()
                .rev()
                .copied()
                .find(|&x| x <= q3 + 1.5 * iqr)
                .unwrap_or(q3);
            let c = TRACK_COLORS[k % TRACK_COLORS.len()];
            let x = k as f64 + 0.5;
            let w = 0.18;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - w, q1), (x + w, q3)],
                    c.mix(0.25).filled(),
                )))
                .map_err(e)?;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - w, q1), (x + w, q3)],
                    c.stroke_width(3),
                )))
                .map_err(e)?;
            for seg in [
                vec![(x - w, q2), (x + w, q2)],
                vec![(x, q3), (x, high)],
                vec![(x, q1), (x, low)],
                vec![(x - w / 2.0, high), (x + w / 2.0, high)],
                vec![(x - w / 2.0, low), (x + w / 2.0, low)],
            ] {
                chart
                    .draw_series(std::iter::once(PathElement::new(seg, c.stroke_width(3))))
                    .map_err(e)?;
            }
            chart
                .draw_series(
                    s.iter()
                        .filter(|&&y| y < low || y > high)
                        .map(|&y| Circle::new((x, y), 5, c.filled())),
                )
                .map_err(e)?;
        }
        Ok(())
    })
}

/// Tick values for a log axis over `lo..hi`: the 1, 2 and 5 of each decade inside it, or,
/// where fewer than three fall inside (a narrow range, which plotters' log axis would leave
/// without labels), five values spaced evenly on the log scale.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut out = Vec::new();
    if lo > 0.0 && hi > lo {
        let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        for d in d0..=d1 {
            for m in [1.0, 2.0, 5.0] {
                let v = m * 10f64.powi(d);
                if (lo..=hi).contains(&v) {
                    out.push(v);
                }
            }
        }
        if out.len() < 3 {
            let (a, b) = (lo.ln(), hi.ln());
            out = (0..5)
                .map(|k| (a + (b - a) * (k as f64 + 0.5) / 5.0).exp())
                .collect();
        }
    }
    out
}

/// `v` to three significant digits, for an axis label.
fn three_digits(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    if v.abs() >= 1e6 || v.abs() < 1e-3 {
        format!("{v:.2e}")
    } else {
        format!("{v:.digits$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_narrow_log_axis_still_gets_labelled_ticks() {
        // paper's costs, 1.35 to 2.2: no 1, 2 or 5 of a decade but 2 inside: five ticks.
        let t = log_ticks(1.35, 2.2);
        assert_eq!(t.len(), 5, "{t:?}");
        assert!(t.iter().all(|v| (1.35..=2.2).contains(v)), "{t:?}");
        // Several decades: the 1, 2 and 5 of each.
        assert_eq!(
            log_ticks(0.9, 110.0),
            vec![1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]
        );
        assert_eq!(three_digits(1.3473846), "1.35");
        assert_eq!(three_digits(4670.72), "4671");
        assert_eq!(three_digits(1e15), "1.00e15");
    }
}
