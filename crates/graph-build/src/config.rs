//! Every knob of graph-build, with its default and the rule it must satisfy.
//!
//! The defaults were chosen on the 35 Bandai Namco walks and runs (30 fps) and checked on
//! the CMU clips; how, with the measured distributions, is in the crate docs (section
//! "Defaults, and how they were chosen").

use crate::cost::{CostModel, JunctionCosts};
use crate::GraphError;

/// How the per-joint weights ω_j of the pose term are chosen (paper §3.2, "a weight
/// indicating the significance of joint j").
#[derive(Debug, Clone, PartialEq)]
pub enum JointWeights {
    /// Every compared joint (the hips' tilt and each joint below the hips) weighs the same.
    Uniform,
    /// A joint weighs the total bone length of the subtree it moves (the bones below it,
    /// end sites included): a thigh weighs its whole leg, a finger almost nothing, the
    /// hips' tilt the whole body.
    Length,
    /// Named joints with their weights; joints not named weigh 0. The hips' name stands
    /// for the hips' tilt (its world rotation with the heading removed).
    List(Vec<(String, f64)>),
}

impl JointWeights {
    /// Parses `uniform`, `length` or `NAME=W,NAME=W,...`.
    pub fn parse(s: &str) -> Result<JointWeights, String> {
        match s.trim() {
            "uniform" => return Ok(JointWeights::Uniform),
            "length" => return Ok(JointWeights::Length),
            _ => {}
        }
        let mut list = Vec::new();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let Some((name, w)) = part.split_once('=') else {
                return Err(format!("expected `uniform`, `length` or NAME=WEIGHT,...; got {part:?}"));
            };
            let w: f64 = w.trim().parse().map_err(|_| format!("joint weight {w:?} of {name:?} is not a number"))?;
            if !(w.is_finite() && w >= 0.0) {
                return Err(format!("joint weight of {name:?} must be a non-negative number, got {w}"));
            }
            list.push((name.trim().to_string(), w));
        }
        if list.is_empty() {
            return Err("expected `uniform`, `length` or NAME=WEIGHT,...; got nothing".into());
        }
        Ok(JointWeights::List(list))
    }

    /// The text form, as [`JointWeights::parse`] reads it.
    pub fn text(&self) -> String {
        match self {
            JointWeights::Uniform => "uniform".into(),
            JointWeights::Length => "length".into(),
            JointWeights::List(l) => l.iter().map(|(n, w)| format!("{n}={w}")).collect::<Vec<_>>().join(","),
        }
    }
}

/// How the successors of each vertex are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Search {
    /// A nearest-neighbour search over window descriptors proposes `per_k × top_k`
    /// candidates per vertex; the exact similarity ranks them.
    Nearest {
        /// Candidates per kept successor.
        per_k: usize,
    },
    /// The exact similarity against every vertex (quadratic: for small libraries and for
    /// checking the nearest-neighbour search).
    Exact,
}

/// What to do with vertices that lead into dead ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prune {
    /// Join every vertex outside the largest strongly connected component to it by its
    /// best edge out and its best edge in ([`crate::search::Rows::connect`]), then keep the
    /// largest strongly connected component.
    Connect,
    /// Keep only the largest strongly connected component.
    Scc,
    /// Keep every vertex.
    None,
}

