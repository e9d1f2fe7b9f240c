//! The primitive library (`.mpslib`), written by `mps extract`, read by `mps graph`.
//!
//! It holds the reference skeleton, every canonical clip (metres, y up, one frame rate),
//! the per-frame data later stages need (the hips' ground position and heading, foot
//! contacts), per-clip facts computed once ([`ClipFacts`]) and the motion primitives
//! (paper §3.1) as frame ranges of those clips.
//!
//! Version 2 is sectioned ([`crate::sections`]): `meta` (bincode [`LibraryMeta`]), the
//! clip sections the graph shares ([`super::clips`]: `clip`, the records, and one `fram`
//! section of frames per clip) and `prim` (bincode primitives). Version 1 (one bincode
//! payload, [`super::compat::LibraryFileV1`]) still reads, its facts computed on loading.

use super::clips;
use super::skeleton::BodyFile;
use crate::artifact::{self, ArtifactError, ArtifactKind, Header};
use crate::clip::Clip;
use crate::fingerprint::Fingerprint;
use crate::sections::{SectionedFile, Tag};
use crate::skeleton::Skeleton;
use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The library format version this build writes.
///
/// v2: sectioned, memory-mapped; clips carry [`ClipFacts`].
pub const VERSION: u32 = 2;
/// The oldest library format version this build reads.
pub const OLDEST_VERSION: u32 = 1;

const META: Tag = Tag::one(*b"meta");
const PRIMITIVES: Tag = Tag::one(*b"prim");

/// Bit of [`ClipFile::contacts`] for the left foot.
pub const CONTACT_LEFT: u8 = 1;
/// Bit of [`ClipFile::contacts`] for the right foot.
pub const CONTACT_RIGHT: u8 = 2;

/// The whole library (the working form; on disk it is [`LibraryMeta`] and sections).
#[derive(Debug, Clone, PartialEq)]
pub struct LibraryFile {
    /// The skeleton, frame rate and joints every clip shares.
    pub body: BodyFile,
    /// The extract parameters, as (name, value) text, for `mps inspect`.
    pub params: Vec<(String, String)>,
    /// The canonical clips, in input order.
    pub clips: Vec<ClipFile>,
    /// The primitives, clip by clip, in time order.
    pub primitives: Vec<PrimitiveFile>,
}

/// The library's small fields: its `meta` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LibraryMeta {
    /// See [`LibraryFile::body`].
    pub body: BodyFile,
    /// See [`LibraryFile::params`].
    pub params: Vec<(String, String)>,
}

/// Facts about one clip that later stages need, computed once when the library is made
/// ([`ClipFacts::of`]) instead of by forward kinematics over the clip on every run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ClipFacts {
    /// The clip's leg length: the lengths of its bones from just below the hips down to
    /// each foot, both legs summed, from its first frame's local translations, metres
    /// (0 without feet). Assembly scales a clip's hips height by the reference skeleton's
    /// over this.
    pub leg_length_m: f64,
    /// The fastest horizontal speed of either foot's contact point over the clip, in the
    /// clip's own world, m/s (0 without feet or with one frame).
    pub foot_speed_max_m_per_s: f64,
}

/// One canonical clip: the record in the shared `clip` section (every field but the
/// per-frame arrays, which have a `fram` section per clip, see [`super::clips`]).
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
    /// Facts computed once from the frames.
    pub facts: ClipFacts,
    /// The clip's labels (lower-case words; `mps plan --style` picks clips by them):
    /// [`crate::labels::labels_of`] its name, or what `mps extract --labels` gave.
    pub labels: Vec<String>,
}

