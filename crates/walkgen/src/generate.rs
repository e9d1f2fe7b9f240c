//! Putting a clip together: plan every frame, choose the pelvis height, solve the legs.
//!
//! Generation runs in two passes. The first plans every frame: the pelvis on the ground
//! and its rotation ([`crate::body`]) and both feet's poses ([`crate::feet`]); none of
//! these depends on how high the pelvis is. Between the passes the pelvis height H is
//! chosen, and the second pass solves each leg with [`crate::ik`] and sets the upper body.
//!
//! **Pelvis height.** A leg reaches its ankle target when the hip joint is within
//! r = 0.997·(l₁ + l₂) of it when walking (a knee never quite straight: about 9° of
//! flexion at full reach), 0.985·(l₁ + l₂) when running (about 20°). For a hip joint
//! whose ground position is d away from the ankle target horizontally, that bounds the
//! root's height by `y ≤ ankle_y − hip_offset_y + √(r² − d²)`, where hip_offset is the
//! hip joint's offset from the root under the pelvis' rotation. The root's height is
//! H + bounce(φ), so H is the least, over all frames and both legs (planted or
//! swinging), of that bound minus the bounce, and never more than the rest pose's height.
//!
//! At the tightest moment the leg is at full reach: for a walk, the heel strike, with the
//! front leg reaching forward; for a run, the toe-off. Everywhere else the knees bend as
//! much as the bounce leaves them, about 20° at a walk's mid-stance and 55° at a run's, as
//! in captured motion. Because every target is then reachable, the IK puts every ankle
//! exactly where the feet planned it, and the planted feet stay still.

use crate::body::{bounce_m, pelvis, upper_body, Pelvis};
use crate::feet::{FootPlanner, FootPose, Side};
use crate::ik::two_bone;
use crate::params::{GaitError, GaitParams};
use crate::path::{forward, Path, Timing};
use crate::skeleton::{idx, skeleton, LEFT_HIP, REST_ROOT_HEIGHT_M, SHIN_M, THIGH_M};
use glam::{DQuat, DVec3};
use mps_model::Clip;

/// Everything about one frame that does not depend on the pelvis height.
struct FramePlan {
    phase: f64,
    pelvis: Pelvis,
    feet: [FootPose; 2],
}

/// Generates a clip, or says why the parameters cannot make one.
pub fn try_generate(params: &GaitParams) -> Result<Clip, GaitError> {
    params.validate()?;
    let timing = Timing::of(params);
    let path = Path::new(params, &timing);
    let plans = plan_frames(params, &timing, &path);
    let height = pelvis_height(params, &timing, &plans)?;
    let skeleton = skeleton();
    let offsets: Vec<DVec3> = skeleton.joints().iter().map(|j| j.offset).collect();
    let mut translations = Vec::with_capacity(plans.len() * offsets.len());
    let mut rotations = Vec::with_capacity(plans.len() * offsets.len());
    let mut frame_rotations = vec![DQuat::IDENTITY; offsets.len()];
    for plan in &plans {
        let root = pose_frame(params, &timing, plan, height, &mut frame_rotations);
        translations.push(root);
        translations.extend_from_slice(&offsets[1..]);
        rotations.extend_from_slice(&frame_rotations);
    }
    let name = params.describe();
    Clip::new(name, skeleton, 1.0 / params.fps, translations, rotations).map_err(|e| GaitError::Invalid(e.to_string()))
}

/// Generates a clip.
///
/// # Panics
///
/// If the parameters are invalid ([`GaitParams::validate`]) or the steps are too long
/// for the legs; [`try_generate`] returns those as errors instead.
pub fn generate(params: &GaitParams) -> Clip {
    try_generate(params).unwrap_or_else(|e| panic!("{e}"))
}

fn plan_frames(p: &GaitParams, timing: &Timing, path: &Path) -> Vec<FramePlan> {
    let feet = Side::BOTH.map(|side| FootPlanner::new(side, p, timing, path));
    (0..p.frames())
        .map(|f| {
            let t = f as f64 / p.fps;
            let phase = path.phase(t);
            FramePlan { phase, pelvis: pelvis(p, timing, path, t), feet: [feet[0].pose(phase), feet[1].pose(phase)] }
        })
        .collect()
}

/// The hip joint's offset from the root.
fn hip_offset(side: Side) -> DVec3 {
    DVec3::new(side.sign() * LEFT_HIP.x, LEFT_HIP.y, LEFT_HIP.z)
}

/// H of the module docs.
fn pelvis_height(p: &GaitParams, timing: &Timing, plans: &[FramePlan]) -> Result<f64, GaitError> {
    let reach = timing.reach * (THIGH_M + SHIN_M);
    let mut height = REST_ROOT_HEIGHT_M;
    for (frame, plan) in plans.iter().enumerate() {
        for side in Side::BOTH {
            let hip = plan.pelvis.rotation * hip_offset(side);
            let ankle = plan.feet[side.index()].ankle;
            let apart = (plan.pelvis.ground + hip - ankle).with_y(0.0).length();
            if apart >= reach {
                return Err(GaitError::Unreachable { frame });
            }
            let bound = ankle.y - hip.y + (reach * reach - apart * apart).sqrt();
            height = height.min(bound - bounce_m(p, timing, plan.phase));
        }
    }
    Ok(height)
}

/// Fills one frame's local rotations; returns the root's position.
fn pose_frame(p: &GaitParams, timing: &Timing, plan: &FramePlan, height: f64, rotations: &mut [DQuat]) -> DVec3 {
    let pelvis = &plan.pelvis;
    let root = pelvis.ground + DVec3::Y * (height + bounce_m(p, timing, plan.phase));
    rotations[idx::HIPS] = pelvis.rotation;
    for side in Side::BOTH {
        let foot = &plan.feet[side.index()];
        let hip = root + pelvis.rotation * hip_offset(side);
        let (thigh, shin) = two_bone(hip, foot.ankle, forward(foot.yaw), THIGH_M, SHIN_M);
        let [up_leg, leg, foot_joint, toe] = idx::LEG[side.index()];
        rotations[up_leg] = pelvis.rotation.inverse() * thigh;
        rotations[leg] = thigh.inverse() * shin;
        rotations[foot_joint] = (shin.inverse() * foot.rotation()).normalize();
        rotations[toe] = DQuat::from_rotation_x(foot.toe_bend);
    }
    upper_body(p, plan.phase, pelvis, rotations);
    root
}
