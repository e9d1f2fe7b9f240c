//! Sampling a clip into the world trajectories the metrics need.
//!
//! One forward-kinematics pass over the frames records the world position and rotation
//! of the candidate root joints and the world position of the two feet, in the clip's
//! units; they are scaled to metres once the scale is known.
//!
//! **Which joint is the root.** Root metrics should follow the body. Usually joint 0 is
//! the pelvis and carries the motion (CMU's `Hips`). Some files instead have a static
//! joint 0 at the origin with the travelling pelvis below it (Bandai Namco's
//! `joint_Root` → `Hips`; in that set's looped clips it is `joint_Root` that travels).
//! So the root chain is joint 0 and, while the last joint of the chain has exactly one
//! child, that child; the root is the first joint of the chain whose world position
//! ever moves more than [`ROOT_MOVES_SHARE`] of the skeleton's rest height (1 cm on a
//! 1.7 m figure) away from where it is in the first frame. If none does (a figure
//! standing still), it is the last joint of the chain, the pelvis in both styles.
//!
//! **Rest-pose frames.** Many converted BVH files (CMU's) begin with one or two frames in
//! the rest pose (a T-pose, often at another place) before the motion; they are not
//! motion, and they would show as a teleport and a huge joint jump. A leading frame is
//! such a frame when at least [`REST_SHARE`] of the joints that are animated in the
//! clip's middle frame (rotation not the identity) are exactly at rest (identity
//! rotation, within 1e-6 rad) in it; see [`leading_rest_frames`].

use mps_model::clip::forward_kinematics;
use mps_model::{Clip, DQuat, DVec3, Skeleton};

/// A joint "moves" once it strays this share of the rest height from its first-frame
/// position (1/170: 1 cm on a 1.7 m figure).
pub const ROOT_MOVES_SHARE: f64 = 1.0 / 170.0;

pub use mps_model::clip::{leading_rest_frames, REST_SHARE};

/// World trajectories, one entry per frame.
pub(crate) struct Tracks {
    /// The joint used as root.
    pub root: usize,
    /// The root's world position.
    pub root_pos: Vec<DVec3>,
    /// The root's world rotation.
    pub root_rot: Vec<DQuat>,
    /// The feet's world positions, left then right, when both feet are known.
    pub feet_pos: Option<[Vec<DVec3>; 2]>,
    /// The pelvis' world positions (the root chain's last joint) when it is not the root.
    pub pelvis_pos: Option<Vec<DVec3>>,
}

impl Tracks {
    /// The same trajectories with every position multiplied by `scale`.
    pub fn into_metres(mut self, scale: f64) -> Tracks {
        let scale_all = |v: &mut Vec<DVec3>| v.iter_mut().for_each(|p| *p *= scale);
        scale_all(&mut self.root_pos);
        if let Some(feet) = self.feet_pos.as_mut() {
            feet.iter_mut().for_each(scale_all);
        }
        if let Some(pelvis) = self.pelvis_pos.as_mut() {
            scale_all(pelvis);
        }
        self
    }
}

/// Joint 0 and its single-child descendants (see the module docs).
pub fn root_chain(skeleton: &Skeleton) -> Vec<usize> {
    let mut chain = vec![0];
    loop {
        let last = chain[chain.len() - 1];
        let mut kids = skeleton.children(last);
        match (kids.next(), kids.next()) {
            (Some(only), None) => chain.push(only),
            _ => return chain,
        }
    }
}

/// Runs forward kinematics over every frame, keeps the trajectories of the root chain
/// and the feet (in the clip's units), and picks the root.
pub(crate) fn sample(clip: &Clip, feet: Option<[usize; 2]>) -> Tracks {
    let chain = root_chain(&clip.skeleton);
    let n = clip.frames();
    let mut chain_pos: Vec<Vec<DVec3>> = vec![Vec::with_capacity(n); chain.len()];
    let mut chain_rot: Vec<Vec<DQuat>> = vec![Vec::with_capacity(n); chain.len()];
    let mut feet_pos = feet.map(|_| [Vec::with_capacity(n), Vec::with_capacity(n)]);
    let mut world = Vec::with_capacity(clip.joints());
    for f in 0..n {
        forward_kinematics(&clip.skeleton, clip.translations(f), clip.rotations(f), &mut world);
        for (k, &j) in chain.iter().enumerate() {
            chain_rot[k].push(world[j].0);
            chain_pos[k].push(world[j].1);
        }
        if let (Some(tracks), Some(ids)) = (feet_pos.as_mut(), feet) {
            for side in 0..2 {
                tracks[side].push(world[ids[side]].1);
            }
        }
    }
    let threshold = ROOT_MOVES_SHARE * clip.skeleton.rest_height();
    let k = pick_root(&chain_pos, threshold);
    let last = chain.len() - 1;
    let pelvis_pos = (k != last).then(|| std::mem::take(&mut chain_pos[last]));
    Tracks {
        root: chain[k],
        root_pos: std::mem::take(&mut chain_pos[k]),
        root_rot: std::mem::take(&mut chain_rot[k]),
        feet_pos,
        pelvis_pos,
    }
}

/// Index in the chain of the first joint that moves farther than `threshold`, else the
/// last one.
fn pick_root(chain_pos: &[Vec<DVec3>], threshold: f64) -> usize {
    let moves = |track: &Vec<DVec3>| {
        let first = track.first().copied().unwrap_or(DVec3::ZERO);
        track.iter().any(|p| p.distance(first) > threshold)
    };
    chain_pos.iter().position(moves).unwrap_or(chain_pos.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::Joint;

    fn joint(name: &str, parent: Option<usize>) -> Joint {
        Joint { name: name.into(), parent, offset: DVec3::new(0.0, 0.5, 0.0), channels: vec![], end_site: None }
    }

    #[test]
    fn the_chain_runs_through_single_children() {
        let s = Skeleton::new(vec![
            joint("joint_Root", None),
            joint("Hips", Some(0)),
            joint("LeftUpLeg", Some(1)),
            joint("RightUpLeg", Some(1)),
        ])
        .unwrap();
        assert_eq!(root_chain(&s), vec![0, 1]);
    }

    #[test]
    fn leading_t_pose_frames_are_found() {
        let s = Skeleton::new((0..6usize).map(|i| joint(&format!("j{i}"), i.checked_sub(1))).collect()).unwrap();
        let n = 10;
        let t = vec![DVec3::new(0.0, 0.5, 0.0); 6 * n];
        let mut r = Vec::new();
        for f in 0..n {
            for j in 0..6 {
                let rest = f < 2 && j != 3; // one joint of the T-pose is set by hand
                r.push(if rest { DQuat::IDENTITY } else { DQuat::from_rotation_x(0.1 * (f + j) as f64) });
            }
        }
        let clip = Clip::new("c", s.clone(), 0.1, t.clone(), r).unwrap();
        assert_eq!(leading_rest_frames(&clip), 2);
        let still = Clip::new("c", s, 0.1, t, vec![DQuat::IDENTITY; 6 * n]).unwrap();
        assert_eq!(leading_rest_frames(&still), 0, "nothing animated: nothing to tell");
    }
}
