//! The skeleton as stored in artifacts.

use crate::rotation::Axis;
use crate::skeleton::{Channel, Joint, Skeleton, SkeletonError};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// One joint on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointFile {
    /// Joint name.
    pub name: String,
    /// Parent index; `None` for the root.
    pub parent: Option<u32>,
    /// Rest offset from the parent, metres.
    pub offset: [f64; 3],
    /// Channel codes: 0–2 position x/y/z, 3–5 rotation x/y/z, in file order.
    pub channels: Vec<u8>,
    /// End site offset, metres.
    pub end_site: Option<[f64; 3]>,
}

/// A skeleton on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkeletonFile {
    /// Joints, parents first.
    pub joints: Vec<JointFile>,
}

fn channel_code(c: Channel) -> u8 {
    match c {
        Channel::Position(a) => a.index() as u8,
        Channel::Rotation(a) => 3 + a.index() as u8,
    }
}

fn channel_of(code: u8) -> Option<Channel> {
    match code {
        0..=2 => Some(Channel::Position(Axis::from_index(code as usize))),
        3..=5 => Some(Channel::Rotation(Axis::from_index(code as usize - 3))),
        _ => None,
    }
}

impl SkeletonFile {
    /// The file form of a skeleton.
    pub fn from_skeleton(s: &Skeleton) -> SkeletonFile {
        let joints = s
            .joints()
            .iter()
            .map(|j| JointFile {
                name: j.name.clone(),
                parent: j.parent.map(|p| p as u32),
                offset: j.offset.to_array(),
                channels: j.channels.iter().map(|c| channel_code(*c)).collect(),
                end_site: j.end_site.map(|e| e.to_array()),
            })
            .collect();
        SkeletonFile { joints }
    }

    /// The working skeleton, validated.
    pub fn to_skeleton(&self) -> Result<Skeleton, SkeletonError> {
        let mut joints = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            let channels = j
                .channels
                .iter()
                .map(|&c| channel_of(c).ok_or_else(|| SkeletonError::RepeatedChannel(j.name.clone())))
                .collect::<Result<Vec<_>, _>>()?;
            joints.push(Joint {
                name: j.name.clone(),
                parent: j.parent.map(|p| p as usize),
                offset: DVec3::from_array(j.offset),
                channels,
                end_site: j.end_site.map(DVec3::from_array),
            });
        }
        Skeleton::new(joints)
    }
}

/// The body every clip of a library (and of the graph made from it) shares: the
/// reference skeleton, the clips' frame rate and the joints later stages read. On disk it
/// encodes as its fields in order, inside each artifact's small fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyFile {
    /// The reference skeleton (the first clip's, in metres): the output skeleton.
    pub skeleton: SkeletonFile,
    /// Frames per second of every canonical clip.
    pub fps: f64,
    /// The hips joint: the body's root for ground position and heading.
    pub hips: u32,
    /// Left and right hip joints whose lateral vector defines the body's facing
    /// (forward = (left − right) × up); `None`: facing is the hips' yaw.
    pub hip_joints: Option<[u32; 2]>,
    /// Left and right foot contact points (toe joints, else foot joints), if found.
    pub feet: Option<[u32; 2]>,
}
