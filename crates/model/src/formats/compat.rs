//! The previous formats, frozen: library v1 and graph v2 (one bincode payload each),
//! read and upgraded to the working types. Never change these types: they are what those
//! files hold. Facts that the current formats store ([`ClipFacts`], the planner's
//! [`VertexSteps`]) are computed on loading, by the same functions the writers use, so
//! an old file gives the same results as a new one.

use super::graph::{GraphFile, PruningFile, VertexFile, VertexSteps};
use super::library::{ClipFacts, ClipFile, GroundFrame, LibraryFile, PrimitiveFile};
use super::skeleton::BodyFile;
use serde::{Deserialize, Serialize};

/// A clip of library v1 and graph v2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClipFileV1 {
    /// See [`ClipFile`].
    pub name: String,
    /// See [`ClipFile`].
    pub source_fingerprint: [u8; 32],
    /// See [`ClipFile`].
    pub source_frames: u32,
    /// See [`ClipFile`].
    pub skipped_frames: u32,
    /// See [`ClipFile`].
    pub source_fps: f64,
    /// See [`ClipFile`].
    pub metres_per_unit: f64,
    /// See [`ClipFile`].
    pub frames: u32,
    /// See [`ClipFile`].
    pub translations: Vec<[f32; 3]>,
    /// See [`ClipFile`].
    pub rotations: Vec<[f32; 4]>,
    /// See [`ClipFile`].
    pub ground: Vec<GroundFrame>,
    /// See [`ClipFile`].
    pub contacts: Vec<u8>,
}

/// Library format v1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LibraryFileV1 {
    /// See [`LibraryFile::body`].
    pub body: BodyFile,
    /// See [`LibraryFile`].
    pub params: Vec<(String, String)>,
    /// See [`LibraryFile`].
    pub clips: Vec<ClipFileV1>,
    /// See [`LibraryFile`].
    pub primitives: Vec<PrimitiveFile>,
}

/// Graph format v2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraphFileV2 {
    /// See [`GraphFile`].
    pub library_fingerprint: [u8; 32],
    /// See [`GraphFile::body`].
    pub body: BodyFile,
    /// See [`GraphFile`].
    pub params: Vec<(String, String)>,
    /// See [`GraphFile`].
    pub clips: Vec<ClipFileV1>,
    /// See [`GraphFile`].
    pub vertices: Vec<VertexFile>,
    /// See [`GraphFile`].
    pub offsets: Vec<u32>,
    /// See [`GraphFile`].
    pub targets: Vec<u32>,
    /// See [`GraphFile`].
    pub weights: Vec<f32>,
    /// See [`GraphFile`].
    pub costs: Vec<f32>,
    /// See [`GraphFile`].
    pub natural: Vec<u32>,
    /// See [`GraphFile`].
    pub pruning: PruningFile,
}

/// The current clip record of an old clip, labelled by the default rule of its name
/// ([`crate::labels::labels_of`]), its facts computed (a skeleton that does not
/// validate gets none: the file's validation then refuses it).
fn upgrade_clips(clips: Vec<ClipFileV1>, body: &BodyFile) -> Vec<ClipFile> {
    let BodyFile { skeleton, fps, hips, feet, .. } = body;
    let (fps, hips, feet) = (*fps, *hips, *feet);
    let sk = skeleton.to_skeleton().ok();
    clips
        .into_iter()
        .map(|c| {
            let facts = match &sk {
                Some(sk) => ClipFacts::of(sk, hips as usize, feet, fps, &c.translations, &c.rotations),
                None => ClipFacts::default(),
            };
            ClipFile {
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
                facts,
            }
        })
        .collect()
}

impl LibraryFileV1 {
    /// The working library.
    pub fn upgrade(self) -> LibraryFile {
        let clips = upgrade_clips(self.clips, &self.body);
        LibraryFile { body: self.body, params: self.params, clips, primitives: self.primitives }
    }
}

impl GraphFileV2 {
    /// The working graph (the planner's steps derived from the clips' ground tracks).
    pub fn upgrade(self) -> GraphFile {
        let clips = upgrade_clips(self.clips, &self.body);
        let steps = VertexSteps::derive(&clips, &self.vertices, self.body.fps);
        GraphFile {
            library_fingerprint: self.library_fingerprint,
            body: self.body,
            params: self.params,
            clips,
            vertices: self.vertices,
            offsets: self.offsets,
            targets: self.targets,
            weights: self.weights,
            costs: self.costs,
            natural: self.natural,
            pruning: self.pruning,
            steps,
            straight: None,
            ladder: None,
        }
    }
}
