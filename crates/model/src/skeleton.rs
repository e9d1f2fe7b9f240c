//! The joint hierarchy: names, parents, rest offsets, channel layouts, end sites.
//!
//! Joints are stored in depth-first order with every parent before its children, so a
//! single forward pass computes world transforms. Joint 0 is the root.

use crate::rotation::{Axis, EulerOrder};
use glam::DVec3;

/// One animation channel of a joint, as BVH names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Translation along an axis (replaces that component of the offset).
    Position(Axis),
    /// Rotation about an axis, in degrees in BVH and radians in memory.
    Rotation(Axis),
}

impl Channel {
    /// Parses a BVH channel name such as `Xposition` or `Zrotation` (case-insensitive).
    pub fn parse(name: &str) -> Option<Channel> {
        let lower = name.to_ascii_lowercase();
        let (axis, rest) = lower.split_at_checked(1)?;
        let axis = match axis {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            _ => return None,
        };
        match rest {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }

    /// The BVH name of this channel.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Position(Axis::X) => "Xposition",
            Channel::Position(Axis::Y) => "Yposition",
            Channel::Position(Axis::Z) => "Zposition",
            Channel::Rotation(Axis::X) => "Xrotation",
            Channel::Rotation(Axis::Y) => "Yrotation",
            Channel::Rotation(Axis::Z) => "Zrotation",
        }
    }
}

/// One joint of a skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name, unique within the skeleton.
    pub name: String,
    /// Index of the parent joint; `None` only for the root (joint 0).
    pub parent: Option<usize>,
    /// Rest translation from the parent, in the skeleton's units.
    pub offset: DVec3,
    /// The animation channels in file order.
    pub channels: Vec<Channel>,
    /// Offset of the BVH `End Site` below this joint, if it has one.
    pub end_site: Option<DVec3>,
}

impl Joint {
    /// A joint whose channels are the rotations about Z, X and Y, in that order (the
    /// common BVH layout of a non-root joint).
    pub fn rotating_zxy(name: &str, parent: Option<usize>, offset: DVec3, end_site: Option<DVec3>) -> Joint {
        let channels = vec![Channel::Rotation(Axis::Z), Channel::Rotation(Axis::X), Channel::Rotation(Axis::Y)];
        Joint { name: name.into(), parent, offset, channels, end_site }
    }

    /// The order of this joint's rotation channels.
    pub fn rotation_order(&self) -> EulerOrder {
        let axes: Vec<Axis> = self
            .channels
            .iter()
            .filter_map(|c| match c {
                Channel::Rotation(a) => Some(*a),
                Channel::Position(_) => None,
            })
            .collect();
        // Validated at construction: the rotation axes are distinct.
        EulerOrder::new(&axes).unwrap_or(EulerOrder::ZXY)
    }

    /// True if the joint has any position channel.
    pub fn has_position_channels(&self) -> bool {
        self.channels.iter().any(|c| matches!(c, Channel::Position(_)))
    }
}

/// Why a joint list is not a valid skeleton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SkeletonError {
    /// No joints at all.
    #[error("the skeleton has no joints")]
    Empty,
    /// The root has a parent, or a non-root has none.
    #[error("joint {0:?} is not the single root: exactly joint 0 must have no parent")]
    Root(String),
    /// A parent index that is not an earlier joint (also catches cycles).
    #[error("joint {0:?} has a parent that does not come before it")]
    ParentOrder(String),
    /// Two joints with one name.
    #[error("two joints are named {0:?}")]
    DuplicateName(String),
    /// A rotation axis listed twice in one joint's channels.
    #[error("joint {0:?} lists a rotation axis twice")]
    RepeatedAxis(String),
    /// A channel listed twice.
    #[error("joint {0:?} lists a channel twice")]
    RepeatedChannel(String),
    /// An offset that is NaN or infinite.
    #[error("joint {0:?} has a non-finite offset")]
    NonFinite(String),
}

/// A joint hierarchy.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    joints: Vec<Joint>,
}

