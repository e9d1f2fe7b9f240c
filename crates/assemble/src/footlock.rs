//! Foot locking: planted feet stay put (beyond the paper).
//!
//! Bending a primitive onto a route and smoothing its junctions make planted feet slide.
//! The source clips say when each foot is planted (the library's contact bits, SPEC §5's
//! rule applied to each captured clip). For each run of consecutive output frames in
//! which a foot is planted, its contact point (toe, else foot joint) is held at the
//! ground position it had on the run's first frame; `blend` frames before and after the
//! run ease in and out of the lock (weights rising and falling linearly), so the foot
//! never pops. The leg is then bent to put the foot there by analytic two-bone IK:
//!
//! With hip H, knee K, ankle A and the ankle's target T (the ankle moved by the same
//! vector as the contact point, so the foot keeps its orientation), lengths l₁ = |K − H|
//! and l₂ = |A − K|, and d = |T − H| clamped to what the leg can reach, the new knee is
//! K' = H + a·u + b·n with u = (T − H)/d, a = (l₁² − l₂² + d²)/(2d), b = √(l₁² − a²),
//! and n the unit part of (K − H) perpendicular to u: the knee stays in its current
//! bending plane. The hip joint's world rotation turns (K − H) onto (K' − H), the knee's
//! turns the ankle onto T, and the ankle's local rotation is recomputed so the foot's
//! world orientation is unchanged.

use mps_model::clip::forward_kinematics;
use mps_model::{DQuat, DVec3, Skeleton};

/// A leg: the joints from hip to the contact point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Leg {
    /// The joint at the hip (its rotation places the knee).
    pub hip: usize,
    /// The knee.
    pub knee: usize,
    /// The ankle.
    pub ankle: usize,
    /// The contact point (the toe joint, or the ankle itself).
    pub contact: usize,
}

/// The most a lock may shift a foot, in leg lengths (thigh plus shin).
pub const MAX_LOCK_SHIFT_LEGS: f64 = 0.25;

fn leg_length(world: &[(DQuat, DVec3)], leg: Leg) -> f64 {
    (world[leg.knee].1 - world[leg.hip].1).length() + (world[leg.ankle].1 - world[leg.knee].1).length()
}

/// The leg above a contact point: its ancestors. For a toe joint the ankle is its parent;
/// a foot joint with no toe below it is its own ankle. `None` if the chain is too short.
pub fn leg_of(sk: &Skeleton, contact: usize) -> Option<Leg> {
    let parent = |j: usize| sk.joints()[j].parent;
    let has_children = sk.children(contact).next().is_some();
    let ankle = if has_children { contact } else { parent(contact)? };
    let knee = parent(ankle)?;
    let hip = parent(knee)?;
    Some(Leg { hip, knee, ankle, contact })
}

/// The lock weight of each frame for one foot's contact flags, and the frame whose
/// position anchors it (`None` where the weight is zero).
pub fn lock_schedule(planted: &[bool], blend: usize) -> Vec<(f64, Option<usize>)> {
    let n = planted.len();
    let mut out = vec![(0.0, None); n];
    let mut f = 0;
    while f < n {
        if !planted[f] {
            f += 1;
            continue;
        }
        let start = f;
        while f < n && planted[f] {
            f += 1;
        }
        let end = f; // exclusive
        for slot in out.iter_mut().take(end).skip(start) {
            *slot = (1.0, Some(start));
        }
        for k in 1..=blend {
            // A smooth (cosine) ease: no sudden change of speed where the lock starts.
            let w = 0.5 + 0.5 * (std::f64::consts::PI * k as f64 / (blend + 1) as f64).cos();
            if start >= k && out[start - k].0 < w {
                out[start - k] = (w, Some(start));
            }
            if end + k - 1 < n && out[end + k - 1].0 < w {
                out[end + k - 1] = (w, Some(start));
            }
        }
    }
    out
}

