//! Foot locking: planted feet stay put (beyond the paper).
//!
//! Bending a primitive onto a route and smoothing its junctions make planted feet slide.
//! A foot is planted where the source clip says so (the library's contact bits: the
//! contact rule of docs/CLI.md#metrics applied to each captured clip) or where that rule,
//! applied to the assembled motion itself, finds it in contact, in runs of at least
//! [`MIN_CONTACT_S`]. [`locked_path`] turns each foot's contact point
//! (toe, else foot joint) into a ground path that is continuous by construction:
//!
//! - when a run of planted frames begins, the foot is *anchored* where it is shown, once
//!   the captured foot has settled where the run is the source clip's own contact
//!   ([`SETTLE_SPEED_LEGS_PER_S`]: until then it follows the source, so a heel strike's
//!   glide ends where the source's does), and held there while the run lasts, whatever
//!   the source does under it (a junction that moves the source foot a few centimetres is
//!   absorbed);
//! - if holding would pull the foot further than `hold` from where the source puts it
//!   (the plan repeats a stance, or a junction moves the foot a long way), the anchor is
//!   *dragged* towards the source at a speed rising smoothly from zero at `hold` to its
//!   cap at twice `hold`, instead of being let go at once;
//! - when the run ends the foot is *released*: it moves as the source's foot does, and
//!   the offset it had on its last planted frame fades out (cosine, as in
//!   inertialization) over the whole swing, until the frame before the next contact, and
//!   over at least `blend` frames, more when it is larger, so its speed relative to the
//!   source stays under a cap;
//! - a foot that is not held never moves faster than a cap (the fastest foot of the
//!   source clips): a junction between ill-matched poses would otherwise flick it; held
//!   back, it catches up with the source as soon as the source is slower than the cap.
//!
//! The leg is then bent to put the foot there by analytic two-bone IK ([`solve_leg`]):
//! with hip H, knee K, ankle A and the ankle's target T (the ankle moved by the same
//! vector as the contact point, so the foot keeps its orientation), lengths l₁ = |K − H|
//! and l₂ = |A − K|, and d = |T − H| brought softly within reach ([`soft_reach`]), the new
//! knee is K' = H + a·u + b·n with u = (T − H)/d, a = (l₁² − l₂² + d²)/(2d),
//! b = √(l₁² − a²), and n the knee's direction off the source's hip-to-ankle axis, swung
//! with that axis onto u: the knee keeps its bending plane relative to the leg. The hip joint's world rotation turns (K − H) onto (K' − H),
//! the knee's turns the ankle onto T, and the ankle's local rotation is recomputed so the
//! foot's world orientation is unchanged.

use mps_model::clip::{forward_kinematics_of, with_ancestors};
use mps_model::route::DVec2;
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

/// A leg to lock, with its contact bits and how fast the captured foot moves.
#[derive(Debug, Clone)]
pub struct LegTrack {
    /// The leg.
    pub leg: Leg,
    /// Per frame, the source clip's contact bit.
    pub planted: Vec<bool>,
    /// Per frame, the contact point's ground speed in the frame's own source clip, m/s.
    pub source_speed_m_per_s: Vec<f64>,
}

/// How far a held foot may be from where the source puts it before its anchor is
/// dragged, in leg lengths (thigh plus shin).
pub const HOLD_LEGS: f64 = 0.25;

/// The fastest a dragged anchor moves, leg lengths per second.
pub const DRAG_SPEED_LEGS_PER_S: f64 = 2.0;

/// The mean speed, relative to the source, of a foot being released, leg lengths per
/// second at most (a release takes longer when the foot has further to go).
pub const RELEASE_SPEED_LEGS_PER_S: f64 = 1.0;

