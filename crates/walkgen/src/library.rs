//! Libraries of clips: the fixed demo set, and random sets of any size.
//!
//! [`demo_library`] is the project's embedded default library: eight walks of 5–8 s at
//! 30 fps (normal, feminine, slow, brisk, gentle and sharp arcs both ways), about
//! 1,600 frames in all.
//!
//! [`library`] draws clip i of a [`LibrarySpec`] from a generator seeded by the spec's
//! seed and i alone, so clip i is the same whatever the number of clips: a library of
//! 1,000 clips starts with the library of 100. Each clip draws
//!
//! - its gait: a run (2.6–3.4 m/s) with probability 0.15 if runs are included, else a
//!   walk (0.9–1.8 m/s);
//! - its path: straight (40%, with a drift of at most ±0.03 rad/s), a gentle arc (35%,
//!   radius 4–10 m) or a sharp one (25%, radius 1.6–3 m, walked at 0.9–1.3 m/s; runs
//!   take twice the radius), left or right with equal odds;
//! - its style: between [`Style::walk`] and [`Style::feminine`] (or [`Style::run`]),
//!   with every knob scaled by up to ±30%, and a step length within ±8% of the typical;
//! - its length (0.75–1.25 × the spec's seconds), start phase and seed.
//!
//! How many motion primitives a clip yields depends on the extract stage's settings; at
//! the defaults, roughly one per quarter to one step, so a 6 s walk (≈ 11 steps) gives
//! some 15–45.

use crate::generate::try_generate;
use crate::params::{Gait, GaitError, GaitParams, Style};
use crate::rng::{splitmix64, SplitMix64};
use mps_model::Clip;

/// What [`library`] makes.
#[derive(Debug, Clone, PartialEq)]
pub struct LibrarySpec {
    /// Number of clips.
    pub clips: usize,
    /// Mean clip length, seconds.
    pub seconds_per_clip: f64,
    /// Seed of the whole library.
    pub seed: u64,
    /// Whether some clips are runs.
    pub include_runs: bool,
    /// Frames per second of every clip.
    pub fps: f64,
}

impl Default for LibrarySpec {
    fn default() -> LibrarySpec {
        LibrarySpec { clips: 100, seconds_per_clip: 6.0, seed: 0, include_runs: false, fps: 30.0 }
    }
}

impl LibrarySpec {
    /// Checks that every clip of the library can be made: a clip length of 0.1 s to
    /// 1 h and a frame rate of 1 to 1000 fps.
    pub fn validate(&self) -> Result<(), GaitError> {
        let s = self.seconds_per_clip;
        if !(s.is_finite() && (0.1..=3600.0).contains(&s)) {
            return Err(GaitError::Invalid(format!("seconds_per_clip = {s} must be in [0.1, 3600]")));
        }
        if !(self.fps.is_finite() && (1.0..=1000.0).contains(&self.fps)) {
            return Err(GaitError::Invalid(format!("fps = {} must be in [1, 1000]", self.fps)));
        }
        Ok(())
    }
}

/// The demo library's clips, with their names (see the module docs).
pub fn demo_params() -> Vec<(&'static str, GaitParams)> {
    let walk = |speed: f64, turn: f64, seconds: f64, seed: u64, start_phase: f64| GaitParams {
        turn_rate_rad_per_s: turn,
        duration_s: seconds,
        seed,
        start_phase,
        ..GaitParams::walk(speed)
    };
    vec![
        ("walk_normal", walk(1.3, 0.0, 8.0, 1, 0.0)),
        ("walk_feminine", GaitParams { style: Style::feminine(), ..walk(1.15, 0.0, 6.0, 2, 0.5) }),
        ("walk_slow", walk(0.9, 0.0, 6.0, 3, 0.25)),
        ("walk_brisk", walk(1.75, 0.0, 6.0, 4, 0.75)),
        ("walk_arc_left", walk(1.3, 0.4, 8.0, 5, 0.0)),
        ("walk_arc_right", walk(1.3, -0.4, 8.0, 6, 0.5)),
        ("walk_turn_left_sharp", walk(1.1, 0.7, 5.0, 7, 0.0)),
        ("walk_turn_right_sharp", walk(1.1, -0.7, 5.0, 8, 0.5)),
    ]
}

