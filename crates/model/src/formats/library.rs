//! The primitive library (`.mpslib`), written by `mps extract`, read by `mps graph`.
//!
//! It holds the reference skeleton, every canonical clip (metres, y up, one frame rate),
//! the per-frame data later stages need (the hips' ground position and heading, foot
//! contacts) and the motion primitives (paper §3.1) as frame ranges of those clips.

use super::skeleton::SkeletonFile;
use crate::artifact::{self, ArtifactError, ArtifactKind, Header};
use crate::clip::Clip;
use crate::fingerprint::Fingerprint;
use crate::skeleton::Skeleton;
use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The library format version this build writes.
///
/// v2: [`ClipFile`] gained `labels`. A v1 library still reads: its clips get the default
/// labels of their names ([`crate::labels::labels_of`]).
pub const VERSION: u32 = 2;

/// The oldest library format version this build reads.
pub const OLDEST_READ: u32 = 1;

/// Bit of [`ClipFile::contacts`] for the left foot.
pub const CONTACT_LEFT: u8 = 1;
/// Bit of [`ClipFile::contacts`] for the right foot.
pub const CONTACT_RIGHT: u8 = 2;

/// The whole library.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LibraryFile {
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
    /// The extract parameters, as (name, value) text, for `mps inspect`.
    pub params: Vec<(String, String)>,
    /// The canonical clips, in input order.
    pub clips: Vec<ClipFile>,
    /// The primitives, clip by clip, in time order.
    pub primitives: Vec<PrimitiveFile>,
}

/// One canonical clip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClipFile {
    /// File stem of the source.
    pub name: String,
    /// blake3 of the source file's bytes.
    pub source_fingerprint: [u8; 32],
    /// Frames in the source file.
    pub source_frames: u32,
    /// Source frames dropped at the start (a synthetic T-pose, or `--skip-frames`).
    pub skipped_frames: u32,
    /// Frame rate of the source.
    pub source_fps: f64,
    /// Metres per source unit.
    pub metres_per_unit: f64,
    /// Frames after resampling.
    pub frames: u32,
    /// Local translations, frames × joints, metres.
    pub translations: Vec<[f32; 3]>,
    /// Local rotations (x, y, z, w), frames × joints.
    pub rotations: Vec<[f32; 4]>,
    /// The hips' ground trajectory, one per frame.
    pub ground: Vec<GroundFrame>,
    /// Foot contacts per frame: [`CONTACT_LEFT`] | [`CONTACT_RIGHT`] bits.
    pub contacts: Vec<u8>,
    /// The clip's labels (lower-case words; `mps plan --style` picks clips by them):
    /// [`crate::labels::labels_of`] its name, or what `mps extract --labels` gave.
    pub labels: Vec<String>,
}

/// The hips on the ground at one frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroundFrame {
    /// Ground position x, metres.
    pub x: f32,
    /// Ground position z, metres.
    pub z: f32,
    /// Heading (yaw of the body's forward direction, from +z towards +x), radians,
    /// continuous over the clip (no wrap at ±π).
    pub heading_rad: f32,
    /// Height of the hips above the ground plane, metres.
    pub height_m: f32,
}

/// A motion primitive: frames `start..end` of one clip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrimitiveFile {
    /// Index into [`LibraryFile::clips`].
    pub clip: u32,
    /// First frame.
    pub start: u32,
    /// One past the last frame.
    pub end: u32,
    /// Root-mean-square residual of the quadratic fit, in pose-component units.
    pub fit_error: f32,
}

impl LibraryFile {
    /// Reads and checks a library file.
    pub fn load(path: &Path) -> Result<(Header, LibraryFile), ArtifactError> {
        let (h, lib) =
            artifact::load_versions(path, ArtifactKind::Library, OLDEST_READ..=VERSION, LibraryFile::decode_payload)?;
        lib.validate().map_err(|reason| ArtifactError::Invalid {
            path: path.to_path_buf(),
            kind: ArtifactKind::Library,
            reason,
        })?;
        Ok((h, lib))
    }

    /// Decodes a payload of format `version` (`OLDEST_READ..=VERSION`; v1 clips get the
    /// default labels of their names).
    pub fn decode_payload(version: u32, payload: &[u8]) -> Result<LibraryFile, crate::codec::CodecError> {
        match version {
            1 => crate::codec::decode::<v1::LibraryFile>(payload).map(LibraryFile::from),
            _ => crate::codec::decode(payload),
        }
    }

    /// Writes the library atomically.
    pub fn save(&self, path: &Path, fingerprint: &Fingerprint) -> std::io::Result<()> {
        artifact::save(path, ArtifactKind::Library, VERSION, fingerprint, self)
    }