impl Skeleton {
    /// Checks the joint list and builds a skeleton: joint 0 is the only root, every
    /// parent comes before its child, names are unique, channels are not repeated and
    /// offsets are finite.
    pub fn new(joints: Vec<Joint>) -> Result<Skeleton, SkeletonError> {
        if joints.is_empty() {
            return Err(SkeletonError::Empty);
        }
        let mut names = std::collections::HashSet::with_capacity(joints.len());
        for (i, j) in joints.iter().enumerate() {
            match (i, j.parent) {
                (0, None) => {}
                (0, Some(_)) | (_, None) => return Err(SkeletonError::Root(j.name.clone())),
                (_, Some(p)) if p >= i => return Err(SkeletonError::ParentOrder(j.name.clone())),
                _ => {}
            }
            if !names.insert(j.name.as_str()) {
                return Err(SkeletonError::DuplicateName(j.name.clone()));
            }
            for (k, c) in j.channels.iter().enumerate() {
                if j.channels[..k].contains(c) {
                    return Err(SkeletonError::RepeatedChannel(j.name.clone()));
                }
            }
            let rot: Vec<Axis> = j
                .channels
                .iter()
                .filter_map(|c| match c {
                    Channel::Rotation(a) => Some(*a),
                    _ => None,
                })
                .collect();
            if EulerOrder::new(&rot).is_none() {
                return Err(SkeletonError::RepeatedAxis(j.name.clone()));
            }
            let finite = j.offset.is_finite() && j.end_site.is_none_or(|e| e.is_finite());
            if !finite {
                return Err(SkeletonError::NonFinite(j.name.clone()));
            }
        }
        Ok(Skeleton { joints })
    }

    /// The joints, parents first.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Number of joints (end sites are not joints).
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Always false: a skeleton has at least its root.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Index of the joint with this exact name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Total number of channels, summed over joints.
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// The children of joint `i`.
    pub fn children(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints.iter().enumerate().filter(move |(_, j)| j.parent == Some(i)).map(|(k, _)| k)
    }

    /// The hips (pelvis): the walk from the root through single children to the first
    /// joint with two or more children. For CMU skeletons this is the root itself; for
    /// Bandai Namco's it is `Hips` below the static `joint_Root`. Joints above it carry no
    /// body and may not move with it. A skeleton that never branches (a single chain) has
    /// the root as its hips.
    pub fn hips(&self) -> usize {
        let mut j = 0;
        loop {
            let mut kids = self.children(j);
            match (kids.next(), kids.next()) {
                (Some(k), None) => j = k,
                (Some(_), Some(_)) => return j,
                (None, _) => return 0,
            }
        }
    }

    /// The hip joint centres: on the chain from `hips` down to each foot, the first joint
    /// at least 2 % of the skeleton's size away from the hips in the rest pose. Their
    /// lateral vector gives the pelvis' facing, `forward = (left − right) × up`, whatever
    /// the hips' local axes. `None` if a foot is not below the hips or both chains pick
    /// one joint.
    pub fn hip_joints(&self, hips: usize, feet: [usize; 2]) -> Option<[usize; 2]> {
        let rest = self.rest_points();
        let min_dist = 0.02 * self.rest_height();
        let pick = |foot: usize| -> Option<usize> {
            // The chain foot → hips, then searched from the hips down.
            let mut chain = vec![foot];
            let mut k = foot;
            while let Some(p) = self.joints.get(k)?.parent {
                if p == hips {
                    return chain.into_iter().rev().find(|&j| (rest[j] - rest[hips]).length() >= min_dist);
                }
                chain.push(p);
                k = p;
            }
            None
        };
        let (l, r) = (pick(feet[0])?, pick(feet[1])?);
        (l != r).then_some([l, r])
    }

    /// True if joint `j` is `ancestor` or lies below it.
    pub fn is_in_subtree(&self, j: usize, ancestor: usize) -> bool {
        let mut k = j;
        loop {
            if k == ancestor {
                return true;
            }
            match self.joints[k].parent {
                Some(p) => k = p,
                None => return false,
            }
        }
    }

