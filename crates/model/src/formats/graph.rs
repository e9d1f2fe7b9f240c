//! The motion graph (`.mpsgraph`), written by `mps graph`, read by `mps plan` and
//! `mps assemble`.
//!
//! Self-contained (SPEC §2): besides the vertices (primitives) and weighted edges it
//! carries every canonical clip's frames and per-frame data, the skeleton and the feet, so
//! planning and assembling never need the library. Edges are stored as compressed sparse
//! rows: the successors of vertex `i` are `targets[offsets[i]..offsets[i + 1]]`, sorted by
//! target index, with the matching `weights` (the paper's P(MP_j | MP_i), each row summing
//! to 1) and `costs` (what the transition costs the planner, in the graph's cost model:
//! the paper's −lg P, or the visible junction; see the graph-build crate's `cost`
//! module). Version 2 added `costs`; version 3 the clips' `labels` (a v2 graph still
//! reads, its clips labelled by the default rule of their names).

use super::library::ClipFile;
use super::skeleton::SkeletonFile;
use crate::artifact::{self, ArtifactError, ArtifactKind, Header};
use crate::fingerprint::Fingerprint;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The graph format version this build writes.
pub const VERSION: u32 = 3;

/// The oldest graph format version this build reads (v2: clips without labels).
pub const OLDEST_READ: u32 = 2;

/// "No natural successor" in [`GraphFile::natural`].
pub const NO_VERTEX: u32 = u32::MAX;

/// The whole graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraphFile {
    /// Fingerprint of the library it was built from.
    pub library_fingerprint: [u8; 32],
    /// The reference skeleton (metres).
    pub skeleton: SkeletonFile,
    /// Frames per second of every clip.
    pub fps: f64,
    /// The hips joint.
    pub hips: u32,
    /// Left and right hip joints defining the facing, if known.
    pub hip_joints: Option<[u32; 2]>,
    /// Left and right foot contact points, if known.
    pub feet: Option<[u32; 2]>,
    /// The graph-build parameters, as (name, value) text.
    pub params: Vec<(String, String)>,
    /// The canonical clips (the library's, unchanged), for frames and per-frame data.
    pub clips: Vec<ClipFile>,
    /// The vertices: primitives that survived pruning.
    pub vertices: Vec<VertexFile>,
    /// Row starts into `targets`/`weights`; `vertices.len() + 1` entries.
    pub offsets: Vec<u32>,
    /// Successor vertex of each edge.
    pub targets: Vec<u32>,
    /// P(target | source) of each edge; each row sums to 1.
    pub weights: Vec<f32>,
    /// The planner's transition cost of each edge (≥ 0; the graph's `costs` parameter
    /// names the model).
    pub costs: Vec<f32>,
    /// Each vertex's natural successor (the next primitive of its clip), or [`NO_VERTEX`].
    pub natural: Vec<u32>,
    /// What pruning removed.
    pub pruning: PruningFile,
}

/// One vertex: a primitive, frames `start..end` of clip `clip`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VertexFile {
    /// Index into [`GraphFile::clips`].
    pub clip: u32,
    /// First frame.
    pub start: u32,
    /// One past the last frame.
    pub end: u32,
    /// Index of the primitive in the library.
    pub primitive: u32,
}

impl VertexFile {
    /// The frames a vertex contributes to a synthesized motion: `start` through `end`
    /// inclusive, i.e. its own frames plus the first frame of its natural successor
    /// (clipped at the clip's end).
    ///
    /// Paper §4.2 joins primitives by letting the first frame of the next primitive
    /// replace the last frame of the motion so far. Our primitives tile a clip without
    /// sharing frames, so the frame that gets replaced must be the one the next primitive
    /// stands in for: the frame right after this primitive. Then a natural successor
    /// replaces a frame with itself and the source clip is reproduced exactly, and any
    /// other successor MP_j — chosen because the frames before it resemble the end of
    /// this one (paper §3.2) — takes the place of the frame it resembles.
    pub fn play_range(&self, clip_frames: u32) -> std::ops::Range<usize> {
        self.start as usize..(self.end + 1).min(clip_frames) as usize
    }
}

/// What pruning removed.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PruningFile {
    /// Primitives in the library.
    pub primitives_before: u32,
    /// Per clip (name), the number of its primitives dropped, for clips that lost any.
    pub dropped_by_clip: Vec<(String, u32)>,
}

