//! A motion clip: a skeleton and, per frame, every joint's local translation and rotation.
//!
//! Storage is flat and frame-major: the value of joint `j` at frame `f` is at index
//! `f * joints + j`. The local translation of a joint without position channels is its
//! offset in every frame; a joint with position channels (BVH allows them on any joint)
//! has them in place of the offset. The root's local translation is the root motion.

use crate::skeleton::Skeleton;
use glam::{DQuat, DVec3};

/// Why a clip's arrays don't fit together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClipError {
    /// Array lengths that are not frames × joints.
    #[error("clip arrays hold {got} values, expected {frames} frames × {joints} joints")]
    Shape {
        /// Values found.
        got: usize,
        /// Frames claimed.
        frames: usize,
        /// Joints in the skeleton.
        joints: usize,
    },
    /// A frame time that is not a positive finite number.
    #[error("frame time {0} s is not a positive finite number")]
    FrameTime(f64),
    /// A NaN or infinite value in the motion.
    #[error("frame {frame} has a non-finite value for joint {joint:?}")]
    NonFinite {
        /// The frame.
        frame: usize,
        /// The joint's name.
        joint: String,
    },
}

/// A motion clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    /// A name for messages and summaries (usually the file stem).
    pub name: String,
    /// The joint hierarchy.
    pub skeleton: Skeleton,
    /// Seconds per frame.
    pub frame_time_s: f64,
    frames: usize,
    translations: Vec<DVec3>,
    rotations: Vec<DQuat>,
}

impl Clip {
    /// Builds a clip after checking the shapes, the frame time and that every value is
    /// finite.
    pub fn new(
        name: impl Into<String>,
        skeleton: Skeleton,
        frame_time_s: f64,
        translations: Vec<DVec3>,
        rotations: Vec<DQuat>,
    ) -> Result<Clip, ClipError> {
        let joints = skeleton.len();
        let frames = translations.len() / joints;
        if translations.len() != frames * joints || rotations.len() != translations.len() {
            return Err(ClipError::Shape { got: translations.len().max(rotations.len()), frames, joints });
        }
        if !(frame_time_s.is_finite() && frame_time_s > 0.0) {
            return Err(ClipError::FrameTime(frame_time_s));
        }
        for (k, (t, r)) in translations.iter().zip(&rotations).enumerate() {
            if !t.is_finite() || !r.is_finite() {
                return Err(ClipError::NonFinite {
                    frame: k / joints,
                    joint: skeleton.joints()[k % joints].name.clone(),
                });
            }
        }
        Ok(Clip { name: name.into(), skeleton, frame_time_s, frames, translations, rotations })
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.skeleton.len()
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time_s
    }

    /// Duration in seconds, counting each frame as one frame time.
    pub fn duration_s(&self) -> f64 {
        self.frames as f64 * self.frame_time_s
    }

    /// Local translations of every joint at frame `f`.
    pub fn translations(&self, f: usize) -> &[DVec3] {
        let j = self.joints();
        &self.translations[f * j..(f + 1) * j]
    }

    /// Local rotations of every joint at frame `f`.
    pub fn rotations(&self, f: usize) -> &[DQuat] {
        let j = self.joints();
        &self.rotations[f * j..(f + 1) * j]
    }

    /// All local translations, frame-major.
    pub fn all_translations(&self) -> &[DVec3] {
        &self.translations
    }

    /// All local rotations, frame-major.
    pub fn all_rotations(&self) -> &[DQuat] {
        &self.rotations
    }

    /// Mutable access to frame `f`'s translations and rotations.
    pub fn frame_mut(&mut self, f: usize) -> (&mut [DVec3], &mut [DQuat]) {
        let j = self.skeleton.len();
        (&mut self.translations[f * j..(f + 1) * j], &mut self.rotations[f * j..(f + 1) * j])
    }

    /// The root's local translation (root motion) at frame `f`.
    pub fn root_translation(&self, f: usize) -> DVec3 {
        self.translations[f * self.joints()]
    }