    /// The same skeleton with every offset multiplied by `s` (a change of units).
    pub fn scaled(&self, s: f64) -> Skeleton {
        let joints = self
            .joints
            .iter()
            .map(|j| Joint { offset: j.offset * s, end_site: j.end_site.map(|e| e * s), ..j.clone() })
            .collect();
        Skeleton { joints }
    }

    /// World positions of every joint in the rest pose (offsets only, no rotation),
    /// followed by the end sites in joint order.
    pub fn rest_points(&self) -> Vec<DVec3> {
        let mut world = Vec::with_capacity(self.joints.len() * 2);
        for j in &self.joints {
            let p = j.parent.map_or(DVec3::ZERO, |p| world[p]) + j.offset;
            world.push(p);
        }
        let ends: Vec<DVec3> =
            self.joints.iter().enumerate().filter_map(|(i, j)| j.end_site.map(|e| world[i] + e)).collect();
        world.extend(ends);
        world
    }

    /// The rest pose's extent along its longest axis: for a skeleton modelled standing in
    /// a T-pose or A-pose this is its height (the span of the arms in a T-pose is about the
    /// same). Units are the skeleton's own.
    pub fn rest_height(&self) -> f64 {
        let pts = self.rest_points();
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in &pts {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (hi - lo).max_element()
    }

    /// Same joint names in the same order with the same parents: the test for "one joint
    /// hierarchy" in a library. Returns a description of the first difference.
    pub fn hierarchy_difference(&self, other: &Skeleton) -> Option<String> {
        for (i, (a, b)) in self.joints.iter().zip(&other.joints).enumerate() {
            if a.name != b.name {
                return Some(format!("joint {i} is {:?} in one and {:?} in the other", a.name, b.name));
            }
            if a.parent != b.parent {
                let pn = |s: &Skeleton, p: Option<usize>| p.map_or("(none)".to_string(), |p| s.joints[p].name.clone());
                return Some(format!(
                    "joint {:?} has parent {:?} in one and {:?} in the other",
                    a.name,
                    pn(self, a.parent),
                    pn(other, b.parent)
                ));
            }
        }
        if self.len() != other.len() {
            return Some(format!("one has {} joints, the other {}", self.len(), other.len()));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(name: &str, parent: Option<usize>, y: f64) -> Joint {
        Joint {
            name: name.into(),
            parent,
            offset: DVec3::new(0.0, y, 0.0),
            channels: vec![Channel::Rotation(Axis::Z)],
            end_site: None,
        }
    }

    #[test]
    fn validates() {
        assert_eq!(Skeleton::new(vec![]), Err(SkeletonError::Empty));
        let bad_parent = vec![joint("a", None, 0.0), joint("b", Some(1), 1.0)];
        assert!(matches!(Skeleton::new(bad_parent), Err(SkeletonError::ParentOrder(_))));
        let dup = vec![joint("a", None, 0.0), joint("a", Some(0), 1.0)];
        assert!(matches!(Skeleton::new(dup), Err(SkeletonError::DuplicateName(_))));
        let mut rep = joint("a", None, 0.0);
        rep.channels = vec![Channel::Rotation(Axis::Z), Channel::Rotation(Axis::Z)];
        assert!(matches!(Skeleton::new(vec![rep]), Err(SkeletonError::RepeatedChannel(_))));
    }

    #[test]
    fn height_and_difference() {
        let mut leg = joint("foot", Some(0), -0.9);
        leg.end_site = Some(DVec3::new(0.0, -0.1, 0.0));
        let s = Skeleton::new(vec![joint("hips", None, 1.0), leg, joint("head", Some(0), 0.7)]).unwrap();
        assert!((s.rest_height() - 1.7).abs() < 1e-12);
        assert!((s.scaled(2.0).rest_height() - 3.4).abs() < 1e-12);
        let t = Skeleton::new(vec![joint("hips", None, 1.0), joint("knee", Some(0), -0.9)]).unwrap();
        assert!(s.hierarchy_difference(&t).unwrap().contains("knee"));
        assert!(s.hierarchy_difference(&s.clone()).is_none());
        assert_eq!(Channel::parse("zRotation"), Some(Channel::Rotation(Axis::Z)));
        assert_eq!(Channel::parse("Wrotation"), None);
    }
}
