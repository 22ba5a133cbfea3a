//! A scenario document together with the data its files hold.

use std::ops::{Deref, DerefMut};
use std::sync::Arc;

use super::Scenario;
use crate::error::InvalidScenario;
use crate::scenario::ScenarioSource;
use crate::world::{AnalyticTerrain, DemGrid, Detection, Terrain, VoxelGrid};

/// What a scenario's files hold, read by the loader (`agripath-scenario`): kept beside the
/// document, never in it, so the document is exactly what its file says.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Data {
    /// The elevation model `terrain.dem` names, placed in the local frame.
    pub dem: Option<Arc<DemGrid>>,
    /// Every scan's detections (`obstacles.scans`), in the local frame.
    pub detections: Option<Arc<Vec<Detection>>>,
    /// The occupancy grid built from the detections under `[obstacles]`' settings.
    pub obstacles: Option<Arc<VoxelGrid>>,
    /// Outlines read from `fields[i].file`, by field (none where a field has no file).
    pub field_outlines: Vec<Option<crate::world::field::Outline>>,
}

impl Data {
    /// The ground `s` describes with this data: its mountains plus the elevation model.
    pub fn terrain_model(&self, s: &Scenario) -> Terrain {
        Terrain::new(
            AnalyticTerrain::new(s.terrain.base_m, s.terrain.mountains.clone()),
            self.dem.clone(),
        )
    }
}

/// A scenario ready to plan: the document, the data its files hold, and where it came from.
/// It reads as its document (`loaded.planner.particles`): it dereferences to [`Scenario`].
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    /// The document.
    pub scenario: Scenario,
    /// The data its files hold.
    pub data: Data,
    /// Where it came from, when a loader said.
    pub source: Option<ScenarioSource>,
}

impl From<Scenario> for Loaded {
    /// A scenario that names no file (no DEM, no scans), from nowhere in particular.
    fn from(scenario: Scenario) -> Self {
        Self {
            scenario,
            data: Data::default(),
            source: None,
        }
    }
}

impl Deref for Loaded {
    type Target = Scenario;
    fn deref(&self) -> &Scenario {
        &self.scenario
    }
}

impl DerefMut for Loaded {
    fn deref_mut(&mut self) -> &mut Scenario {
        &mut self.scenario
    }
}

impl Loaded {
    /// Checks every value of the document against itself and its data. On failure returns
    /// all problems found, each naming its key path (`uav.max_pitch_deg`,
    /// `terrain.mountains[2].spread_m`).
    pub fn validate(&self) -> Result<(), InvalidScenario> {
        super::validate::validate(&self.scenario, &self.data)
    }

    /// The ground the scenario describes (mountains plus DEM).
    pub fn terrain_model(&self) -> Terrain {
        self.data.terrain_model(&self.scenario)
    }

    /// The inspection points' absolute positions, in file order.
    pub fn inspection_positions(&self) -> Vec<[f64; 3]> {
        let terrain = self.terrain_model();
        self.scenario
            .inspection_points
            .iter()
            .map(|p| p.resolve(&terrain))
            .collect()
    }
}