impl GraphFile {
    /// Reads and checks a graph file.
    pub fn load(path: &Path) -> Result<(Header, GraphFile), ArtifactError> {
        let (h, g) =
            artifact::load_versions(path, ArtifactKind::Graph, OLDEST_READ..=VERSION, GraphFile::decode_payload)?;
        g.validate().map_err(|reason| ArtifactError::Invalid {
            path: path.to_path_buf(),
            kind: ArtifactKind::Graph,
            reason,
        })?;
        Ok((h, g))
    }

    /// Decodes a payload of format `version` (`OLDEST_READ..=VERSION`; v2 clips get the
    /// default labels of their names).
    pub fn decode_payload(version: u32, payload: &[u8]) -> Result<GraphFile, crate::codec::CodecError> {
        match version {
            2 => crate::codec::decode::<v2::GraphFile>(payload).map(GraphFile::from),
            _ => crate::codec::decode(payload),
        }
    }

    /// Writes the graph atomically.
    pub fn save(&self, path: &Path, fingerprint: &Fingerprint) -> std::io::Result<()> {
        artifact::save(path, ArtifactKind::Graph, VERSION, fingerprint, self)
    }

    /// The successors of vertex `i` and their weights.
    pub fn successors(&self, i: usize) -> (&[u32], &[f32]) {
        let (a, b) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        (&self.targets[a..b], &self.weights[a..b])
    }

    /// Checks every index and length, so consumers may index without checks.
    pub fn validate(&self) -> Result<(), String> {
        super::library::validate_body(&self.skeleton, self.fps, self.hips, [self.feet, self.hip_joints], &self.clips)?;
        let nv = self.vertices.len();
        for (i, v) in self.vertices.iter().enumerate() {
            let Some(c) = self.clips.get(v.clip as usize) else {
                return Err(format!("vertex {i} refers to a missing clip"));
            };
            if v.start >= v.end || v.end > c.frames {
                return Err(format!("vertex {i} has frames {}..{} outside its clip", v.start, v.end));
            }
        }
        if self.offsets.len() != nv + 1 || self.offsets.first() != Some(&0) {
            return Err("edge offsets do not match the vertices".into());
        }
        if self.offsets.windows(2).any(|w| w[0] > w[1]) || self.offsets[nv] as usize != self.targets.len() {
            return Err("edge offsets are not increasing or do not end at the edge count".into());
        }
        if self.weights.len() != self.targets.len()
            || self.costs.len() != self.targets.len()
            || self.natural.len() != nv
        {
            return Err("edge arrays have different lengths".into());
        }
        if self.targets.iter().any(|&t| t as usize >= nv) {
            return Err("an edge points to a missing vertex".into());
        }
        if self.natural.iter().any(|&t| t != NO_VERTEX && t as usize >= nv) {
            return Err("a natural successor is a missing vertex".into());
        }
        if self.weights.iter().any(|w| !(w.is_finite() && *w > 0.0 && *w <= 1.0 + 1e-5)) {
            return Err("an edge weight is not a probability in (0, 1]".into());
        }
        if self.costs.iter().any(|c| !(c.is_finite() && *c >= 0.0)) {
            return Err("an edge cost is not a non-negative number".into());
        }
        Ok(())
    }
}

/// The payload types of earlier versions, decoded and converted to the current ones.
mod v2 {
    use super::{PruningFile, SkeletonFile, VertexFile};
    use crate::formats::library::v1::ClipFile;
    use serde::Deserialize;

    /// A v2 graph: as v3 with clips without labels.
    #[derive(Deserialize)]
    pub(super) struct GraphFile {
        library_fingerprint: [u8; 32],
        skeleton: SkeletonFile,
        fps: f64,
        hips: u32,
        hip_joints: Option<[u32; 2]>,
        feet: Option<[u32; 2]>,
        params: Vec<(String, String)>,
        clips: Vec<ClipFile>,
        vertices: Vec<VertexFile>,
        offsets: Vec<u32>,
        targets: Vec<u32>,
        weights: Vec<f32>,
        costs: Vec<f32>,
        natural: Vec<u32>,
        pruning: PruningFile,
    }

    impl From<GraphFile> for super::GraphFile {
        fn from(g: GraphFile) -> super::GraphFile {
            super::GraphFile {
                library_fingerprint: g.library_fingerprint,
                skeleton: g.skeleton,
                fps: g.fps,
                hips: g.hips,
                hip_joints: g.hip_joints,
                feet: g.feet,
                params: g.params,
                clips: g.clips.into_iter().map(Into::into).collect(),
                vertices: g.vertices,
                offsets: g.offsets,
                targets: g.targets,
                weights: g.weights,
                costs: g.costs,
                natural: g.natural,
                pruning: g.pruning,
            }
        }
    }
}