/// The graph-build parameters. Every one of them enters the graph's fingerprint.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Window length L in frames (paper §3.2); `None`: ⅓ s at the library's frame rate
    /// (10 frames at 30 fps).
    pub window: Option<usize>,
    /// α: weight of the root position against its orientation in sim_t, in [0, 1].
    pub alpha: f64,
    /// β: weight of sim_t against sim_p, in [0, 1].
    pub beta: f64,
    /// The per-joint weights ω_j of sim_p.
    pub joint_weights: JointWeights,
    /// σ_t: sim_t = exp(−d_t / σ_t²); d_t mixes metres² and radians², so σ_t is in
    /// "metres or radians".
    pub sigma_t: f64,
    /// σ_p, radians: sim_p = exp(−d_p / σ_p²), d_p the ω-weighted mean squared joint angle.
    pub sigma_p: f64,
    /// Successors kept per vertex, besides the natural one.
    pub top_k: usize,
    /// How candidates are found.
    pub search: Search,
    /// Dead-end pruning.
    pub prune: Prune,
    /// How edges are priced for the planner.
    pub costs: CostModel,
    /// The connectivity to a primitive that starts its clip (no precedent), before
    /// normalisation. The paper uses 0.5; see [`DEFAULT_NO_PRECEDENT`] for ours.
    pub no_precedent: f64,
    /// Shortest loop within one clip, seconds: a transition from i back to a j of the
    /// same clip is kept only if it replays at least this much (i's end − j's start), so
    /// the planner cannot repeat a quarter step or a half cycle (a moonwalk or the wrong
    /// foot forward). Looping a whole clip is always allowed. 0 keeps every loop,
    /// self-loops included.
    pub min_loop_s: f64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            window: None,
            alpha: 0.5,
            beta: 0.5,
            joint_weights: JointWeights::Length,
            sigma_t: DEFAULT_SIGMA_T,
            sigma_p: DEFAULT_SIGMA_P,
            top_k: 20,
            search: Search::Nearest { per_k: 4 },
            prune: Prune::Connect,
            costs: CostModel::Junction(JunctionCosts::default()),
            no_precedent: DEFAULT_NO_PRECEDENT,
            min_loop_s: DEFAULT_MIN_LOOP_S,
        }
    }
}

/// Default shortest loop within a clip, seconds: about one walking gait cycle (two steps),
/// the shortest replay that puts the same foot forward again.
pub const DEFAULT_MIN_LOOP_S: f64 = 1.0;

/// Default σ_t (see the crate docs for the measurements behind it).
pub const DEFAULT_SIGMA_T: f64 = 0.1;
/// Default σ_p, radians (see the crate docs).
pub const DEFAULT_SIGMA_P: f64 = 0.25;

/// The default connectivity to a clip's first primitive (which has no precedent to
/// compare with). The paper's 0.5 is a middling similarity on our scale (kept edges span
/// 0.6–0.95), so every row offered the clip starts as nearly-good transitions and the
/// planner exploited them: on all Bandai walks a circle r = 3 was walked as 27 repeats of
/// one clip's first primitive. With 0.05 clip starts stay reachable where nothing measured
/// fits, and the same route uses 15 natural transitions and no repeats (measured with
/// `mps eval`: foot skate without foot lock 0.77 → 0.58 m/s). `--no-precedent 0.5`
/// reproduces the paper.
pub const DEFAULT_NO_PRECEDENT: f64 = 0.05;

/// Longest window accepted, frames: far beyond any primitive, it only bounds the work.
pub const MAX_WINDOW: usize = 10_000;

/// `top_k` that keeps every successor (the paper's Σ_{j=1..N} e_ij = 1).
pub const ALL_SUCCESSORS: usize = usize::MAX;

impl Config {
    /// The paper preset (`--paper`): every pair scored exactly and every successor kept
    /// (rows normalised over all N), no pruning, the paper's 0.5 for a successor without
    /// precedent, loops of any length, and the paper's −lg P as the transition cost. The
    /// window, α, β, σ and the joint weights (which the paper leaves open) stay as given.
    pub fn paper_preset(self) -> Config {
        Config {
            search: Search::Exact,
            top_k: ALL_SUCCESSORS,
            prune: Prune::None,
            no_precedent: 0.5,
            min_loop_s: 0.0,
            costs: CostModel::Paper,
            ..self
        }
    }