/// The rotation taking direction `from` onto direction `to` (shortest arc).
fn arc(from: DVec3, to: DVec3) -> DQuat {
    let (a, b) = (from.normalize_or_zero(), to.normalize_or_zero());
    if a == DVec3::ZERO || b == DVec3::ZERO {
        return DQuat::IDENTITY;
    }
    DQuat::from_rotation_arc(a, b)
}

/// Moves the leg so the ankle reaches `target` (as far as the leg allows), editing the
/// local rotations of hip, knee and ankle. `world` holds the frame's world transforms and
/// is left stale.
///
/// `forward` is the body's facing on the ground: a nearly straight leg has no bending
/// plane of its own, so then the knee bends towards it (knees bend forward), which keeps
/// the plane from spinning from one frame to the next.
pub fn solve_leg(
    sk: &Skeleton,
    leg: Leg,
    world: &[(DQuat, DVec3)],
    rotations: &mut [DQuat],
    target: DVec3,
    forward: DVec3,
) {
    let (h, k, a) = (world[leg.hip].1, world[leg.knee].1, world[leg.ankle].1);
    let (l1, l2) = ((k - h).length(), (a - k).length());
    if l1 < 1e-6 || l2 < 1e-6 {
        return;
    }
    let to_target = target - h;
    let d = to_target.length().clamp((l1 - l2).abs() + 1e-6, l1 + l2 - 1e-6);
    let u = to_target.normalize_or_zero();
    if u == DVec3::ZERO {
        return;
    }
    let perpendicular = |v: DVec3| v - u * v.dot(u);
    let bend = perpendicular(k - h);
    let ahead = perpendicular(forward);
    let n = if bend.length() > 0.05 * l1 {
        bend.normalize()
    } else if ahead.length() > 1e-6 {
        // Nearly straight: blend the weak bend with the forward direction.
        (bend + ahead.normalize() * (0.05 * l1 - bend.length())).normalize_or_zero()
    } else {
        u.any_orthonormal_vector()
    };
    if n == DVec3::ZERO {
        return;
    }
    let along = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
    let up = (l1 * l1 - along * along).max(0.0).sqrt();
    let k_new = h + u * along + n * up;
    let t_new = h + u * d;
    // Hip: turn the thigh onto the new knee.
    let r1 = arc(k - h, k_new - h);
    let q_hip = r1 * world[leg.hip].0;
    // Knee: after the hip's turn the ankle is at k_new + r1·(a − k); turn it onto t_new.
    let a1 = k_new + r1 * (a - k);
    let r2 = arc(a1 - k_new, t_new - k_new);
    let q_knee = r2 * r1 * world[leg.knee].0;
    let parent_of_hip = sk.joints()[leg.hip].parent.map_or(DQuat::IDENTITY, |p| world[p].0);
    rotations[leg.hip] = (parent_of_hip.inverse() * q_hip).normalize();
    rotations[leg.knee] = (q_hip.inverse() * q_knee).normalize();
    // The ankle keeps its world orientation.
    rotations[leg.ankle] = (q_knee.inverse() * world[leg.ankle].0).normalize();
}