/// The fastest the captured foot may move on the frame a run of the source clip's own
/// contact bits is anchored, leg lengths per second. A heel strike's toe comes down low
/// while still moving (Bandai's `walk_elderly`: 2.6 m/s for three frames, then 20–25 cm
/// more before it stops); anchored on its first low frame, every stance was held 12–30 cm
/// behind where the source puts it, the knee turned 0.12 rad at the release, and on a
/// 40 m line 924 of 3,202 foot-frames were held over 15 cm off the source. Such a run
/// follows the source until the captured foot settles and is anchored there (and one
/// that never settles is not held). Runs found by the height rule on the assembled motion
/// alone are anchored at once, as before: the CMU clips' floors rise from step to step,
/// so there the rule finds swing feet passing low that the clips' own bits do not mark,
/// and following them made the CMU walks' radius-1.5 circle skate 1.40× the sources'
/// instead of 0.18×. At 0.5 leg/s the Bandai walks' circle skated 1.09× instead of 0.59×
/// (docs/DECISIONS.md, "Foot lock: anchored where the foot settles").
pub const SETTLE_SPEED_LEGS_PER_S: f64 = 1.0;

/// The shortest time a release takes, seconds, whatever `blend` asks: the foot leaves
/// the ground as the knee flexes fastest (toe-off), and an offset faded out quicker than
/// this adds its own turn to the knee's. Measured on all 31 Bandai walks, four routes: a
/// 0.1 s release made the sine's largest knee step 1.11× the sources' largest, 0.2 s
/// 1.05×, with foot skate unchanged (docs/DECISIONS.md, "Foot lock").
pub const MIN_RELEASE_S: f64 = 0.2;

/// The fraction of the leg's length at which IK starts to soften its reach.
pub const SOFT_REACH_FROM: f64 = 0.95;

/// The fraction of the leg's length IK never reaches beyond (a fully straight knee has no
/// bending plane and turns fast for tiny target moves).
pub const MAX_REACH: f64 = 0.999;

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

/// The shortest run of planted frames that is held, seconds. Shorter runs are not
/// contacts but a junction's mismatch: a new primitive that starts on a planted frame
/// while the foot shown is still swinging (held, the foot stopped dead mid-swing for a
/// frame and then raced on).
pub const MIN_CONTACT_S: f64 = 0.1;

/// `planted` without its runs shorter than `min_frames`.
pub fn without_short_runs(planted: &[bool], min_frames: usize) -> Vec<bool> {
    let mut out = planted.to_vec();
    let mut f = 0;
    while f < out.len() {
        let start = f;
        while f < out.len() && planted[f] {
            f += 1;
        }
        if f - start < min_frames {
            out[start..f].fill(false);
        }
        f = f.max(start + 1);
    }
    out
}

/// The knobs of [`locked_path`], in metres and frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LockParams {
    /// Distance from the source's foot beyond which the anchor is dragged, metres.
    pub hold_m: f64,
    /// The fastest the anchor is dragged, metres per frame.
    pub drag_m_per_frame: f64,
    /// The mean speed of a release relative to the source, at most, metres per frame.
    pub release_m_per_frame: f64,
    /// The fewest frames a release takes.
    pub min_release_frames: usize,
    /// The longest step of a foot that is not held, metres per frame (a junction between
    /// ill-matched poses would otherwise flick the swinging foot faster than any foot
    /// of the source clips moves).
    pub max_step_m: f64,
}

impl LockParams {
    /// The defaults for a leg of `leg_m` at `fps`, with releases of at least `blend`
    /// frames (and at least [`MIN_RELEASE_S`]) and feet no faster than `max_speed_m_per_s`.
    pub fn for_leg(leg_m: f64, fps: f64, blend: usize, max_speed_m_per_s: f64) -> LockParams {
        LockParams {
            hold_m: HOLD_LEGS * leg_m,
            drag_m_per_frame: DRAG_SPEED_LEGS_PER_S * leg_m / fps,
            release_m_per_frame: RELEASE_SPEED_LEGS_PER_S * leg_m / fps,
            min_release_frames: blend.max((MIN_RELEASE_S * fps).ceil() as usize).max(1),
            max_step_m: max_speed_m_per_s / fps,
        }
    }
}

/// A release in progress: the offset `offset` from the source, held on the last planted
/// frame, fades out (cosine) over `frames` frames from frame `start`.
#[derive(Debug, Clone, Copy)]
struct Release {
    offset: DVec2,
    start: usize,
    frames: usize,
}

