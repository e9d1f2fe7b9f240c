//! assemble: joining a plan's primitives onto its route (paper §4.2).
//!
//! Frame by frame ([`place`]): each primitive's frames are appended with the first
//! replacing the last frame so far, each frame moved rigidly so the body stands on the
//! route at its route position and faces along it; then the junctions are smoothed with
//! the paper's Gaussian template ([`smooth`]). Beyond the paper, both on by default and
//! each switchable off to reproduce the paper exactly: `sway` keeps the pelvis' natural
//! side-to-side motion about the route, and `foot_lock` holds planted feet still with
//! two-bone leg IK ([`footlock`]). The result is a [`Clip`] on the graph's reference
//! skeleton, in metres, which the caller writes as BVH, GLB or an SVG preview ([`svg`]).
//!
//! ```no_run
//! use mps_model::formats::{graph::GraphFile, plan::PlanFile};
//! let (gh, graph) = GraphFile::load("walks.mpsgraph".as_ref()).unwrap();
//! let (_, plan) = PlanFile::load("circle.mpsplan".as_ref()).unwrap();
//! let out = mps_assemble::assemble(&graph, &gh.fingerprint, &plan, &mps_assemble::Config::default()).unwrap();
//! println!("{} frames", out.clip.frames());
//! ```
#![deny(missing_docs)]

pub mod footlock;
pub mod place;
pub mod smooth;
/// The SVG preview: a top view of route, path and footprints, and a strip of stick figures.
pub mod svg;

use mps_model::fingerprint::Fingerprint;
use mps_model::formats::graph::GraphFile;
use mps_model::formats::library::{CONTACT_LEFT, CONTACT_RIGHT};
use mps_model::formats::plan::PlanFile;
use mps_model::route::Route;
use mps_model::{Clip, DQuat, DVec3};

/// Every knob of assembly.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Keep the pelvis' natural sway about the route (off: pinned, as in the paper).
    pub sway: bool,
    /// Hold planted feet with leg IK (off: as in the paper).
    pub foot_lock: bool,
    /// Half-width T_b of the smoothing window at each junction, frames.
    pub smooth_frames: usize,
    /// σ of the smoothing Gaussian, frames (the paper's standard normal: 1).
    pub smooth_sigma: f64,
    /// Frames over which a foot lock eases in and out.
    pub lock_blend: usize,
}

impl Default for Config {
    fn default() -> Self {
        Config { sway: true, foot_lock: true, smooth_frames: 3, smooth_sigma: 1.0, lock_blend: 3 }
    }
}

/// Why assembly failed.
#[derive(Debug, thiserror::Error)]
pub enum AssembleError {
    /// The plan was made on another graph.
    #[error("the plan was made on graph {plan} but the given graph is {graph}: plan again with `mps plan` on this graph, or give the graph it was planned on")]
    WrongGraph {
        /// The plan's graph fingerprint (short).
        plan: String,
        /// The given graph's fingerprint (short).
        graph: String,
    },
    /// The plan refers to vertices the graph lacks, or has a bad route.
    #[error("{0}")]
    Invalid(String),
}

/// An assembled motion.
#[derive(Debug, Clone)]
pub struct Assembled {
    /// The motion: reference skeleton, metres, the graph's frame rate.
    pub clip: Clip,
    /// Where each frame came from.
    pub sources: Vec<place::FrameSource>,
    /// Per frame, the source's contact bits.
    pub contacts: Vec<u8>,
    /// The route.
    pub route: Route,
}

/// Assembles `plan` on `graph` (whose artifact fingerprint is `graph_fingerprint`).
pub fn assemble(
    graph: &GraphFile,
    graph_fingerprint: &Fingerprint,
    plan: &PlanFile,
    cfg: &Config,
) -> Result<Assembled, AssembleError> {
    if plan.graph_fingerprint != graph_fingerprint.0 {
        return Err(AssembleError::WrongGraph {
            plan: Fingerprint(plan.graph_fingerprint).short(),
            graph: graph_fingerprint.short(),
        });
    }
    if let Some(s) = plan.steps.iter().find(|s| s.vertex as usize >= graph.vertices.len()) {
        return Err(AssembleError::Invalid(format!(
            "the plan uses vertex {} but the graph has {}",
            s.vertex,
            graph.vertices.len()
        )));
    }
    if !(cfg.smooth_sigma.is_finite() && cfg.smooth_sigma > 0.0) {
        return Err(AssembleError::Invalid(format!("--smooth-sigma must be positive, got {}", cfg.smooth_sigma)));
    }
    let route = Route::parse(&plan.route).map_err(|e| AssembleError::Invalid(format!("the plan's route: {e}")))?;
    let sk = graph.skeleton.to_skeleton().map_err(|e| AssembleError::Invalid(e.to_string()))?;
    let nj = sk.len();
    let locos = place::clip_locomotion(graph);
    let sources = place::frame_sources(plan, graph, &locos);
    let mut translations = Vec::with_capacity(sources.len() * nj);
    let mut rotations = Vec::with_capacity(sources.len() * nj);
    let mut contacts = Vec::with_capacity(sources.len());
    for src in &sources {
        let clip = &graph.clips[src.clip];
        let g = &clip.ground[src.frame];
        let (yaw, shift) = place::ground_move(&route, &locos[src.clip], g, src.frame, src.s_m, cfg.sway);
        let turn = DQuat::from_rotation_y(yaw);
        for j in 0..nj {
            let t = clip.translations[src.frame * nj + j];
            let q = clip.rotations[src.frame * nj + j];
            let mut t = DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64);
            let mut q = DQuat::from_xyzw(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64).normalize();
            let joint = &sk.joints()[j];
            if j == 0 {
                t = turn * t + shift;
                q = turn * q;
            } else if !joint.has_position_channels() {
                // One reference skeleton: bone lengths are the reference's.
                t = joint.offset;
            }
            translations.push(t);
            rotations.push(q);
        }
        contacts.push(clip.contacts[src.frame]);
    }
    let junctions: Vec<usize> = (1..sources.len()).filter(|&i| sources[i].step != sources[i - 1].step).collect();
    let hips = graph.hips as usize;
    let height_joints: Vec<usize> = (0..=hips).filter(|&j| sk.is_in_subtree(hips, j)).collect();
    smooth::smooth_junctions(
        &mut rotations,
        &mut translations,
        nj,
        &junctions,
        cfg.smooth_frames,
        cfg.smooth_sigma,
        &height_joints,
    );
    if cfg.foot_lock {
        if let Some(feet) = graph.feet {
            let legs: Vec<_> = [(feet[0], CONTACT_LEFT), (feet[1], CONTACT_RIGHT)]
                .iter()
                .filter_map(|&(j, bit)| {
                    footlock::leg_of(&sk, j as usize).map(|leg| (leg, contacts.iter().map(|c| c & bit != 0).collect()))
                })
                .collect();
            footlock::lock_feet(&sk, &legs, &translations, &mut rotations, cfg.lock_blend);
        }
    }
    let clip = Clip::new("synthesized", sk, 1.0 / graph.fps, translations, rotations)
        .map_err(|e| AssembleError::Invalid(e.to_string()))?;
    Ok(Assembled { clip, sources, contacts, route })
}