/// The demo library: [`demo_params`] generated, each clip named after its entry.
pub fn demo_library() -> Vec<Clip> {
    demo_params().into_iter().map(|(name, params)| named(name.to_string(), &params)).collect()
}

/// The name and parameters of clip `index` of a library (see the module docs).
pub fn library_params(spec: &LibrarySpec, index: usize) -> (String, GaitParams) {
    let mut rng = SplitMix64::new(splitmix64(spec.seed) ^ splitmix64(index as u64));
    let gait = if spec.include_runs && rng.chance(0.15) { Gait::Run } else { Gait::Walk };
    let running = gait == Gait::Run;
    let mut speed = if running { rng.range(2.6, 3.4) } else { rng.range(0.9, 1.8) };
    let path = rng.range(0.0, 1.0);
    let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
    let radius_scale = if running { 2.0 } else { 1.0 };
    let turn = if path < 0.4 {
        rng.range(-0.03, 0.03)
    } else if path < 0.75 {
        sign * speed / (radius_scale * rng.range(4.0, 10.0))
    } else {
        if !running {
            speed = rng.range(0.9, 1.3);
        }
        sign * speed / (radius_scale * rng.range(1.6, 3.0))
    };
    let style = random_style(&mut rng, running);
    let mut params = GaitParams {
        gait,
        turn_rate_rad_per_s: turn,
        style,
        fps: spec.fps,
        duration_s: spec.seconds_per_clip * rng.range(0.75, 1.25),
        start_phase: rng.range(0.0, 1.0),
        seed: rng.next_u64(),
        ..GaitParams::walk(speed)
    };
    params.step_length_m = Some(params.step_length() * rng.range(0.92, 1.08));
    let kind = if running { "run" } else { "walk" };
    (format!("{kind}_{index:05}"), params)
}

/// A style near the presets, every knob scaled a little.
fn random_style(rng: &mut SplitMix64, running: bool) -> Style {
    let base = if running {
        Style::run()
    } else {
        let towards_feminine = if rng.chance(0.3) { rng.range(0.5, 1.0) } else { rng.range(0.0, 0.3) };
        Style::walk().lerp(&Style::feminine(), towards_feminine)
    };
    let mut scale = |lo: f64, hi: f64| rng.range(lo, hi);
    Style {
        arm_swing_rad: base.arm_swing_rad * scale(0.7, 1.3),
        elbow_flex_rad: base.elbow_flex_rad * scale(0.8, 1.3),
        hip_sway_m: base.hip_sway_m * scale(0.8, 1.2),
        hip_roll_rad: base.hip_roll_rad * scale(0.8, 1.2),
        hip_yaw_rad: base.hip_yaw_rad * scale(0.8, 1.2),
        bounce_m: base.bounce_m * scale(0.8, 1.2),
        torso_lean_rad: base.torso_lean_rad + scale(-0.03, 0.05),
        step_width_m: base.step_width_m + scale(-0.02, 0.03),
        foot_lift_m: base.foot_lift_m * scale(0.8, 1.3),
        ..base
    }
}

/// Clip `index` of a library.
///
/// # Panics
///
/// If the spec is invalid ([`LibrarySpec::validate`]); never otherwise, for the ranges
/// the library draws from (a test generates hundreds of clips).
pub fn library_clip(spec: &LibrarySpec, index: usize) -> Clip {
    let (name, params) = library_params(spec, index);
    named(name, &params)
}

/// The clips of a library, made one at a time (a large library need not fit in memory).
pub fn library_iter(spec: &LibrarySpec) -> impl Iterator<Item = Clip> + '_ {
    (0..spec.clips).map(move |i| library_clip(spec, i))
}

/// All the clips of a library.
pub fn library(spec: &LibrarySpec) -> Vec<Clip> {
    library_iter(spec).collect()
}

fn named(name: String, params: &GaitParams) -> Clip {
    let mut clip = try_generate(params).unwrap_or_else(|e| panic!("library clip {name}: {e} ({params:?})"));
    clip.name = name;
    clip
}
