//! eval: motion quality metrics (docs/CLI.md#metrics), the figures `mps eval` prints.
//!
//! [`evaluate`] measures one clip, optionally against a [`Route`], and returns a
//! [`Report`]: size of the motion, how the root travels (path, speed, largest step),
//! the largest per-frame joint rotation change, foot contact and skating, and, with a
//! route, how closely and how far the root follows it. The same figures for the source
//! clips are the yardstick a synthesized motion is judged against.
//!
//! Everything is in SI units. Positions are the clip's world joint positions (forward
//! kinematics) times the scale in metres per unit: detected from the figure's standing
//! height ([`mps_model::units::detect_unit`] of [`mps_model::units::standing_height`],
//! which measures the hips and everything below them) unless
//! [`EvalConfig::scale`] says otherwise. The axes are taken as they are, y up. Leading
//! rest-pose frames (a converter's T-pose) are left out ([`motion`]).
//!
//! - The **root** is the joint that carries the body's travel (see [`motion`]: joint 0,
//!   or the pelvis under a static joint 0), reported as `root_joint`.
//! - The **feet** are found by name ([`feet`]), one point each (toe, else foot, else
//!   ankle), unless [`EvalConfig::feet`] names them.
//! - The metrics themselves and their exact definitions are in [`metrics`].
//!
//! ```
//! use mps_eval::{evaluate, EvalConfig};
//! use mps_model::skeleton::{Joint, Skeleton};
//! use mps_model::{Clip, DQuat, DVec3};
//!
//! // A one-joint "figure" moving 0.05 m per frame along +z at 30 fps.
//! let joint = Joint { name: "Hips".into(), parent: None, offset: DVec3::ZERO,
//!                     channels: vec![], end_site: Some(DVec3::new(0.0, 1.7, 0.0)) };
//! let skeleton = Skeleton::new(vec![joint]).unwrap();
//! let t = (0..31).map(|f| DVec3::new(0.0, 0.0, 0.05 * f as f64)).collect();
//! let clip = Clip::new("walk", skeleton, 1.0 / 30.0, t, vec![DQuat::IDENTITY; 31]).unwrap();
//! let route = mps_model::route::Route::parse("line:length=3").unwrap();
//! let report = evaluate(&clip, Some(&route), &EvalConfig::default()).unwrap();
//! assert!((report.mean_speed_m_per_s - 1.5).abs() < 1e-9);
//! assert!((report.route_coverage.unwrap() - 0.5).abs() < 1e-9);
//! assert!(report.foot_skate_m_per_s.is_none()); // no feet: null, with a note
//! ```
#![deny(missing_docs)]

pub use mps_model::body::feet;
pub mod metrics;
mod report;
pub mod tracks;

pub use mps_model::route::Route;
pub use report::Report;

use mps_model::units::{detect_unit, standing_height, UNITS};
use mps_model::{Clip, DVec3};
use std::borrow::Cow;

pub use mps_model::units::Scale;

/// The knobs of [`evaluate`].
#[derive(Debug, Clone, PartialEq)]
pub struct EvalConfig {
    /// Metres per unit of the clip (default: detected).
    pub scale: Scale,
    /// Which way is up in the clip (default: detected, [`mps_model::units::is_z_up`]); a
    /// z-up clip is turned to y up before it is measured, with a note.
    pub up: mps_model::units::Up,
    /// The left and right foot joints by name, instead of finding them (`--feet L,R`).
    pub feet: Option<(String, String)>,
    /// A foot is low while less than this above its ground level (docs/CLI.md#metrics: 2 cm).
    pub contact_height_m: f64,
    /// A foot in contact faster than this skates (docs/CLI.md#metrics: 0.5 m/s).
    pub skate_speed_threshold_m_per_s: f64,
    /// Frames whose root is farther than this from the route do not count towards
    /// `route_coverage` (1 m: well beyond a walk's sway, well short of cutting across).
    pub route_near_m: f64,
    /// Leave out leading frames in the rest pose (the T-pose converters add; see
    /// [`tracks::leading_rest_frames`]), with a note. Default on.
    pub skip_rest_pose_frames: bool,
}

impl Default for EvalConfig {
    fn default() -> EvalConfig {
        EvalConfig {
            scale: Scale::Auto,
            up: mps_model::units::Up::Auto,
            feet: None,
            contact_height_m: 0.02,
            skate_speed_threshold_m_per_s: 0.5,
            route_near_m: 1.0,
            skip_rest_pose_frames: true,
        }
    }
}