    /// Checks every cross-reference and array length.
    pub fn validate(&self) -> Result<(), String> {
        validate_body(&self.skeleton, self.fps, self.hips, [self.feet, self.hip_joints], &self.clips)?;
        for (i, p) in self.primitives.iter().enumerate() {
            let Some(c) = self.clips.get(p.clip as usize) else {
                return Err(format!("primitive {i} refers to a missing clip"));
            };
            if p.start >= p.end || p.end > c.frames {
                return Err(format!("primitive {i} has frames {}..{} outside its clip", p.start, p.end));
            }
        }
        Ok(())
    }

    /// The reference skeleton (already validated by [`LibraryFile::load`]).
    pub fn reference_skeleton(&self) -> Result<Skeleton, String> {
        self.skeleton.to_skeleton().map_err(|e| e.to_string())
    }
}

/// The checks a library and a graph share: a valid skeleton, a positive frame rate,
/// joint references in range, and clip arrays of frames × joints.
pub(crate) fn validate_body(
    skeleton: &SkeletonFile,
    fps: f64,
    hips: u32,
    joint_pairs: [Option<[u32; 2]>; 2],
    clips: &[ClipFile],
) -> Result<(), String> {
    let nj = skeleton.to_skeleton().map_err(|e| e.to_string())?.len();
    if !(fps.is_finite() && fps > 0.0) {
        return Err(format!("frame rate {fps} is not positive"));
    }
    if hips as usize >= nj {
        return Err("hips joint out of range".into());
    }
    if joint_pairs.iter().flatten().any(|f| f.iter().any(|&j| j as usize >= nj)) {
        return Err("foot or hip joint out of range".into());
    }
    for (i, c) in clips.iter().enumerate() {
        let n = c.frames as usize;
        let ok = c.translations.len() == n * nj
            && c.rotations.len() == n * nj
            && c.ground.len() == n
            && c.contacts.len() == n;
        if !ok {
            return Err(format!("clip {i} ({}) has arrays of the wrong length", c.name));
        }
        if c.labels.iter().any(|l| l.is_empty() || l.contains(',') || l.chars().any(char::is_whitespace)) {
            return Err(format!("clip {i} ({}) has an empty label or one with a comma or whitespace", c.name));
        }
    }
    Ok(())
}

impl ClipFile {
    /// The clip as a working [`Clip`] on the given skeleton (f32 → f64).
    pub fn to_clip(&self, skeleton: &Skeleton, fps: f64) -> Result<Clip, String> {
        let t = self.translations.iter().map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)).collect();
        let r = self
            .rotations
            .iter()
            .map(|q| DQuat::from_xyzw(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64).normalize())
            .collect();
        Clip::new(self.name.clone(), skeleton.clone(), 1.0 / fps, t, r).map_err(|e| e.to_string())
    }
}

/// The payload types of earlier versions, decoded and converted to the current ones.
pub(crate) mod v1 {
    use super::{GroundFrame, PrimitiveFile, SkeletonFile};
    use serde::Deserialize;

    /// A v1 library: as v2 with [`ClipFile`]s without labels.
    #[derive(Deserialize)]
    pub(crate) struct LibraryFile {
        skeleton: SkeletonFile,
        fps: f64,
        hips: u32,
        hip_joints: Option<[u32; 2]>,
        feet: Option<[u32; 2]>,
        params: Vec<(String, String)>,
        clips: Vec<ClipFile>,
        primitives: Vec<PrimitiveFile>,
    }

    /// A v1 clip (v1 libraries, v2 graphs): as v2 without labels.
    #[derive(Deserialize)]
    pub(crate) struct ClipFile {
        name: String,
        source_fingerprint: [u8; 32],
        source_frames: u32,
        skipped_frames: u32,
        source_fps: f64,
        metres_per_unit: f64,
        frames: u32,
        translations: Vec<[f32; 3]>,
        rotations: Vec<[f32; 4]>,
        ground: Vec<GroundFrame>,
        contacts: Vec<u8>,
    }

    impl From<ClipFile> for super::ClipFile {
        /// The clip with the default labels of its name.
        fn from(c: ClipFile) -> super::ClipFile {
            super::ClipFile {
                labels: crate::labels::labels_of(&c.name),
                name: c.name,
                source_fingerprint: c.source_fingerprint,
                source_frames: c.source_frames,
                skipped_frames: c.skipped_frames,
                source_fps: c.source_fps,
                metres_per_unit: c.metres_per_unit,
                frames: c.frames,
                translations: c.translations,
                rotations: c.rotations,
                ground: c.ground,
                contacts: c.contacts,
            }
        }
    }

    impl From<LibraryFile> for super::LibraryFile {
        fn from(l: LibraryFile) -> super::LibraryFile {
            super::LibraryFile {
                skeleton: l.skeleton,
                fps: l.fps,
                hips: l.hips,
                hip_joints: l.hip_joints,
                feet: l.feet,
                params: l.params,
                clips: l.clips.into_iter().map(Into::into).collect(),
                primitives: l.primitives,
            }
        }
    }
}