impl ClipFacts {
    /// The facts of a clip of `frames` frames with these local translations and
    /// rotations (frames × joints) on `skeleton` (the reference hierarchy), with the hips
    /// joint `hips` and the feet `feet`.
    pub fn of(
        skeleton: &Skeleton,
        hips: usize,
        feet: Option<[u32; 2]>,
        fps: f64,
        translations: &[[f32; 3]],
        rotations: &[[f32; 4]],
    ) -> ClipFacts {
        let Some(feet) = feet else { return ClipFacts::default() };
        let nj = skeleton.len();
        if nj == 0 || translations.len() < nj {
            return ClipFacts::default();
        }
        let feet = [feet[0] as usize, feet[1] as usize];
        // The joints from a foot up to just below the hips.
        let chain = |foot: usize| {
            let mut c = Vec::new();
            let mut j = foot;
            while j != hips {
                c.push(j);
                match skeleton.joints().get(j).and_then(|jt| jt.parent) {
                    Some(p) => j = p,
                    None => break,
                }
            }
            c
        };
        let leg_length_m = feet
            .iter()
            .flat_map(|&f| chain(f))
            .filter_map(|j| translations.get(j))
            .map(|t| (t[0] as f64).hypot(t[1] as f64).hypot(t[2] as f64))
            .sum();
        let mut fastest: f64 = 0.0;
        let mut world = Vec::with_capacity(nj);
        let mut last: Option<[DVec3; 2]> = None;
        for (t, r) in translations.chunks_exact(nj).zip(rotations.chunks_exact(nj)) {
            let t: Vec<DVec3> = t.iter().map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)).collect();
            let r: Vec<DQuat> = r
                .iter()
                .map(|q| DQuat::from_xyzw(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64).normalize())
                .collect();
            crate::clip::forward_kinematics(skeleton, &t, &r, &mut world);
            let (Some(a), Some(b)) = (world.get(feet[0]), world.get(feet[1])) else { break };
            let now = [a.1, b.1];
            if let Some(before) = last {
                for (a, b) in before.iter().zip(&now) {
                    fastest = fastest.max((b.x - a.x).hypot(b.z - a.z) * fps);
                }
            }
            last = Some(now);
        }
        ClipFacts { leg_length_m, foot_speed_max_m_per_s: fastest }
    }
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
    /// Reads and checks a library file (format v1 or v2).
    pub fn load(path: &Path) -> Result<(Header, LibraryFile), ArtifactError> {
        let bytes_head = artifact::read_head(path)?;
        let header = artifact::decode_header(path, &bytes_head)?;
        let lib = match header.format_version {
            1 if header.kind == ArtifactKind::Library => {
                let (_, old): (Header, super::compat::LibraryFileV1) = artifact::load(path, ArtifactKind::Library, 1)?;
                old.upgrade()
            }
            _ => {
                let file = SectionedFile::open(path, ArtifactKind::Library, VERSION)
                    .map_err(|e| e.readable(OLDEST_VERSION))?;
                let meta: LibraryMeta = file.decode(META)?;
                let nj = meta.body.skeleton.joints.len();
                let clips = clips::read(&file, nj, &|_| true)?;
                let primitives = file.decode(PRIMITIVES)?;
                let LibraryMeta { body, params } = meta;
                LibraryFile { body, params, clips, primitives }
            }
        };
        lib.validate().map_err(ArtifactError::invalid(path, ArtifactKind::Library))?;
        Ok((header, lib))
    }

    /// Writes the library atomically (format v2), streaming the frames.
    pub fn save(&self, path: &Path, fingerprint: &Fingerprint) -> std::io::Result<()> {
        let meta = LibraryMeta { body: self.body.clone(), params: self.params.clone() };
        let n = 2 + clips::section_count(&self.clips);
        crate::sections::save(path, ArtifactKind::Library, VERSION, fingerprint, n, &mut |s| {
            s.bincode(META, &meta)?;
            clips::write(s, &self.clips)?;
            s.bincode(PRIMITIVES, &self.primitives)
        })
    }

    /// Checks every cross-reference and array length.
    pub fn validate(&self) -> Result<(), String> {
        validate_body(&self.body, &self.clips, false)?;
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
        self.body.skeleton.to_skeleton().map_err(|e| e.to_string())
    }
}

/// The checks a library and a graph share: a valid skeleton, a positive frame rate,
/// joint references in range, and clip arrays of frames × joints.
///
/// With `partial`, a clip may also have no per-frame arrays at all (a graph loaded
/// without the frames of that clip, see [`super::graph::Frames`]).
pub(crate) fn validate_body(body: &BodyFile, clips: &[ClipFile], partial: bool) -> Result<(), String> {
    let BodyFile { skeleton, fps, hips, hip_joints, feet } = body;
    let (fps, hips, joint_pairs) = (*fps, *hips, [*feet, *hip_joints]);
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
        let absent = partial && !c.has_frames();
        if !ok && !absent {
            return Err(format!("clip {i} ({}) has arrays of the wrong length", c.name));
        }
        if c.labels.iter().any(|l| l.is_empty() || l.contains(',') || l.chars().any(char::is_whitespace)) {
            return Err(format!("clip {i} ({}) has an empty label or one with a comma or whitespace", c.name));
        }
    }
    Ok(())
}

impl ClipFile {
    /// False for a clip whose frames were not loaded (see [`super::graph::Frames`]).
    pub fn has_frames(&self) -> bool {
        !(self.translations.is_empty()
            && self.rotations.is_empty()
            && self.ground.is_empty()
            && self.contacts.is_empty())
            || self.frames == 0
    }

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
