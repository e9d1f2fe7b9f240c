//! The pelvis and the upper body, as functions of the gait phase φ.
//!
//! c is the mid-stance phase of the left foot ([`crate::path`]); the right foot's is
//! c + ½. A and b below are the [`Style`](crate::Style) amplitudes.
//!
//! **Pelvis position.** On the ground, the root sits on the path point P(s(t)), shifted
//! towards the stance foot by the sway `A_sway·cos 2π(φ − c)` along the path's left
//! normal. Its height is `H + bounce(φ)`, with H chosen by [`crate::generate`] so that
//! the legs reach their footholds. A walk's bounce, `(b/2)·cos 4π(φ − c)`, is highest
//! at each mid-stance, when the body vaults over a nearly straight leg, and lowest in
//! double support; a run's has the opposite sign: lowest at mid-stance, when the stance
//! leg is most compressed, highest in flight.
//!
//! **Pelvis rotation**, after the heading ψ(s):
//! yaw `−A_yaw·cos 2πφ` (the swing side's hip leads, so at the left heel strike the left
//! hip is forward), roll `A_roll·cos 2π(φ − c)` (in single support the swing side's hip
//! drops) plus the lean into a turn, `−atan(v·ω/g)`, and a slight anterior tilt.
//!
//! **Spine.** `Spine` and `Spine1` share the trunk's rotation: a yaw of
//! `−1.8·yaw_pelvis`, so that the chest turns against the pelvis with 0.8 of its
//! amplitude, a roll cancelling 70% of the pelvic list, and the forward lean with a small
//! nod twice a cycle.
//!
//! **Head.** `Neck` and `Head` share whatever rotation makes the head face the heading
//! (looking a little into a turn, and slightly down) in world space: the head is
//! stabilised, as people's are, however the trunk moves beneath it.
//!
//! **Arms.** From the T-pose each upper arm is lowered about the forward axis to hang
//! 8° out from the body, then swung about the sideways axis by
//! `∓A_arm·cos 2π(φ − lag) + bias` (left −, right +): each arm is farthest back at its own
//! side's heel strike, opposite its leg, a little late. The elbow bends by
//! `e·(1 + 0.4·swing/A_arm)`: more when the arm is forward.

use crate::feet::Side;
use crate::params::GaitParams;
use crate::path::{left, Path, Timing};
use crate::rng::{value_noise, Stream};
use crate::skeleton::idx;
use glam::{DQuat, DVec3};
use std::f64::consts::{FRAC_PI_2, TAU};

/// Gravity, m/s², for the lean into turns.
const G_M_PER_S2: f64 = 9.81;
/// How much of the pelvis' yaw the chest turns against it.
const CHEST_COUNTER_ROTATION: f64 = 0.8;
/// How much of the pelvic list the spine cancels.
const SPINE_ROLL_CANCEL: f64 = 0.7;
/// Head pitch, looking slightly down, radians.
const HEAD_PITCH_RAD: f64 = 0.05;
/// How far ahead in time the head looks into a turn, seconds.
const HEAD_LOOK_AHEAD_S: f64 = 0.3;
/// Upper arm angle out from the body, radians.
const ARM_ABDUCTION_RAD: f64 = 0.14;
/// Lag of the arm swing behind the legs, cycles.
const ARM_LAG: f64 = 0.03;
/// Forward bias of the arm swing, as a fraction of its amplitude.
const ARM_BIAS: f64 = 0.15;

/// The pelvis at one instant, before its height is known.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pelvis {
    /// The root's position on the ground (y = 0).
    pub ground: DVec3,
    /// The path's heading, radians.
    pub heading: f64,
    /// The pelvis' own yaw about the heading, radians.
    pub yaw: f64,
    /// The pelvic list, without the lean into a turn, radians.
    pub roll: f64,
    /// The root's world rotation.
    pub rotation: DQuat,
}

