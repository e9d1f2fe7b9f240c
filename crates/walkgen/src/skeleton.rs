//! The generator's skeleton: a 21-joint adult, 1.75 m tall when walking, in metres.
//!
//! The rest pose is a T-pose standing on the ground plane y = 0, facing +z, with the
//! walker's left on +x (the BVH convention of CMU and Mixamo). Legs point straight down
//! (−y) and the spine straight up, so that a joint's rest bone is one axis of its frame:
//! the leg IK ([`crate::ik`]) relies on thigh and shin pointing along −y, the arms on the
//! upper arm and forearm pointing along ±x.
//!
//! Proportions follow anthropometric tables for an adult of about 1.8 m (hip joint
//! 0.91 m, knee 0.49 m, ankle 0.07 m, shoulder 1.44 m above the floor; the head's end
//! site, the top of the head, at 1.81 m). Walking, with the knees never quite straight,
//! the figure measures 1.72–1.76 m by [`mps_model::units::standing_height`], 1.745 m for
//! the default walk. The ball of the foot (the `ToeBase` joint) sits 2 cm above the sole,
//! which rests on y = 0.

use glam::DVec3;
use mps_model::rotation::Axis;
use mps_model::{Channel, Joint, Skeleton};

/// Height of the root (`Hips`) above the floor in the rest pose, metres.
pub const REST_ROOT_HEIGHT_M: f64 = 0.97;
/// Height of the ankle (`LeftFoot`, `RightFoot`) above the floor with the foot flat.
pub const ANKLE_HEIGHT_M: f64 = 0.07;
/// Height of the ball of the foot (`LeftToeBase`, `RightToeBase`) with the foot flat.
pub const TOE_HEIGHT_M: f64 = 0.02;
/// Thigh length: hip joint to knee.
pub const THIGH_M: f64 = 0.42;
/// Shin length: knee to ankle.
pub const SHIN_M: f64 = 0.42;

/// Offset of the left hip joint (`LeftUpLeg`) from the root; the right one mirrors x.
pub(crate) const LEFT_HIP: DVec3 = DVec3::new(0.09, -0.06, 0.0);
/// Ankle to ball of the foot, in the foot's frame.
pub(crate) const ANKLE_TO_TOE: DVec3 = DVec3::new(0.0, TOE_HEIGHT_M - ANKLE_HEIGHT_M, 0.13);
/// Ankle to the back of the heel on the sole, in the foot's frame (not a joint).
pub(crate) const ANKLE_TO_HEEL: DVec3 = DVec3::new(0.0, -ANKLE_HEIGHT_M, -0.05);

/// Joint indices, in the skeleton's (depth-first) order.
pub(crate) mod idx {
    pub const HIPS: usize = 0;
    pub const SPINE: usize = 1;
    pub const SPINE1: usize = 2;
    pub const NECK: usize = 3;
    pub const HEAD: usize = 4;
    /// `[Shoulder, Arm, ForeArm, Hand]` of the left and the right side.
    pub const ARM: [[usize; 4]; 2] = [[5, 6, 7, 8], [9, 10, 11, 12]];
    /// `[UpLeg, Leg, Foot, ToeBase]` of the left and the right side.
    pub const LEG: [[usize; 4]; 2] = [[13, 14, 15, 16], [17, 18, 19, 20]];
    pub const COUNT: usize = 21;
}

/// The walker's skeleton (see the module docs). Always the same value.
pub fn skeleton() -> Skeleton {
    let mut joints = vec![root()];
    joints.extend(spine());
    for side in [1.0, -1.0] {
        joints.extend(arm(side));
    }
    for side in [1.0, -1.0] {
        joints.extend(leg(side));
    }
    debug_assert_eq!(joints.len(), idx::COUNT);
    Skeleton::new(joints).expect("the built-in skeleton is valid")
}

fn rotation_channels() -> Vec<Channel> {
    vec![Channel::Rotation(Axis::Z), Channel::Rotation(Axis::X), Channel::Rotation(Axis::Y)]
}