/// Why a clip could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// Rates need two frames.
    #[error("clip {name:?} has {frames} frame(s); eval needs at least 2 frames")]
    TooFewFrames {
        /// The clip.
        name: String,
        /// Its frame count.
        frames: usize,
    },
    /// A foot named in [`EvalConfig::feet`] that the skeleton lacks.
    #[error("no joint named {name:?} (given as the {side} foot) in the skeleton; {hint}")]
    UnknownFoot {
        /// `left` or `right`.
        side: &'static str,
        /// The name given.
        name: String,
        /// The joints that look like feet, or the first joint names.
        hint: String,
    },
    /// A scale that is not a positive finite number.
    #[error("scale must be a positive finite number of metres per unit, got {0}")]
    Scale(f64),
    /// A configuration value out of range.
    #[error("eval setting {name} must be {rule}, got {value}")]
    Config {
        /// The setting.
        name: &'static str,
        /// What it must be.
        rule: &'static str,
        /// What it was.
        value: f64,
    },
}

/// Measures `clip` (and, with a route, how its root follows the route); see the crate
/// docs and [`metrics`] for the definitions.
pub fn evaluate(clip: &Clip, route: Option<&Route>, cfg: &EvalConfig) -> Result<Report, EvalError> {
    check_config(cfg)?;
    if clip.frames() < 2 {
        return Err(EvalError::TooFewFrames { name: clip.name.clone(), frames: clip.frames() });
    }
    let mut notes = Vec::new();
    let turned = mps_model::units::is_z_up(clip, cfg.up).then(|| {
        let mut c = clip.clone();
        mps_model::units::turn_z_up_to_y_up(&mut c);
        notes.push("z-up clip: turned to y up before measuring (`--up y` to keep it)".to_string());
        c
    });
    let clip = turned.as_ref().unwrap_or(clip);
    let (work, skipped) = trim_rest_frames(clip, cfg, &mut notes);
    let work = work.as_ref();
    let feet = choose_feet(work, cfg, &mut notes)?;
    let tracks = tracks::sample(work, feet);
    let height = standing_height(work);
    let (scale, unit) = resolve_scale(cfg.scale, height)?;
    let tracks = tracks.into_metres(scale);
    if tracks.root != 0 {
        notes.push(format!(
            "root metrics follow {:?}: joint 0 {:?} does not move",
            clip.skeleton.joints()[tracks.root].name,
            clip.skeleton.joints()[0].name
        ));
    }
    let mut root = metrics::root_metrics(&tracks.root_pos, &tracks.root_rot);
    // A teleport of the body shows in the pelvis' step even where the root that follows it
    // (a ground point under the hips) is smooth.
    if let Some((step, frame)) = tracks.pelvis_pos.as_deref().map(metrics::max_step) {
        if step > root.max_step_m {
            (root.max_step_m, root.max_step_frame) = (step, frame);
        }
    }
    let jump = metrics::max_joint_jump(work);
    let foot = tracks.feet_pos.as_ref().map(|f| measure_feet(f, work.frame_time_s, cfg, &mut notes));
    let ground: Vec<_> = tracks.root_pos.iter().map(|p| metrics::ground(*p)).collect();
    let on_route = route.map(|r| metrics::route_metrics(&ground, r, cfg.route_near_m));
    // The pelvis' own figure only where it is not the root.
    let pelvis_route_mean_m = match (route, tracks.pelvis_pos.as_deref()) {
        (Some(r), Some(pelvis)) => {
            let ground: Vec<_> = pelvis.iter().map(|p| metrics::ground(*p)).collect();
            Some(metrics::route_metrics(&ground, r, cfg.route_near_m).mean_m)
        }
        _ => on_route.as_ref().map(|m| m.mean_m),
    };
    let joint_name = |j: usize| clip.skeleton.joints()[j].name.clone();
    let span_s = (work.frames() - 1) as f64 * work.frame_time_s;
    Ok(Report {
        name: clip.name.clone(),
        frames: work.frames(),
        fps: clip.fps(),
        duration_s: work.duration_s(),
        skipped_frames: skipped,
        scale,
        unit,
        height_m: height * scale,
        root_joint: joint_name(tracks.root),
        root_path_m: root.path_m,
        root_displacement_m: root.displacement_m,
        mean_speed_m_per_s: root.path_m / span_s,
        heading_change_rad: root.heading_change_rad,
        max_root_step_m: root.max_step_m,
        max_root_step_frame: root.max_step_frame + skipped,
        max_joint_jump_rad: jump.rad,
        max_joint_jump_joint: joint_name(jump.joint),
        max_joint_jump_frame: jump.frame + skipped,
        feet: feet.map(|[l, r]| [joint_name(l), joint_name(r)]),
        contact_fraction: foot.as_ref().map(|m| m.contact_fraction),
        foot_skate_m_per_s: foot.as_ref().and_then(|m| m.skate_m_per_s),
        foot_skate_ratio: foot.as_ref().map(|m| m.skate_ratio),
        route: route.map(|r| r.spec().to_string()),
        route_length_m: route.map(Route::length_m),
        route_mean_m: on_route.as_ref().map(|m| m.mean_m),
        pelvis_route_mean_m,
        route_p95_m: on_route.as_ref().map(|m| m.p95_m),
        route_max_m: on_route.as_ref().map(|m| m.max_m),
        route_end_m: on_route.as_ref().map(|m| m.end_m),
        route_coverage: on_route.as_ref().map(|m| m.coverage),
        notes,
    })
}

