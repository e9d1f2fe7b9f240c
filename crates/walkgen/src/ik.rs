//! Analytic two-bone IK for a leg: hip → knee → ankle.
//!
//! Given the hip joint H, the ankle target A, the bone lengths l₁ (thigh) and l₂ (shin)
//! and a pole direction p (where the knee should point: the foot's forward direction),
//! the knee K lies in the plane through H and A that contains p. With d = |A − H|
//! (clamped to what the legs reach), u = (A − H)/d and w the part of p orthogonal to u,
//! the law of cosines gives the angle α at the hip between u and the thigh,
//! `cos α = (l₁² + d² − l₂²) / (2·l₁·d)`, and `K = H + l₁·(cos α·u + sin α·w)`.
//!
//! The bones' world rotations are then built from axes. Both bones point along −y in the
//! rest pose with +z forward, so each bone's frame has y = −(bone direction), x = the
//! knee's hinge axis n = (−u) × w (the normal of the leg's plane, +x for a straight leg
//! with the knee forward), and z = x × y. Thigh and shin share the hinge axis, so the
//! knee's local rotation is a pure flexion about x: a hinge, as a knee should be.

use glam::{DMat3, DQuat, DVec3};

/// World rotations of the thigh and the shin that put the ankle at `target` (or as near
/// as the legs reach) with the knee towards `pole`.
pub(crate) fn two_bone(hip: DVec3, target: DVec3, pole: DVec3, l1: f64, l2: f64) -> (DQuat, DQuat) {
    let to_target = target - hip;
    let u = to_target.normalize_or(DVec3::NEG_Y);
    let d = to_target.length().clamp((l1 - l2).abs() + 1e-6, (l1 + l2) * (1.0 - 1e-9));
    let w = (pole - u * pole.dot(u)).normalize_or(DVec3::Z);
    let cos_alpha = ((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d)).clamp(-1.0, 1.0);
    let sin_alpha = (1.0 - cos_alpha * cos_alpha).sqrt();
    let knee = hip + l1 * (cos_alpha * u + sin_alpha * w);
    let ankle = hip + u * d;
    let hinge = (-u).cross(w).normalize();
    (bone_rotation(hinge, (knee - hip).normalize()), bone_rotation(hinge, (ankle - knee).normalize()))
}

/// The rotation that takes the rest bone (−y) to `dir` and +x to `hinge` (which must be
/// orthogonal to `dir`).
fn bone_rotation(hinge: DVec3, dir: DVec3) -> DQuat {
    let y = -dir;
    let z = hinge.cross(y);
    DQuat::from_mat3(&DMat3::from_cols(hinge, y, z)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reaches_the_target_with_the_knee_forward() {
        let hip = DVec3::new(0.1, 0.9, 0.0);
        for target in [DVec3::new(0.05, 0.2, 0.3), DVec3::new(0.1, 0.3, -0.2), DVec3::new(0.12, 0.2, 0.0)] {
            let (thigh, shin) = two_bone(hip, target, DVec3::Z, 0.42, 0.42);
            let knee = hip + thigh * DVec3::new(0.0, -0.42, 0.0);
            let ankle = knee + shin * DVec3::new(0.0, -0.42, 0.0);
            assert!((ankle - target).length() < 1e-9);
            let mid = (hip + target) * 0.5;
            assert!(knee.z > mid.z, "knee bends forward");
            // A hinge: the knee's local rotation is about x only.
            let local = thigh.inverse() * shin;
            assert!(local.y.abs() < 1e-9 && local.z.abs() < 1e-9);
            assert!(local.x * local.w >= 0.0, "flexion is positive about x");
        }
    }

    #[test]
    fn out_of_reach_gives_a_straight_leg() {
        let (thigh, shin) = two_bone(DVec3::ZERO, DVec3::new(0.0, -2.0, 0.0), DVec3::Z, 0.4, 0.4);
        assert!(mps_model::rotation::angle_between(thigh, shin) < 1e-3);
    }
}
