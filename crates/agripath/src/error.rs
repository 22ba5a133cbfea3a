//! Error types of the planning core.

use std::fmt;

/// One invalid scenario value: the key path (`uav.max_pitch_deg`,
/// `terrain.mountains[2].spread_m`) and why it was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Invalid {
    /// Dotted key path with `[i]` for array elements.
    pub key: String,
    /// What is wrong, for a person.
    pub reason: String,
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` {}", self.key, self.reason)
    }
}

/// A scenario that failed validation, with every problem found.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid scenario: {}", .errors.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
pub struct InvalidScenario {
    /// The problems, in the order the checks ran.
    pub errors: Vec<Invalid>,
}
