//! The environment model (paper section 3.2): terrain, radar domes, keep-out cylinders and
//! obstacles from a radar pre-inspection scan.
//!
//! The world knows nothing about optimizers or paths beyond point and segment queries.

mod dem;
pub mod energy;
pub mod field;
mod index;
mod terrain;
mod threat;
mod voxels;

pub use dem::DemGrid;
pub use index::CylinderIndex;
pub use terrain::{AnalyticTerrain, HeightField, Mountain, Terrain};
pub use threat::{Cylinder, Radar};
pub use voxels::{
    Cluster, Detection, GridSettings, ScanReport, TooManyVoxels, VoxelGrid, MAX_BLOCKED_VOXELS,
};

/// Everything the UAV must stay clear of or is exposed to.
#[derive(Debug, Clone)]
pub struct World {
    /// The exact terrain (eq. 8, plus a DEM if any).
    pub terrain: Terrain,
    /// A precomputed grid of `terrain` with a proven error bound, for the hot path.
    pub field: HeightField,
    /// Radar detection domes (eq. 9).
    pub radars: Vec<Radar>,
    /// Keep-out cylinders.
    pub cylinders: Vec<Cylinder>,
    /// The cylinders by grid cell, for many-cylinder worlds.
    pub cylinder_index: CylinderIndex,
    /// Obstacles from a radar pre-inspection scan, if any.
    pub obstacles: Option<std::sync::Arc<VoxelGrid>>,
}

impl World {
    /// Builds the world and its height field covering `x` by `y` at spacing `grid_m` (a
    /// DEM's own spacing if there is one), with segment bounds for segments up to
    /// `segment_m` long.
    pub fn new(
        terrain: Terrain,
        radars: Vec<Radar>,
        cylinders: Vec<Cylinder>,
        x: [f64; 2],
        y: [f64; 2],
        grid_m: f64,
        segment_m: f64,
    ) -> Self {
        let field = HeightField::from_terrain(&terrain, x, y, grid_m, segment_m);
        // Cells a few sample spacings wide: a segment touches one or two of them.
        let cylinder_index = CylinderIndex::new(&cylinders, x, y, (4.0 * segment_m).max(100.0));
        Self {
            terrain,
            field,
            radars,
            cylinders,
            cylinder_index,
            obstacles: None,
        }
    }

    /// The same world with obstacles from a scan.
    pub fn with_obstacles(mut self, grid: Option<std::sync::Arc<VoxelGrid>>) -> Self {
        self.obstacles = grid.filter(|g| !g.is_empty());
        self
    }

    /// Radar exposure density at a point: the depth below the highest dome covering it,
    /// divided by that dome's peak height, summed over radars. 0 outside every dome.
    #[inline]
    pub fn radar_exposure(&self, p: [f64; 3]) -> f64 {
        let mut e = 0.0;
        for r in &self.radars {
            e += r.exposure(p);
        }
        e
    }
}
