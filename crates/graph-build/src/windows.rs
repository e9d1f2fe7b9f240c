//! The library's frames in the form the similarity reads, and the windows of §3.2.
//!
//! Per frame the similarity needs the root trajectory (the hips' ground position, the
//! continuous heading and the hips' height, straight from the library's
//! [`GroundFrame`]s) and the compared rotations (see [`crate::weights`]). Local joint
//! rotations are read in place from the clips; only the hips' tilt is computed here, once
//! per frame: `tilt = R_y(−heading) · hips_world`, the hips' world rotation being the
//! product of the local rotations from the skeleton's root down to the hips.
//!
//! **Windows.** For vertex i (frames `start..end` of its clip) the *out-window* is the
//! last L frames up to `end`: frames `max(0, end − L)..end`; when the primitive is
//! shorter than L it reaches back into the preceding primitive, and it stops at the
//! clip's first frame. The *in-window* of vertex j is the L frames before its first
//! frame, `max(0, start − L)..start`; a primitive that starts its clip has none. The
//! natural successor j of i (same clip, `start_j = end_i`) has an in-window equal to
//! i's out-window, so its similarity is exactly 1.

use crate::weights::{PoseJoint, PoseWeights};
use mps_model::formats::library::{ClipFile, GroundFrame, LibraryFile, PrimitiveFile};
use mps_model::DQuat;

/// Frames `end − len..end` of clip `clip`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Window {
    /// Index of the clip.
    pub clip: u32,
    /// One past the last frame.
    pub end: u32,
    /// Number of frames (≥ 1).
    pub len: u32,
}

impl Window {
    /// The out-window of a primitive: its last `l` frames, reaching back into the clip
    /// when the primitive is shorter, clamped at the clip start.
    pub fn out_of(p: &PrimitiveFile, l: usize) -> Window {
        Window { clip: p.clip, end: p.end, len: p.end.min(l as u32) }
    }

    /// The in-window of a primitive: the `l` frames before it, or as many as exist;
    /// `None` if it starts its clip.
    pub fn in_of(p: &PrimitiveFile, l: usize) -> Option<Window> {
        (p.start > 0).then(|| Window { clip: p.clip, end: p.start, len: p.start.min(l as u32) })
    }

    /// The last `n` frames of this window, as a frame range of its clip.
    pub fn last(&self, n: usize) -> std::ops::Range<usize> {
        let n = n.min(self.len as usize);
        (self.end as usize - n)..self.end as usize
    }
}

/// One frame of the root trajectory: ground position (m), heading (rad), height (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootFrame {
    /// Ground x, metres.
    pub x: f64,
    /// Ground z, metres.
    pub z: f64,
    /// Heading, radians (continuous within a clip).
    pub heading: f64,
    /// Hips height, metres.
    pub height: f64,
    /// sin(heading): the heading vector's x.
    pub sin: f64,
    /// cos(heading): the heading vector's z.
    pub cos: f64,
}

impl RootFrame {
    /// A root frame with its heading vector.
    pub fn new(x: f64, z: f64, heading: f64, height: f64) -> RootFrame {
        let (sin, cos) = heading.sin_cos();
        RootFrame { x, z, heading, height, sin, cos }
    }
}

impl From<&GroundFrame> for RootFrame {
    fn from(g: &GroundFrame) -> RootFrame {
        RootFrame::new(g.x as f64, g.z as f64, g.heading_rad as f64, g.height_m as f64)
    }
}

/// The library's clips as the similarity reads them.
pub struct Motion<'a> {
    clips: &'a [ClipFile],
    joints_per_frame: usize,
    root: Vec<Vec<RootFrame>>,
    tilt: Vec<Vec<[f32; 4]>>,
    /// The compared joints and their weights.
    pub weights: PoseWeights,
}

/// A stored rotation in f64. Stored rotations are unit length to f32 precision; angles
/// and rotation vectors (`atan2` of a quaternion's parts) do not depend on the length, so
/// there is no normalisation.
fn quat(q: &[f32; 4]) -> DQuat {
    DQuat::from_xyzw(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64)
}

/// The joints from the skeleton's root down to `hips`, root first.
fn chain_to(lib: &LibraryFile, hips: usize) -> Vec<usize> {
    let mut chain = vec![hips];
    let mut k = hips;
    while let Some(p) = lib.body.skeleton.joints.get(k).and_then(|j| j.parent) {
        chain.push(p as usize);
        k = p as usize;
    }
    chain.reverse();
    chain
}

