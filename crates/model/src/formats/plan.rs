//! The plan (`.mpsplan`), written by `mps plan`, read by `mps assemble`: the primitive
//! sequence along one route, with where on the route each one starts.
//!
//! Readable without the graph: each step carries its clip and frame range (copied from
//! the graph's vertex) and the plan carries the names of all the graph's clips, so
//! `mps inspect` can say which clips a plan uses and where it stays on one clip in order
//! ([`PlanFile::natural_transitions`], [`PlanFile::clip_switches`],
//! [`PlanFile::clips_used`]: the one definition of these facts).

use crate::artifact::{self, ArtifactError, ArtifactKind, Header};
use crate::fingerprint::Fingerprint;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The plan format version this build reads and writes.
///
/// v2: [`PlanStep`] gained `clip`, `start`, `end` and [`PlanFile`] gained `clips`.
pub const VERSION: u32 = 2;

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
    /// The names of the graph's clips, all of them, in the graph's order: indexed by
    /// [`PlanStep::clip`] as the graph's clips are by its vertices' `clip`.
    pub clips: Vec<String>,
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
    /// The vertex's clip: index into [`PlanFile::clips`] (and the graph's clips).
    pub clip: u32,
    /// The vertex's first frame in its clip.
    pub start: u32,
    /// One past the vertex's last frame.
    pub end: u32,
    /// Route position of its first frame, metres.
    pub s_m: f64,
    /// −lg P(MP_j | MP_i) of the transition into it (0 for the first).
    pub cost_transition: f64,
    /// −lg P(MP_j | R, s).
    pub cost_fitness: f64,
}

impl PlanFile {
    /// The motion's mean forward speed along the route, m/s: the route length its frames
    /// cover over their duration, from the graph's frame rate recorded in `params`
    /// (`None` for plans that do not record it, or of one frame).
    pub fn mean_speed_m_per_s(&self) -> Option<f64> {
        let fps: f64 = self.params.iter().find(|(k, _)| k == "fps")?.1.parse().ok()?;
        let duration_s = self.frames.checked_sub(1)? as f64 / fps;
        (duration_s > 0.0 && fps > 0.0).then(|| self.end_s_m / duration_s)
    }

    /// Reads and checks a plan file.
    pub fn load(path: &Path) -> Result<(Header, PlanFile), ArtifactError> {
        let (h, p): (Header, PlanFile) = artifact::load(path, ArtifactKind::Plan, VERSION)?;
        p.validate().map_err(ArtifactError::invalid(path, ArtifactKind::Plan))?;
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
        for (i, s) in self.steps.iter().enumerate() {
            if s.clip as usize >= self.clips.len() {
                return Err(format!("step {i} refers to clip {} of {}", s.clip, self.clips.len()));
            }
            if s.start >= s.end {
                return Err(format!("step {i} has an empty frame range {}..{}", s.start, s.end));
            }
        }
        Ok(())
    }

    /// Whether step `i` continues step `i - 1` in order: the same clip, starting at the
    /// frame where the previous one ends (the graph's natural successor). False for the
    /// first step (and past the end).
    pub fn is_natural(&self, i: usize) -> bool {
        match (i.checked_sub(1).and_then(|p| self.steps.get(p)), self.steps.get(i)) {
            (Some(a), Some(b)) => a.clip == b.clip && b.start == a.end,
            _ => false,
        }
    }

    /// Transitions between steps: one fewer than the steps.
    pub fn transitions(&self) -> usize {
        self.steps.len().saturating_sub(1)
    }

    /// Transitions that are natural ([`PlanFile::is_natural`]).
    pub fn natural_transitions(&self) -> usize {
        (1..self.steps.len()).filter(|&i| self.is_natural(i)).count()
    }

    /// Natural transitions as a fraction of all transitions, in [0, 1]; `None` for a
    /// plan of one step.
    pub fn natural_share(&self) -> Option<f64> {
        let t = self.transitions();
        (t > 0).then(|| self.natural_transitions() as f64 / t as f64)
    }

    /// Transitions into a step of another clip than the previous step's.
    pub fn clip_switches(&self) -> usize {
        self.steps.windows(2).filter(|w| w[0].clip != w[1].clip).count()
    }

    /// Distinct clips the steps use.
    pub fn clips_used(&self) -> usize {
        let mut c: Vec<u32> = self.steps.iter().map(|s| s.clip).collect();
        c.sort_unstable();
        c.dedup();
        c.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(clip: u32, start: u32, end: u32) -> PlanStep {
        PlanStep { vertex: 0, clip, start, end, s_m: 0.0, cost_transition: 0.0, cost_fitness: 0.0 }
    }

    fn plan(steps: Vec<PlanStep>) -> PlanFile {
        PlanFile {
            graph_fingerprint: [0; 32],
            route: "line:length=1".into(),
            route_length_m: 1.0,
            search: "astar".into(),
            params: vec![],
            clips: vec!["a".into(), "b".into(), "c".into()],
            steps,
            frames: 10,
            end_s_m: 1.0,
            cost: 0.0,
            cost_transition: 0.0,
            cost_fitness: 0.0,
            expanded: 1,
        }
    }

    #[test]
    fn natural_transitions_switches_and_clips_used() {
        // a 0..5 → a 5..9 (natural) → a 2..5 (same clip, jump back) → b 5..8 (switch)
        // → a 8..12 (switch: same frames as b's end, but another clip) → a 12..15 (natural).
        let p = plan(vec![step(0, 0, 5), step(0, 5, 9), step(0, 2, 5), step(1, 5, 8), step(0, 8, 12), step(0, 12, 15)]);
        let natural: Vec<bool> = (0..6).map(|i| p.is_natural(i)).collect();
        assert_eq!(natural, [false, true, false, false, false, true]);
        assert_eq!((p.transitions(), p.natural_transitions(), p.clip_switches(), p.clips_used()), (5, 2, 2, 2));
        assert_eq!(p.natural_share(), Some(0.4));
        assert!(p.validate().is_ok());
        let one = plan(vec![step(2, 0, 5)]);
        assert_eq!((one.transitions(), one.natural_share(), one.clip_switches(), one.clips_used()), (0, None, 0, 1));
    }

    #[test]
    fn validate_checks_clip_indices_and_frame_ranges() {
        assert!(plan(vec![step(3, 0, 5)]).validate().unwrap_err().contains("clip 3 of 3"));
        assert!(plan(vec![step(0, 0, 5), step(0, 5, 5)]).validate().unwrap_err().contains("step 1 has an empty"));
    }
}
