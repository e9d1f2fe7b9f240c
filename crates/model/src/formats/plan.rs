//! The plan (`.mpsplan`), written by `mps plan`, read by `mps assemble`: the primitive
//! sequence along one route, with where on the route each one starts.

use crate::artifact::{self, ArtifactError, ArtifactKind, Header};
use crate::fingerprint::Fingerprint;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The plan format version this build reads and writes.
pub const VERSION: u32 = 1;

/// A plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    /// The artifact fingerprint of the graph it was planned on.
    pub graph_fingerprint: [u8; 32],
    /// The route, in canonical text form ([`crate::route::Route::spec`]).
    pub route: String,
    /// The route's length, metres.
    pub route_length_m: f64,
    /// The search used: `astar` or `paper`.
    pub search: String,
    /// The plan parameters, as (name, value) text.
    pub params: Vec<(String, String)>,
    /// The primitives in order.
    pub steps: Vec<PlanStep>,
    /// Frames the assembled motion will have.
    pub frames: u32,
    /// Route position where the last frame lands, metres.
    pub end_s_m: f64,
    /// Total cost: transition part plus fitness part.
    pub cost: f64,
    /// Σ −lg P(MP_j | MP_i).
    pub cost_transition: f64,
    /// Σ −lg P(MP_j | R, s).
    pub cost_fitness: f64,
    /// Search states expanded.
    pub expanded: u64,
}

/// One primitive of the plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlanStep {
    /// Graph vertex.
    pub vertex: u32,
    /// Route position of its first frame, metres.
    pub s_m: f64,
    /// −lg P(MP_j | MP_i) of the transition into it (0 for the first).
    pub cost_transition: f64,
    /// −lg P(MP_j | R, s).
    pub cost_fitness: f64,
}

impl PlanFile {
    /// Reads and checks a plan file.
    pub fn load(path: &Path) -> Result<(Header, PlanFile), ArtifactError> {
        let (h, p): (Header, PlanFile) = artifact::load(path, ArtifactKind::Plan, VERSION)?;
        p.validate().map_err(|reason| ArtifactError::Invalid {
            path: path.to_path_buf(),
            kind: ArtifactKind::Plan,
            reason,
        })?;
        Ok((h, p))
    }

    /// Writes the plan atomically.
    pub fn save(&self, path: &Path, fingerprint: &Fingerprint) -> std::io::Result<()> {
        artifact::save(path, ArtifactKind::Plan, VERSION, fingerprint, self)
    }

    /// Checks what can be checked without the graph.
    pub fn validate(&self) -> Result<(), String> {
        if self.steps.is_empty() {
            return Err("the plan has no primitives".into());
        }
        let finite = [self.route_length_m, self.end_s_m, self.cost, self.cost_transition, self.cost_fitness];
        if finite.iter().any(|x| !x.is_finite()) || self.steps.iter().any(|s| !s.s_m.is_finite()) {
            return Err("a non-finite number".into());
        }
        Ok(())
    }
}