/// The clip without its leading rest-pose frames (when configured and found), and how
/// many were left out.
fn trim_rest_frames<'a>(clip: &'a Clip, cfg: &EvalConfig, notes: &mut Vec<String>) -> (Cow<'a, Clip>, usize) {
    let skipped = if cfg.skip_rest_pose_frames { tracks::leading_rest_frames(clip) } else { 0 };
    if skipped == 0 {
        return (Cow::Borrowed(clip), 0);
    }
    notes.push(format!("skipped the first {skipped} frame(s): rest pose (a T-pose that converters add), not motion"));
    (Cow::Owned(clip.sub_clip(skipped, clip.frames())), skipped)
}

/// Foot metrics, with a note when no foot is ever in contact.
fn measure_feet(
    feet_m: &[Vec<DVec3>; 2],
    dt_s: f64,
    cfg: &EvalConfig,
    notes: &mut Vec<String>,
) -> metrics::FootMetrics {
    let m = metrics::foot_metrics(feet_m, dt_s, cfg.contact_height_m, cfg.skate_speed_threshold_m_per_s);
    if m.skate_m_per_s.is_none() {
        notes.push(format!(
            "no foot contact: no foot stays within {} m of its ground level for two frames",
            cfg.contact_height_m
        ));
    }
    m
}

fn check_config(cfg: &EvalConfig) -> Result<(), EvalError> {
    let checks = [
        ("contact_height_m", cfg.contact_height_m, "a positive number of metres"),
        ("skate_speed_threshold_m_per_s", cfg.skate_speed_threshold_m_per_s, "a positive speed in m/s"),
        ("route_near_m", cfg.route_near_m, "a positive number of metres"),
    ];
    for (name, value, rule) in checks {
        if !(value.is_finite() && value > 0.0) {
            return Err(EvalError::Config { name, rule, value });
        }
    }
    Ok(())
}

/// Metres per unit and the unit's name.
fn resolve_scale(scale: Scale, height: f64) -> Result<(f64, String), EvalError> {
    match scale {
        Scale::Auto => {
            let (s, name) = detect_unit(height);
            Ok((s, name.to_string()))
        }
        Scale::MetresPerUnit(s) if s.is_finite() && s > 0.0 => {
            let name = UNITS.iter().find(|(u, _)| ((u - s) / s).abs() < 1e-9).map_or("custom", |(_, n)| n);
            Ok((s, name.to_string()))
        }
        Scale::MetresPerUnit(s) => Err(EvalError::Scale(s)),
    }
}

/// The feet as `[left, right]` joint indices: the configured names (an unknown name is
/// an error), else found by name; if either side is missing, none, with a note.
fn choose_feet(clip: &Clip, cfg: &EvalConfig, notes: &mut Vec<String>) -> Result<Option<[usize; 2]>, EvalError> {
    let skeleton = &clip.skeleton;
    if let Some((left, right)) = &cfg.feet {
        let find = |side: &'static str, name: &str| {
            feet::find_joint(skeleton, name).ok_or_else(|| EvalError::UnknownFoot {
                side,
                name: name.to_string(),
                hint: joint_hint(clip),
            })
        };
        return Ok(Some([find("left", left)?, find("right", right)?]));
    }
    let found = feet::find_feet(skeleton);
    match (found.left, found.right) {
        (Some(l), Some(r)) => Ok(Some([l, r])),
        (l, r) => {
            let missing = match (l, r) {
                (None, None) => "no left or right",
                (None, _) => "no left",
                _ => "no right",
            };
            notes.push(format!(
                "{missing} foot joint found by name (a Toe, Foot or Ankle joint with a \
                 Left/Right or L/R marker): foot metrics are null; name the feet to measure them"
            ));
            Ok(None)
        }
    }
}

/// Names to suggest when a foot name is unknown: the joints that look like feet, else
/// the first few joints.
fn joint_hint(clip: &Clip) -> String {
    let joints = clip.skeleton.joints();
    let footish: Vec<&str> =
        joints.iter().filter(|j| feet::classify(&j.name).is_some()).map(|j| j.name.as_str()).collect();
    if !footish.is_empty() {
        return format!("joints that look like feet: {}", footish.join(", "));
    }
    let first: Vec<&str> = joints.iter().take(8).map(|j| j.name.as_str()).collect();
    let more = if joints.len() > 8 { ", …" } else { "" };
    format!("its joints are {}{more}", first.join(", "))
}