/// Locks both feet over a whole motion (frames × joints arrays, frame-major).
///
/// `forward[f]` is the body's facing at frame f, on the ground.
pub fn lock_feet(
    sk: &Skeleton,
    legs: &[(Leg, Vec<bool>)],
    translations: &[DVec3],
    rotations: &mut [DQuat],
    forward: &[DVec3],
    blend: usize,
) {
    let nj = sk.len();
    let frames = rotations.len() / nj;
    let mut world = Vec::with_capacity(nj);
    // The anchor of each run: the contact point's ground position on its first frame,
    // before any locking.
    let mut anchors: Vec<Vec<Option<DVec3>>> = vec![vec![None; frames]; legs.len()];
    for f in 0..frames {
        forward_kinematics(sk, &translations[f * nj..(f + 1) * nj], &rotations[f * nj..(f + 1) * nj], &mut world);
        for (li, (leg, _)) in legs.iter().enumerate() {
            anchors[li][f] = Some(world[leg.contact].1);
        }
    }
    let schedules: Vec<_> = legs.iter().map(|(_, planted)| lock_schedule(planted, blend)).collect();
    for f in 0..frames {
        for (li, (leg, _)) in legs.iter().enumerate() {
            let (w, anchor_frame) = schedules[li][f];
            let Some(af) = anchor_frame else { continue };
            let Some(anchor) = anchors[li][af] else { continue };
            forward_kinematics(sk, &translations[f * nj..(f + 1) * nj], &rotations[f * nj..(f + 1) * nj], &mut world);
            let contact = world[leg.contact].1;
            // Hold the ground position; the height stays the frame's own (the foot rolls).
            let locked = DVec3::new(anchor.x, contact.y, anchor.z);
            let mut delta = (locked - contact) * w;
            // A foot that would have to be dragged further than a fraction of the leg is
            // let go gradually instead (the lock must not tear the leg to full stretch).
            let reach = MAX_LOCK_SHIFT_LEGS * leg_length(&world, *leg);
            if delta.length() > reach {
                delta *= reach / delta.length();
            }
            if delta.length() < 1e-6 {
                continue;
            }
            let target = world[leg.ankle].1 + delta;
            solve_leg(sk, *leg, &world, &mut rotations[f * nj..(f + 1) * nj], target, forward[f]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::rotation::Axis;
    use mps_model::skeleton::{Channel, Joint};

    fn leg_skeleton() -> Skeleton {
        let j = |name: &str, parent: Option<usize>, y: f64, z: f64| Joint {
            name: name.into(),
            parent,
            offset: DVec3::new(0.0, y, z),
            channels: vec![Channel::Rotation(Axis::X)],
            end_site: None,
        };
        Skeleton::new(vec![
            j("Hips", None, 1.0, 0.0),
            j("UpLeg", Some(0), -0.1, 0.0),
            j("Leg", Some(1), -0.45, 0.0),
            j("Foot", Some(2), -0.45, 0.0),
            j("Toe", Some(3), -0.05, 0.12),
        ])
        .unwrap()
    }

    #[test]
    fn ik_reaches_a_reachable_target_and_keeps_the_foot_orientation() {
        let sk = leg_skeleton();
        let t: Vec<DVec3> = sk.joints().iter().map(|j| j.offset).collect();
        let mut r = vec![DQuat::IDENTITY; 5];
        r[2] = DQuat::from_rotation_x(-0.3); // a slightly bent knee
        let mut world = Vec::new();
        forward_kinematics(&sk, &t, &r, &mut world);
        let foot_q = world[3].0;
        let target = world[3].1 + DVec3::new(0.05, 0.08, 0.1);
        let leg = leg_of(&sk, 4).unwrap();
        assert_eq!(leg, Leg { hip: 1, knee: 2, ankle: 3, contact: 4 });
        solve_leg(&sk, leg, &world, &mut r, target, DVec3::Z);
        forward_kinematics(&sk, &t, &r, &mut world);
        assert!((world[3].1 - target).length() < 1e-9, "{:?} vs {target:?}", world[3].1);
        assert!(mps_model::rotation::angle_between(world[3].0, foot_q) < 1e-9);
    }

    #[test]
    fn schedule_ramps_in_and_out() {
        let planted = [false, false, false, true, true, true, false, false, false, false];
        let s = lock_schedule(&planted, 2);
        let w: Vec<f64> = s.iter().map(|x| x.0).collect();
        assert_eq!(&w[3..6], &[1.0, 1.0, 1.0]);
        assert!(w[2] > w[1] && w[1] > 0.0 && w[0] == 0.0);
        assert!(w[6] > w[7] && w[8] == 0.0);
        assert!(s.iter().filter(|x| x.0 > 0.0).all(|x| x.1 == Some(3)));
    }
}