    /// World rotation and position of every joint at frame `f` (forward kinematics).
    pub fn world_transforms(&self, f: usize) -> Vec<(DQuat, DVec3)> {
        let mut out = Vec::with_capacity(self.joints());
        forward_kinematics(&self.skeleton, self.translations(f), self.rotations(f), &mut out);
        out
    }

    /// World positions of every joint at frame `f`, then of every end site in joint order.
    pub fn world_points(&self, f: usize) -> Vec<DVec3> {
        let xf = self.world_transforms(f);
        let mut pts: Vec<DVec3> = xf.iter().map(|(_, p)| *p).collect();
        for (i, j) in self.skeleton.joints().iter().enumerate() {
            if let Some(e) = j.end_site {
                pts.push(xf[i].1 + xf[i].0 * e);
            }
        }
        pts
    }

    /// The largest distance between corresponding world points (joints and end sites) of
    /// two clips over their common frames: how far apart two versions of one motion are,
    /// e.g. after a file round trip. Points beyond the shorter list are ignored.
    pub fn max_world_distance(&self, other: &Clip) -> f64 {
        let mut worst: f64 = 0.0;
        for f in 0..self.frames.min(other.frames) {
            for (p, q) in self.world_points(f).iter().zip(other.world_points(f)) {
                worst = worst.max((*p - q).length());
            }
        }
        worst
    }

    /// The same motion with every length (offsets, translations) multiplied by `s`.
    pub fn scaled(&self, s: f64) -> Clip {
        Clip {
            name: self.name.clone(),
            skeleton: self.skeleton.scaled(s),
            frame_time_s: self.frame_time_s,
            frames: self.frames,
            translations: self.translations.iter().map(|t| *t * s).collect(),
            rotations: self.rotations.clone(),
        }
    }

    /// Frames `start..end` of this clip as a new clip.
    pub fn sub_clip(&self, start: usize, end: usize) -> Clip {
        let j = self.joints();
        let (start, end) = (start.min(self.frames), end.min(self.frames).max(start.min(self.frames)));
        Clip {
            name: self.name.clone(),
            skeleton: self.skeleton.clone(),
            frame_time_s: self.frame_time_s,
            frames: end - start,
            translations: self.translations[start * j..end * j].to_vec(),
            rotations: self.rotations[start * j..end * j].to_vec(),
        }
    }
}

/// Forward kinematics for one frame: world `(rotation, position)` of every joint from
/// local translations and rotations. `world = parent_world ∘ (translate(t) · rotate(q))`:
/// a joint's position is its parent's position plus the parent's world rotation applied
/// to the local translation, and its world rotation is the parent's times its own.
pub fn forward_kinematics(
    skeleton: &Skeleton,
    translations: &[DVec3],
    rotations: &[DQuat],
    out: &mut Vec<(DQuat, DVec3)>,
) {
    out.clear();
    for (i, j) in skeleton.joints().iter().enumerate() {
        let (q, t) = (rotations[i], translations[i]);
        let world = match j.parent {
            None => (q, t),
            Some(p) => {
                let (pq, pp) = out[p];
                (pq * q, pp + pq * t)
            }
        };
        out.push(world);
    }
}

/// [`forward_kinematics`] for the joints marked in `needed` only (the ancestors of the
/// joints a caller reads: every marked joint's parent must be marked too); the others
/// come out as the identity at the origin. A leg's IK reads a handful of a skeleton's
/// joints, every frame.
pub fn forward_kinematics_of(
    skeleton: &Skeleton,
    translations: &[DVec3],
    rotations: &[DQuat],
    needed: &[bool],
    out: &mut Vec<(DQuat, DVec3)>,
) {
    out.clear();
    for (i, j) in skeleton.joints().iter().enumerate() {
        let world = if !needed[i] {
            (DQuat::IDENTITY, DVec3::ZERO)
        } else {
            let (q, t) = (rotations[i], translations[i]);
            match j.parent {
                None => (q, t),
                Some(p) => {
                    let (pq, pp) = out[p];
                    (pq * q, pp + pq * t)
                }
            }
        };
        out.push(world);
    }
}