    /// Checks every knob; the message names the flag.
    pub fn validate(&self) -> Result<(), GraphError> {
        let bad = |m: String| Err(GraphError::Config(m));
        if let Some(l) = self.window {
            if l == 0 || l > MAX_WINDOW {
                return bad(format!("--window must be between 1 and {MAX_WINDOW} frames, got {l}"));
            }
        }
        for (flag, v) in [("--alpha", self.alpha), ("--beta", self.beta)] {
            if !(0.0..=1.0).contains(&v) {
                return bad(format!("{flag} must be in [0, 1], got {v}"));
            }
        }
        for (flag, v) in [("--sigma-t", self.sigma_t), ("--sigma-p", self.sigma_p)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{flag} must be a positive finite number, got {v}"));
            }
        }
        if !(self.min_loop_s.is_finite() && self.min_loop_s >= 0.0) {
            return bad(format!("--min-loop must be a non-negative number of seconds, got {}", self.min_loop_s));
        }
        if self.top_k == 0 {
            return bad("--top-k must be at least 1".into());
        }
        if let Search::Nearest { per_k } = self.search {
            if per_k == 0 {
                return bad("--candidates must be at least 1".into());
            }
        }
        if !(self.no_precedent.is_finite() && self.no_precedent > 0.0 && self.no_precedent <= 1.0) {
            return bad(format!("--no-precedent must be in (0, 1], got {}", self.no_precedent));
        }
        if let CostModel::Junction(c) = self.costs {
            for (flag, v) in [("--jump-cost", c.jump), ("--junction-cost", c.junction), ("--style-cost", c.style)] {
                if !(v.is_finite() && v >= 0.0) {
                    return bad(format!("{flag} must be a non-negative number, got {v}"));
                }
            }
        }
        if let JointWeights::List(l) = &self.joint_weights {
            if l.iter().any(|(_, w)| !(w.is_finite() && *w >= 0.0)) {
                return bad("--joint-weights: every weight must be a non-negative number".into());
            }
        }
        Ok(())
    }

    /// The shortest loop within a clip, in frames at `fps`.
    pub fn min_loop_frames(&self, fps: f64) -> u32 {
        (self.min_loop_s * fps).round().min(u32::MAX as f64) as u32
    }

    /// The window length L at frame rate `fps`.
    pub fn window_frames(&self, fps: f64) -> usize {
        self.window.unwrap_or_else(|| ((fps / 3.0).round() as usize).clamp(1, MAX_WINDOW))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_weights_parse() {
        assert_eq!(JointWeights::parse("length").unwrap(), JointWeights::Length);
        let l = JointWeights::parse("Hips=2, LeftUpLeg=0.5").unwrap();
        assert_eq!(l, JointWeights::List(vec![("Hips".into(), 2.0), ("LeftUpLeg".into(), 0.5)]));
        assert_eq!(JointWeights::parse(&l.text()).unwrap(), l);
        assert!(JointWeights::parse("Hips").unwrap_err().contains("NAME=WEIGHT"));
        assert!(JointWeights::parse("Hips=-1").unwrap_err().contains("non-negative"));
        assert!(JointWeights::parse("Hips=x").unwrap_err().contains("not a number"));
    }

    #[test]
    fn bad_knobs_name_their_flag() {
        let msg = |c: Config| c.validate().unwrap_err().to_string();
        assert!(msg(Config { window: Some(0), ..Config::default() }).contains("--window"));
        assert!(msg(Config { alpha: 1.5, ..Config::default() }).contains("--alpha"));
        assert!(msg(Config { beta: f64::NAN, ..Config::default() }).contains("--beta"));
        assert!(msg(Config { sigma_t: f64::INFINITY, ..Config::default() }).contains("--sigma-t"));
        assert!(msg(Config { sigma_p: 0.0, ..Config::default() }).contains("--sigma-p"));
        assert!(msg(Config { top_k: 0, ..Config::default() }).contains("--top-k"));
        assert!(Config::default().validate().is_ok());
        assert_eq!(Config::default().window_frames(30.0), 10);
        assert_eq!(Config::default().window_frames(120.0), 40);
    }
}
