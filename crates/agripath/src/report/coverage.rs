//! A coverage mission's report per field.

use serde::Serialize;

/// What the coverage of every field achieved.
#[derive(Debug, Clone, Serialize)]
pub struct CoverageReport {
    /// One entry per field, in the scenario's order.
    pub fields: Vec<FieldCoverage>,
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

/// One field's coverage.
#[derive(Debug, Clone, Serialize)]
pub struct FieldCoverage {
    /// The field's name.
    pub name: String,
    /// Sprayable area: the outline less holes and cut-outs, m².
    pub area_m2: f64,
    /// Share of the sprayable area under a sprayed strip.
    pub covered_fraction: f64,
    /// Share of the sprayed footprints' area (within the field) that another sprayed
    /// stretch sprays again.
    pub overlap_fraction: f64,
    /// Share of the sprayable area that two or more sprayed stretches reach.
    pub sprayed_twice_fraction: f64,
    /// Area sprayed outside the sprayable area (beyond the outline, over holes and
    /// cut-outs), m².
    pub sprayed_outside_m2: f64,
    /// The overlap asked for.
    pub requested_overlap: f64,
    /// Sweep direction, degrees clockwise from north.
    pub heading_deg: f64,
    /// Swaths flown.
    pub swaths: usize,
    /// Headland rings flown (round the outline, holes and keep-outs, every pass); absent
    /// without a headland.
    #[serde(skip_serializing_if = "is_zero")]
    pub headland_rings: usize,
    /// Connections from one sprayed pass (swath or headland ring) to the next.
    pub turns: usize,
    /// Cells of the decomposition.
    pub cells: usize,
    /// Each cell's sweep direction, degrees clockwise from north, where the cells are
    /// swept each its own way (`heading_deg` the direction the best single-direction
    /// pattern had); absent when every cell is swept along `heading_deg`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cell_headings_deg: Vec<f64>,
    /// Length flown with the sprayer on (along the terrain), metres.
    pub spray_length_m: f64,
    /// Cargo sprayed, kg.
    pub sprayed_kg: f64,
    /// Liquid the field needs: its sprayable area at `rate_l_per_ha`, litres.
    pub needed_l: f64,
    /// Liquid sprayed: the sprayed length over the swath at the rate, litres (more than
    /// `needed_l` by what is sprayed twice: the overlap asked and the headland's junctions).
    pub sprayed_l: f64,
    /// Ground speed while spraying, m/s: what the exports command along the swaths
    /// (DO_CHANGE_SPEED).
    pub speed_mps: f64,
    /// The sprayer's flow that lays `rate_l_per_ha` over the swath at `speed_mps`, litres
    /// per minute (`rate x swath x speed`); 0 for a survey.
    pub flow_l_per_min: f64,
    /// Height above the terrain while covering, and its tolerance, metres.
    pub agl_m: f64,
    /// See `agl_m`.
    pub tolerance_m: f64,
    /// Index ranges `[first, last]` of the mission's `path` where the sprayer is on.
    pub spray_segments: Vec<[usize; 2]>,
    /// The flights (0-based) that cover it.
    pub flights: Vec<usize>,
    /// What a person should know of how it was planned (a headland that does not fit);
    /// absent when nothing.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}