impl Release {
    /// Where the foot is shown at frame `f` when the source has it at `source`, and whether
    /// the release is over.
    fn at(&self, f: usize, source: DVec2) -> (DVec2, bool) {
        let k = f + 1 - self.start;
        if k > self.frames {
            return (source, true);
        }
        let e = 0.5 - 0.5 * (std::f64::consts::PI * k as f64 / (self.frames + 1) as f64).cos();
        (source + self.offset * (1.0 - e), false)
    }
}

/// The ground path of one foot's contact point with its planted runs held (see the module
/// docs): `source[f]` is where the source motion puts it, `planted[f]` its contact bit,
/// `settled[f]` whether the captured foot has stopped ([`SETTLE_SPEED_LEGS_PER_S`]).
pub fn locked_path(source: &[DVec2], planted: &[bool], settled: &[bool], p: &LockParams) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(source.len());
    let mut anchor: Option<DVec2> = None;
    let mut release: Option<Release> = None;
    // Per frame, the next frame (from it on) that is planted, or the motion's length.
    let mut next_down = vec![source.len(); source.len() + 1];
    for f in (0..source.len()).rev() {
        next_down[f] = if planted[f] { f } else { next_down[f + 1] };
    }
    for (f, ((&s, &down), &still)) in source.iter().zip(planted).zip(settled).enumerate() {
        if !down {
            if let Some(a) = anchor.take() {
                // The foot leaves the ground moving as the source's does, displaced by the
                // offset it had on its last planted frame, which then fades out.
                let offset = a - source[f - 1];
                let far = offset.length() / p.release_m_per_frame.max(1e-9);
                // Spread over the swing (a release of the shortest length added its
                // speed where the knee already flexes fastest), ending on the source as
                // the next contact begins.
                let swing = next_down[f] - f;
                let frames = p.min_release_frames.max(far.ceil().min(1e6) as usize).max(swing.saturating_sub(1));
                release = Some(Release { offset, start: f, frames });
            }
        }
        // Where the foot is shown when it is not held: on the source, or part-way through
        // a release, and never further from the previous frame than the speed cap allows.
        let (wanted, released) = release.map_or((s, true), |r| r.at(f, s));
        let free = match out.last() {
            Some(&last) => {
                let step = wanted - last;
                let len = step.length();
                if len > p.max_step_m {
                    last + step * (p.max_step_m / len)
                } else {
                    wanted
                }
            }
            None => wanted,
        };
        if released {
            release = None;
        }
        // A run is anchored once the captured foot has settled.
        if down && (anchor.is_some() || still) {
            // Anchored where the foot is shown when the run begins.
            let a = anchor.unwrap_or_else(|| {
                release = None;
                free
            });
            let gap = s - a;
            let d = gap.length();
            let speed = p.drag_m_per_frame * ((d - p.hold_m) / p.hold_m.max(1e-9)).clamp(0.0, 1.0);
            let a = if d > 1e-12 { a + gap * (speed.min(d) / d) } else { a };
            anchor = Some(a);
            out.push(a);
        } else {
            out.push(free);
        }
    }
    out
}