/// The pelvis at time `t` (see the module docs).
pub(crate) fn pelvis(p: &GaitParams, timing: &Timing, path: &Path, t: f64) -> Pelvis {
    let st = &p.style;
    let phi = path.phase(t);
    let s = path.progress_m(t);
    let heading = path.heading(s);
    let c = timing.midstance;
    let sway = st.hip_sway_m * (TAU * (phi - c)).cos();
    let yaw = -st.hip_yaw_rad * (TAU * phi).cos();
    let roll = st.hip_roll_rad * (TAU * (phi - c)).cos();
    let lean = -(p.speed_m_per_s * p.turn_rate_rad_per_s / G_M_PER_S2).atan();
    let tilt = 0.03 + 0.01 * (2.0 * TAU * (phi - c)).cos();
    Pelvis {
        ground: path.point(s) + left(heading) * sway,
        heading,
        yaw,
        roll,
        rotation: DQuat::from_rotation_y(heading + yaw)
            * DQuat::from_rotation_z(roll + lean)
            * DQuat::from_rotation_x(tilt),
    }
}

/// The pelvis' height above H at phase `phi`, metres.
pub(crate) fn bounce_m(p: &GaitParams, timing: &Timing, phi: f64) -> f64 {
    let wave = 0.5 * p.style.bounce_m * (2.0 * TAU * (phi - timing.midstance)).cos();
    if timing.running {
        -wave
    } else {
        wave
    }
}

/// Sets the local rotations of the spine, neck, head and arms at phase `phi`.
pub(crate) fn upper_body(p: &GaitParams, phi: f64, pelvis: &Pelvis, rotations: &mut [DQuat]) {
    let st = &p.style;
    let nod = 0.012 * (2.0 * TAU * (phi - 0.05)).cos();
    let trunk = DQuat::from_rotation_y(-0.5 * (1.0 + CHEST_COUNTER_ROTATION) * pelvis.yaw)
        * DQuat::from_rotation_z(-0.5 * SPINE_ROLL_CANCEL * pelvis.roll)
        * DQuat::from_rotation_x(0.5 * (st.torso_lean_rad + nod));
    rotations[idx::SPINE] = trunk;
    rotations[idx::SPINE1] = trunk;
    let chest = pelvis.rotation * trunk * trunk;
    let (neck, head) = head_and_neck(p, pelvis, chest);
    rotations[idx::NECK] = neck;
    rotations[idx::HEAD] = head;
    for side in Side::BOTH {
        arm(p, phi, side, &mut rotations[..]);
    }
}

/// Neck and head rotations that point the head along the heading (see the module docs).
fn head_and_neck(p: &GaitParams, pelvis: &Pelvis, chest: DQuat) -> (DQuat, DQuat) {
    let look = pelvis.heading + HEAD_LOOK_AHEAD_S * p.turn_rate_rad_per_s;
    let target = DQuat::from_rotation_y(look) * DQuat::from_rotation_x(HEAD_PITCH_RAD);
    let mut total = chest.inverse() * target;
    if total.w < 0.0 {
        total = -total;
    }
    let neck = DQuat::IDENTITY.slerp(total, 0.5);
    (neck, neck.inverse() * total)
}

/// One arm's rotations at phase `phi` (see the module docs).
fn arm(p: &GaitParams, phi: f64, side: Side, rotations: &mut [DQuat]) {
    let st = &p.style;
    let sign = side.sign();
    let jitter = value_noise(p.seed, Stream::ArmSwing, side.index() as u64, 2.0 * phi);
    let amplitude = st.arm_swing_rad * (1.0 + 0.1 * p.variation * jitter);
    let wave = -sign * (TAU * (phi - ARM_LAG)).cos();
    let swing = amplitude * (wave + ARM_BIAS);
    let [shoulder, upper, fore, hand] = idx::ARM[side.index()];
    rotations[shoulder] = DQuat::IDENTITY;
    rotations[upper] = DQuat::from_rotation_x(-swing) * DQuat::from_rotation_z(-sign * (FRAC_PI_2 - ARM_ABDUCTION_RAD));
    let flex = st.elbow_flex_rad * (1.0 + 0.4 * wave);
    rotations[fore] = DQuat::from_rotation_y(-sign * flex);
    rotations[hand] = DQuat::from_rotation_z(-sign * 0.1);
}