/// The joints `of` and all their ancestors, marked, for [`forward_kinematics_of`].
pub fn with_ancestors(skeleton: &Skeleton, of: &[usize]) -> Vec<bool> {
    let mut needed = vec![false; skeleton.len()];
    for &j in of {
        let mut at = Some(j);
        while let Some(i) = at {
            needed[i] = true;
            at = skeleton.joints()[i].parent;
        }
    }
    needed
}

/// Share of the animated joints at rest that makes a leading frame a rest-pose frame.
pub const REST_SHARE: f64 = 2.0 / 3.0;

/// How many leading frames are rest-pose frames, which converters put before the
/// capture (CMU's files begin with a T-pose): frames in which at least [`REST_SHARE`] of
/// the joints animated in the clip's middle frame (rotation not the identity) are exactly
/// at rest (the identity, within 10⁻⁶ rad). Always leaves at least two frames. Extract
/// drops them and eval leaves them out, by this one rule.
pub fn leading_rest_frames(clip: &Clip) -> usize {
    let at_rest = |q: &DQuat| crate::rotation::angle_between(*q, DQuat::IDENTITY) < 1e-6;
    let middle = clip.rotations(clip.frames() / 2);
    let animated: Vec<usize> = (0..middle.len()).filter(|&j| !at_rest(&middle[j])).collect();
    if animated.len() < 3 {
        return 0;
    }
    let is_rest = |f: usize| {
        let r = clip.rotations(f);
        let resting = animated.iter().filter(|&&j| at_rest(&r[j])).count();
        resting as f64 >= REST_SHARE * animated.len() as f64
    };
    let mut k = 0;
    while k + 2 < clip.frames() && is_rest(k) {
        k += 1;
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::Axis;
    use crate::skeleton::{Channel, Joint};

    fn two_bone() -> Skeleton {
        let j = |name: &str, parent, offset| Joint {
            name: String::from(name),
            parent,
            offset,
            channels: vec![Channel::Rotation(Axis::Z)],
            end_site: None,
        };
        Skeleton::new(vec![
            j("root", None, DVec3::ZERO),
            j("upper", Some(0), DVec3::new(1.0, 0.0, 0.0)),
            Joint { end_site: Some(DVec3::new(1.0, 0.0, 0.0)), ..j("lower", Some(1), DVec3::new(1.0, 0.0, 0.0)) },
        ])
        .unwrap()
    }

    #[test]
    fn fk_rotates_children() {
        let s = two_bone();
        let t: Vec<DVec3> = s.joints().iter().map(|j| j.offset).collect();
        let r = vec![DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2), DQuat::IDENTITY, DQuat::IDENTITY];
        let clip = Clip::new("c", s, 1.0 / 30.0, t, r).unwrap();
        let p = clip.world_points(0);
        assert!((p[1] - DVec3::new(0.0, 1.0, 0.0)).length() < 1e-12);
        assert!((p[2] - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-12);
        assert!((p[3] - DVec3::new(0.0, 3.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn rejects_bad_shapes_and_values() {
        let s = two_bone();
        let t = vec![DVec3::ZERO; 4];
        let r = vec![DQuat::IDENTITY; 4];
        assert!(matches!(Clip::new("c", s.clone(), 0.1, t, r), Err(ClipError::Shape { .. })));
        let t = vec![DVec3::ZERO; 3];
        let r = vec![DQuat::IDENTITY; 3];
        assert!(matches!(Clip::new("c", s.clone(), 0.0, t.clone(), r.clone()), Err(ClipError::FrameTime(_))));
        let mut bad = t.clone();
        bad[2].x = f64::NAN;
        assert!(matches!(Clip::new("c", s, 0.1, bad, r), Err(ClipError::NonFinite { frame: 0, .. })));
    }
}