fn joint(name: &str, parent: usize, offset: DVec3, end_site: Option<DVec3>) -> Joint {
    Joint { name: name.to_string(), parent: Some(parent), offset, channels: rotation_channels(), end_site }
}

fn root() -> Joint {
    let mut channels = vec![Channel::Position(Axis::X), Channel::Position(Axis::Y), Channel::Position(Axis::Z)];
    channels.extend(rotation_channels());
    Joint {
        name: "Hips".to_string(),
        parent: None,
        offset: DVec3::new(0.0, REST_ROOT_HEIGHT_M, 0.0),
        channels,
        end_site: None,
    }
}

fn spine() -> Vec<Joint> {
    vec![
        joint("Spine", idx::HIPS, DVec3::new(0.0, 0.10, 0.0), None),
        joint("Spine1", idx::SPINE, DVec3::new(0.0, 0.17, 0.0), None),
        joint("Neck", idx::SPINE1, DVec3::new(0.0, 0.25, 0.0), None),
        joint("Head", idx::NECK, DVec3::new(0.0, 0.10, 0.02), Some(DVec3::new(0.0, 0.22, 0.0))),
    ]
}

/// One arm; `side` is +1 for the left (+x), −1 for the right.
fn arm(side: f64) -> Vec<Joint> {
    let name = |part: &str| format!("{}{part}", if side > 0.0 { "Left" } else { "Right" });
    let first = if side > 0.0 { idx::ARM[0][0] } else { idx::ARM[1][0] };
    let x = |v: f64| DVec3::new(side * v, 0.0, 0.0);
    vec![
        joint(&name("Shoulder"), idx::SPINE1, DVec3::new(side * 0.03, 0.20, 0.0), None),
        joint(&name("Arm"), first, x(0.15), None),
        joint(&name("ForeArm"), first + 1, x(0.28), None),
        joint(&name("Hand"), first + 2, x(0.25), Some(x(0.18))),
    ]
}

/// One leg; `side` is +1 for the left (+x), −1 for the right.
fn leg(side: f64) -> Vec<Joint> {
    let name = |part: &str| format!("{}{part}", if side > 0.0 { "Left" } else { "Right" });
    let first = if side > 0.0 { idx::LEG[0][0] } else { idx::LEG[1][0] };
    vec![
        joint(&name("UpLeg"), idx::HIPS, DVec3::new(side * LEFT_HIP.x, LEFT_HIP.y, LEFT_HIP.z), None),
        joint(&name("Leg"), first, DVec3::new(0.0, -THIGH_M, 0.0), None),
        joint(&name("Foot"), first + 1, DVec3::new(0.0, -SHIN_M, 0.0), None),
        joint(&name("ToeBase"), first + 2, ANKLE_TO_TOE, Some(DVec3::new(0.0, 0.0, 0.06))),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proportions() {
        let s = skeleton();
        assert_eq!(s.len(), idx::COUNT);
        assert_eq!(s.joints()[0].channels.len(), 6);
        let rest = s.rest_points();
        let toe = s.find("LeftToeBase").unwrap();
        let foot = s.find("RightFoot").unwrap();
        assert!((rest[toe].y - TOE_HEIGHT_M).abs() < 1e-12);
        assert!((rest[foot].y - ANKLE_HEIGHT_M).abs() < 1e-12);
        assert!(rest[s.find("LeftHand").unwrap()].x > 0.0, "left is +x");
        let top = rest.iter().map(|p| p.y).fold(f64::MIN, f64::max);
        assert!((top - 1.81).abs() < 0.02, "head top at {top}");
        assert_eq!(s.joints()[idx::LEG[1][3]].name, "RightToeBase");
        assert_eq!(s.joints()[idx::ARM[0][1]].name, "LeftArm");
        assert_eq!(s.joints()[idx::HEAD].name, "Head");
    }
}