impl<'a> Motion<'a> {
    /// Prepares the library's clips (already validated by [`LibraryFile::load`]).
    pub fn new(lib: &'a LibraryFile, weights: PoseWeights) -> Motion<'a> {
        let nj = lib.body.skeleton.joints.len();
        let chain = chain_to(lib, lib.body.hips as usize);
        let root = lib.clips.iter().map(|c| c.ground.iter().map(RootFrame::from).collect()).collect();
        let tilt = lib
            .clips
            .iter()
            .map(|c| {
                (0..c.frames as usize)
                    .map(|f| {
                        let rots = &c.rotations[f * nj..(f + 1) * nj];
                        let world = chain.iter().fold(DQuat::IDENTITY, |acc, &j| acc * quat(&rots[j]).normalize());
                        let heading = c.ground[f].heading_rad as f64;
                        let t = (DQuat::from_rotation_y(-heading) * world).normalize();
                        [t.x as f32, t.y as f32, t.z as f32, t.w as f32]
                    })
                    .collect()
            })
            .collect();
        Motion { clips: &lib.clips, joints_per_frame: nj, root, tilt, weights }
    }

    /// The root trajectory of frames `range` of clip `clip`.
    pub fn root(&self, clip: u32, range: std::ops::Range<usize>) -> &[RootFrame] {
        &self.root[clip as usize][range]
    }

    /// The stored rotation (x, y, z, w; unit to f32 precision) of compared joint `j` at
    /// frame `f` of clip `clip`.
    pub fn stored(&self, clip: u32, f: usize, j: PoseJoint) -> &[f32; 4] {
        match j {
            PoseJoint::Tilt => &self.tilt[clip as usize][f],
            PoseJoint::Local(k) => &self.clips[clip as usize].rotations[f * self.joints_per_frame + k],
        }
    }

    /// The stored rotations of frame `f` of clip `clip`.
    pub fn frame(&self, clip: u32, f: usize) -> FrameRotations<'_> {
        let nj = self.joints_per_frame;
        FrameRotations {
            tilt: &self.tilt[clip as usize][f],
            local: &self.clips[clip as usize].rotations[f * nj..(f + 1) * nj],
        }
    }

    /// The clips' names, in clip order.
    pub fn clip_names(&self) -> impl Iterator<Item = &str> + '_ {
        self.clips.iter().map(|c| c.name.as_str())
    }

    /// The foot-contact bits of frames `range` of clip `clip`.
    pub fn contacts(&self, clip: u32, range: std::ops::Range<usize>) -> &[u8] {
        &self.clips[clip as usize].contacts[range]
    }

    /// The rotation of compared joint `j` at frame `f` of clip `clip`.
    pub fn rotation(&self, clip: u32, f: usize, j: PoseJoint) -> DQuat {
        quat(self.stored(clip, f, j))
    }
}

/// The stored rotations of one frame.
#[derive(Debug, Clone, Copy)]
pub struct FrameRotations<'a> {
    tilt: &'a [f32; 4],
    local: &'a [[f32; 4]],
}

impl<'a> FrameRotations<'a> {
    /// The stored rotation of compared joint `j`.
    pub fn get(&self, j: PoseJoint) -> &'a [f32; 4] {
        match j {
            PoseJoint::Tilt => self.tilt,
            PoseJoint::Local(k) => &self.local[k],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prim(start: u32, end: u32) -> PrimitiveFile {
        PrimitiveFile { clip: 0, start, end, fit_error: 0.0 }
    }

    #[test]
    fn windows_clamp_at_the_clip_start() {
        assert_eq!(Window::out_of(&prim(20, 26), 10), Window { clip: 0, end: 26, len: 10 });
        assert_eq!(Window::out_of(&prim(0, 6), 10), Window { clip: 0, end: 6, len: 6 });
        assert_eq!(Window::in_of(&prim(0, 6), 10), None);
        assert_eq!(Window::in_of(&prim(6, 12), 10), Some(Window { clip: 0, end: 6, len: 6 }));
        // The natural successor's in-window is the out-window.
        assert_eq!(Window::in_of(&prim(26, 30), 10), Some(Window::out_of(&prim(20, 26), 10)));
        assert_eq!(Window { clip: 0, end: 26, len: 10 }.last(4), 22..26);
    }
}