/// A hip-to-ankle distance `d_m` brought within reach: unchanged up to `from_m`, then
/// approaching `limit_m` exponentially with a continuous slope, so a target moving past
/// the reach limit moves the leg smoothly instead of snapping it straight.
pub fn soft_reach(d_m: f64, from_m: f64, limit_m: f64) -> f64 {
    if d_m <= from_m {
        return d_m;
    }
    let width = limit_m - from_m;
    if width <= 1e-12 {
        return from_m;
    }
    from_m + width * (1.0 - (-(d_m - from_m) / width).exp())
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
/// plane of its own, so then the knee is pulled towards it (knees bend forward), which
/// keeps the plane from spinning from one frame to the next.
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
    // Softened where the source leg is not already straighter than that: a target at the
    // source's own ankle leaves the leg as it is.
    let own = (a - h).length();
    let limit = (MAX_REACH * (l1 + l2)).max(own);
    let from = (SOFT_REACH_FROM * (l1 + l2)).max(own);
    let d = soft_reach(to_target.length(), from, limit).max((l1 - l2).abs() + 1e-6);
    let u = to_target.normalize_or_zero();
    if u == DVec3::ZERO {
        return;
    }
    // The bending plane is the source leg's own: the knee's offset from the source's
    // hip-to-ankle axis, carried rigidly as that axis swings onto the target. (Measured
    // against the new axis instead, a knee behind a target moved far forward lands on the
    // other side of it, and the knee flips backwards.)
    let own_u = (a - h).normalize_or_zero();
    let swing = arc(own_u, u);
    let perpendicular = |v: DVec3| v - own_u * v.dot(own_u);
    let bend = perpendicular(k - h);
    let ahead = perpendicular(forward);
    // A nearly straight source leg has hardly a bending plane of its own: its knee is
    // pulled towards the facing (knees bend forward), the more the further IK moves the
    // ankle, so the plane cannot spin from one frame to the next and a target at the
    // source's own ankle still leaves the leg exactly as it is.
    let moved = ((target - a).length() / (0.05 * (l1 + l2))).min(1.0);
    let pull = (0.05 * l1 - bend.length()).max(0.0) * moved;
    let n = if ahead.length() > 1e-6 { bend + ahead.normalize() * pull } else { bend };
    let n = swing * n;
    let n = n - u * n.dot(u);
    let n = if n.length() > 1e-9 { n.normalize() } else { u.any_orthonormal_vector() };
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

/// Locks both feet over a whole motion (frames × joints arrays, frame-major) at `fps`.
///
/// `forward[f]` is the body's facing at frame f, on the ground; releases take at least
/// `blend` frames; a foot that is not held never moves faster than `max_speed_m_per_s`
/// on the ground.
#[allow(clippy::too_many_arguments)]
pub fn lock_feet(
    sk: &Skeleton,
    legs: &[LegTrack],
    translations: &[DVec3],
    rotations: &mut [DQuat],
    forward: &[DVec3],
    fps: f64,
    blend: usize,
    max_speed_m_per_s: f64,
) {
    let nj = sk.len();
    let frames = rotations.len() / nj;
    let mut world = Vec::with_capacity(nj);
    // Only the legs' joints and what they hang from are read.
    let contacts: Vec<usize> = legs.iter().map(|l| l.leg.contact).collect();
    let needed = with_ancestors(sk, &contacts);
    let fk =
        |t: &[DVec3], r: &[DQuat], world: &mut Vec<(DQuat, DVec3)>| forward_kinematics_of(sk, t, r, &needed, world);
    // Each contact point's ground path before any locking, and the leg's length.
    let mut paths: Vec<Vec<DVec2>> = vec![Vec::with_capacity(frames); legs.len()];
    let mut heights: Vec<Vec<f64>> = vec![Vec::with_capacity(frames); legs.len()];
    let mut leg_m = vec![0.0_f64; legs.len()];
    for f in 0..frames {
        fk(&translations[f * nj..(f + 1) * nj], &rotations[f * nj..(f + 1) * nj], &mut world);
        for (li, LegTrack { leg, .. }) in legs.iter().enumerate() {
            let c = world[leg.contact].1;
            paths[li].push(DVec2::new(c.x, c.z));
            heights[li].push(c.y);
            leg_m[li] = leg_m[li].max(leg_length(&world, *leg));
        }
    }
    let locked: Vec<Vec<DVec2>> = legs
        .iter()
        .enumerate()
        .map(|(li, track)| {
            // Planted where the source clip says so, and where the foot is in contact by
            // The rule of docs/CLI.md#metrics over this motion itself: clips whose floors lie at different
            // heights (CMU's rise by centimetres per step) put this motion's ground level
            // elsewhere than each clip's own, and a low foot that slides is skating.
            let own = mps_model::contact::planted(&heights[li]);
            let planted: Vec<bool> = track.planted.iter().zip(&own).map(|(a, b)| *a || *b).collect();
            let min_frames = ((MIN_CONTACT_S * fps).ceil() as usize).max(2);
            let planted = without_short_runs(&planted, min_frames);
            let settle = SETTLE_SPEED_LEGS_PER_S * leg_m[li];
            let settled: Vec<bool> =
                track.source_speed_m_per_s.iter().zip(&track.planted).map(|(&v, &bit)| !bit || v <= settle).collect();
            let params = LockParams::for_leg(leg_m[li], fps, blend, max_speed_m_per_s);
            locked_path(&paths[li], &planted, &settled, &params)
        })
        .collect();
    for f in 0..frames {
        for (li, LegTrack { leg, .. }) in legs.iter().enumerate() {
            let shift = locked[li][f] - paths[li][f];
            if shift.length() < 1e-6 {
                continue;
            }
            fk(&translations[f * nj..(f + 1) * nj], &rotations[f * nj..(f + 1) * nj], &mut world);
            // The ankle moves with the contact point; its height stays the frame's own.
            let target = world[leg.ankle].1 + DVec3::new(shift.x, 0.0, shift.y);
            solve_leg(sk, *leg, &world, &mut rotations[f * nj..(f + 1) * nj], target, forward[f]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::clip::forward_kinematics;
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

    fn params() -> LockParams {
        LockParams {
            hold_m: 0.2,
            drag_m_per_frame: 0.05,
            release_m_per_frame: 0.02,
            min_release_frames: 3,
            max_step_m: f64::INFINITY,
        }
    }

    /// Settled where the source moved at most `step` since the previous frame.
    fn settled_below(source: &[DVec2], step: f64) -> Vec<bool> {
        (0..source.len()).map(|f| f == 0 || (source[f] - source[f - 1]).length() <= step).collect()
    }

    #[test]
    fn a_run_that_begins_while_the_foot_glides_is_anchored_where_it_settles() {
        // A heel strike: planted from frame 4 while the foot still moves 3 cm a frame; it
        // stops at 0.18 m on frame 6.
        let source: Vec<DVec2> = (0..20).map(|f: usize| DVec2::new(0.0, 0.03 * f.min(6) as f64)).collect();
        let planted: Vec<bool> = (0..20).map(|f| f >= 4).collect();
        let out = locked_path(&source, &planted, &settled_below(&source, 0.02), &params());
        assert_eq!(&out[..7], &source[..7], "follows the glide");
        assert!(out[7..].iter().all(|p| *p == source[6]), "held where it stopped: {out:?}");
    }

    #[test]
    fn a_run_that_never_settles_is_not_held() {
        // A swing foot passing low: planted by the height rule, moving 0.1 m per frame.
        let source: Vec<DVec2> = (0..20).map(|f| DVec2::new(0.0, 0.1 * f as f64)).collect();
        let planted: Vec<bool> = (0..20).map(|f| (8..13).contains(&f)).collect();
        assert_eq!(locked_path(&source, &planted, &settled_below(&source, 0.02), &params()), source);
    }

    #[test]
    fn a_held_foot_absorbs_a_small_junction_jump() {
        let source: Vec<DVec2> = (0..20).map(|f| DVec2::new(if f < 10 { 0.0 } else { 0.1 }, 0.0)).collect();
        let out = locked_path(&source, &[true; 20], &[true; 20], &params());
        assert!(out.iter().all(|p| *p == DVec2::ZERO), "{out:?}");
    }

    #[test]
    fn regression_a_stance_repeated_while_the_body_walks_on_never_makes_the_foot_jump() {
        // A plan that loops a stance primitive: the source foot stands still for 9 frames,
        // then jumps 0.25 m ahead, six times over, planted throughout; then it swings.
        let mut source = Vec::new();
        for lap in 0..6 {
            source.extend((0..9).map(|_| DVec2::new(0.0, 0.25 * lap as f64)));
        }
        let last = source[source.len() - 1];
        source.extend((1..=20).map(|k| last + DVec2::new(0.0, 0.1 * k as f64)));
        let planted: Vec<bool> = (0..source.len()).map(|f| f < 54).collect();
        let p = params();
        let out = locked_path(&source, &planted, &vec![true; source.len()], &p);
        for f in 1..54 {
            let step = (out[f] - out[f - 1]).length();
            assert!(step <= p.drag_m_per_frame + 1e-12, "frame {f}: planted foot moved {step} m");
        }
        // The release: the offset from the source shrinks no faster than the cosine ease
        // at its cap allows, and ends on the source.
        let peak = std::f64::consts::FRAC_PI_2 * p.release_m_per_frame;
        for f in 54..source.len() {
            let change = ((out[f] - source[f]) - (out[f - 1] - source[f - 1])).length();
            assert!(change <= peak + 1e-9, "frame {f}: offset changed by {change}");
        }
        assert_eq!(out[source.len() - 1], source[source.len() - 1]);
        assert!((out[53] - source[53]).length() > p.hold_m, "the anchor lags behind the walking body");
    }

    #[test]
    fn release_lasts_the_swing_and_longer_from_further() {
        // Frames of the swing (after the run that ends at frame 10, before the next
        // contact at `next`) in which the foot is off the source, and the foot where the
        // next contact begins.
        let run = |gap: f64, next: usize| {
            let source: Vec<DVec2> =
                (0..40).map(|f| DVec2::new(0.0, if f < 10 { 0.0 } else { gap + 0.01 * (f as f64 - 10.0) })).collect();
            let planted: Vec<bool> = (0..40).map(|f| f < 11 || f >= next).collect();
            let out = locked_path(&source, &planted, &[true; 40], &params());
            assert!(out[..11].iter().all(|p| *p == DVec2::ZERO));
            ((11..next).filter(|&f| out[f] != source[f]).count(), (out[next.min(39)] - source[next.min(39)]).length())
        };
        let (off, at_contact) = run(0.01, 20);
        assert_eq!(off, 8, "faded over the swing's nine frames, on the source on its last");
        assert!(at_contact < 1e-12, "the next contact is anchored on the source: {at_contact}");
        assert_eq!(run(0.01, 40).0, 28, "the last release lasts to the motion's end");
        // 19 cm at 2 cm per frame needs 10 frames: longer than this swing, so the next
        // contact begins part-way through the release.
        let (off, at_contact) = run(0.19, 20);
        assert_eq!(off, 9);
        assert!(at_contact > 0.0);
    }

    #[test]
    fn a_new_run_starts_where_the_released_foot_is_shown() {
        let source: Vec<DVec2> = (0..30).map(|f| DVec2::new(0.0, if f < 5 { 0.0 } else { 0.15 })).collect();
        let planted: Vec<bool> = (0..30).map(|f| !(8..11).contains(&f)).collect();
        let out = locked_path(&source, &planted, &[true; 30], &params());
        for f in 1..30 {
            assert!((out[f] - out[f - 1]).length() < 0.05, "frame {f}: {:?} → {:?}", out[f - 1], out[f]);
        }
    }

    #[test]
    fn a_swinging_foot_flicked_by_a_junction_moves_no_faster_than_the_cap() {
        // A swing at 0.1 m per frame with a 0.3 m jump at frame 10, never planted: the
        // foot is held to the cap (0.12 m per frame), falls behind, and catches up.
        let source: Vec<DVec2> =
            (0..40).map(|f| DVec2::new(0.0, 0.1 * f.min(20) as f64 + if f >= 10 { 0.3 } else { 0.0 })).collect();
        let p = LockParams { max_step_m: 0.12, ..params() };
        let out = locked_path(&source, &[false; 40], &[true; 40], &p);
        assert!(out.windows(2).all(|w| (w[1] - w[0]).length() <= 0.12 + 1e-12), "{out:?}");
        assert_eq!(&out[..10], &source[..10]);
        assert!(out[10] != source[10]);
        assert_eq!(out[39], source[39], "caught up");
    }

    #[test]
    fn runs_too_short_to_be_contacts_are_not_held() {
        let planted = [true, true, false, true, false, false, true, true, true, false, true, true];
        let kept = without_short_runs(&planted, 3);
        assert_eq!(kept, [false, false, false, false, false, false, true, true, true, false, false, false]);
    }

    #[test]
    fn soft_reach_is_continuous_monotonic_and_bounded() {
        let (from, limit) = (0.9, 0.95);
        let mut last = 0.0;
        for k in 0..=2000 {
            let d = k as f64 * 0.001;
            let r = soft_reach(d, from, limit);
            assert!(r >= last && r < limit + 1e-12 && r - last <= 0.001 + 1e-12, "{d}: {r}");
            last = r;
        }
        assert_eq!(soft_reach(0.5, from, limit), 0.5);
    }

    #[test]
    fn ik_never_jumps_when_the_target_crosses_the_reach_limit() {
        // The target walks from well within reach to 1.3 leg lengths away in 5 mm steps;
        // the hip and knee rotations must follow smoothly (a hard clamp snaps the knee
        // straight over the last centimetre: 0.28 rad in two steps).
        let sk = leg_skeleton();
        let t: Vec<DVec3> = sk.joints().iter().map(|j| j.offset).collect();
        let leg = leg_of(&sk, 4).unwrap();
        let mut source = vec![DQuat::IDENTITY; 5];
        source[1] = DQuat::from_rotation_x(0.3);
        source[2] = DQuat::from_rotation_x(-0.6);
        let mut world = Vec::new();
        forward_kinematics(&sk, &t, &source, &mut world);
        let hip = world[1].1;
        let dir = DVec3::new(0.0, -0.9, 0.45).normalize();
        let mut last: Option<Vec<DQuat>> = None;
        let mut worst: f64 = 0.0;
        for k in 0..240 {
            let target = hip + dir * (0.6 + 0.005 * k as f64);
            let mut r = source.clone();
            solve_leg(&sk, leg, &world, &mut r, target, DVec3::Z);
            assert!(r.iter().all(|q| q.is_finite()));
            if let Some(prev) = &last {
                for j in 1..4 {
                    worst = worst.max(mps_model::rotation::angle_between(prev[j], r[j]));
                }
            }
            last = Some(r);
        }
        assert!(worst < 0.05, "largest change between steps {worst} rad");
    }

    #[test]
    fn regression_a_target_far_ahead_of_the_ankle_does_not_flip_the_knee() {
        // The knee bends forward; a target 0.3 m ahead of the ankle puts the new hip-to-
        // target axis in front of the old knee. The knee must still point forward.
        let sk = leg_skeleton();
        let t: Vec<DVec3> = sk.joints().iter().map(|j| j.offset).collect();
        let mut r = vec![DQuat::IDENTITY; 5];
        r[1] = DQuat::from_rotation_x(-0.3); // thigh forward
        r[2] = DQuat::from_rotation_x(0.6); // shin back
        let mut world = Vec::new();
        forward_kinematics(&sk, &t, &r, &mut world);
        assert!(world[2].1.z > world[1].1.z + 0.1, "the knee starts ahead");
        let target = world[3].1 + DVec3::new(0.0, 0.0, 0.3);
        solve_leg(&sk, leg_of(&sk, 4).unwrap(), &world, &mut r, target, DVec3::Z);
        forward_kinematics(&sk, &t, &r, &mut world);
        let (h, k, a) = (world[1].1, world[2].1, world[3].1);
        let axis = (a - h).normalize();
        let off = (k - h) - axis * (k - h).dot(axis);
        assert!(off.z > 0.02, "the knee bends backwards: {off:?}");
        assert!((a - target).length() < 0.03, "softly within reach: {a:?} vs {target:?}");
    }

    #[test]
    fn ik_to_the_source_ankle_leaves_a_straight_leg_as_it_is() {
        let sk = leg_skeleton();
        let t: Vec<DVec3> = sk.joints().iter().map(|j| j.offset).collect();
        let mut r = vec![DQuat::IDENTITY; 5];
        r[2] = DQuat::from_rotation_x(0.03); // straighter than SOFT_REACH_FROM
        let before = r.clone();
        let mut world = Vec::new();
        forward_kinematics(&sk, &t, &r, &mut world);
        solve_leg(&sk, leg_of(&sk, 4).unwrap(), &world, &mut r, world[3].1, DVec3::Z);
        for j in 1..4 {
            assert!(mps_model::rotation::angle_between(before[j], r[j]) < 1e-6, "joint {j}");
        }
    }
}
