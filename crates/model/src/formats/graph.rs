//! The motion graph (`.mpsgraph`), written by `mps graph`, read by `mps plan` and
//! `mps assemble`.
//!
//! Self-contained (docs/CLI.md#artifacts): besides the vertices (primitives) and weighted edges it
//! carries every canonical clip's frames and per-frame data, the skeleton and the feet, so
//! planning and assembling never need the library. Edges are stored as compressed sparse
//! rows: the successors of vertex `i` are `targets[offsets[i]..offsets[i + 1]]`, sorted by
//! target index, with the matching `weights` (the paper's P(MP_j | MP_i), each row summing
//! to 1) and `costs` (what the transition costs the planner, in the graph's cost model:
//! the paper's −lg P, or the visible junction; see the graph-build crate's `cost`
//! module). It also carries what the planner needs per vertex, computed once when the
//! graph is built ([`VertexSteps`]), so that planning never reads a frame.
//!
//! Version 2 added `costs`. Version 3 is sectioned ([`crate::sections`]), each section
//! verified on first use, so a reader maps the file and touches only what it needs:
//!
//! | section | content | read by |
//! | --- | --- | --- |
//! | `meta` | bincode [`GraphMeta`]: skeleton, fps, joints, parameters, pruning, counts | all |
//! | `clip` | bincode clip records without frames ([`super::clips`]) | all |
//! | `fram` #i | clip i's frames, ground track and contacts (little-endian arrays) | assemble (its plan's clips) |
//! | `vert` | vertices: clip, start, end, primitive (u32 × 4 each) | all |
//! | `offs`, `targ` | CSR row starts (vertices + 1) and edge targets (u32) | plan, inspect |
//! | `wght`, `cost` | per-edge P(MP_j | MP_i) and transition cost (f32) | plan (cost), inspect |
//! | `natu` | natural successor per vertex (u32) | inspect |
//! | `stpi`, `stfw`, `sttu` | [`VertexSteps`]: step starts (u32), forward progress and own turning per step (f64) | plan |
//! | `strm`, `strx`, `strt` #i | optional [`StraightTable`]: bincode [`StraightMeta`], potentials (f64 per vertex), the table's rows in chunks of [`STRAIGHT_CHUNK`] levels (f32, level-major) | plan (straight routes: the chunks their length needs) |
//! | `ladm`, `ladx` #i | optional [`RatioLadder`]: bincode [`LadderMeta`], rung i's potentials (f64 per vertex) | plan (routes whose curvature varies) |
//!
//! Version 2 (one bincode payload, [`super::compat::GraphFileV2`]) still reads.

use super::clips;
use super::library::ClipFile;
use super::skeleton::BodyFile;
use crate::artifact::{self, ArtifactError, ArtifactKind, Header};
use crate::fingerprint::Fingerprint;
use crate::sections::{write_le, SectionedFile, Tag};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// The graph format version this build writes.
pub const VERSION: u32 = 3;
/// The oldest graph format version this build reads.
pub const OLDEST_VERSION: u32 = 2;

const META: Tag = Tag::one(*b"meta");
const VERTICES: Tag = Tag::one(*b"vert");
const OFFSETS: Tag = Tag::one(*b"offs");
const TARGETS: Tag = Tag::one(*b"targ");
const WEIGHTS: Tag = Tag::one(*b"wght");
const COSTS: Tag = Tag::one(*b"cost");
const NATURAL: Tag = Tag::one(*b"natu");
const STEP_START: Tag = Tag::one(*b"stpi");
const STEP_FORWARD: Tag = Tag::one(*b"stfw");
const STEP_TURN: Tag = Tag::one(*b"sttu");
const STRAIGHT_META: Tag = Tag::one(*b"strm");
const STRAIGHT_POTENTIAL: Tag = Tag::one(*b"strx");
/// Chunk i of the straight-route table: levels `i·STRAIGHT_CHUNK..(i + 1)·STRAIGHT_CHUNK`.
const fn straight_chunk(i: usize) -> Tag {
    Tag::nth(*b"strt", i as u32)
}
const LADDER_META: Tag = Tag::one(*b"ladm");
/// Rung i's potentials of the ratio ladder.
const fn ladder_potential(i: usize) -> Tag {
    Tag::nth(*b"ladx", i as u32)
}
/// Levels per section of the straight-route table: a plan reads the chunks up to its
/// route's length only.
pub const STRAIGHT_CHUNK: usize = 10;

/// "No natural successor" in [`GraphFile::natural`].
pub const NO_VERTEX: u32 = u32::MAX;

/// The whole graph (the working form; on disk it is [`GraphMeta`] and sections).
#[derive(Debug, Clone, PartialEq)]
pub struct GraphFile {
    /// Fingerprint of the library it was built from.
    pub library_fingerprint: [u8; 32],
    /// The reference skeleton (metres), the frame rate and the joints every clip shares.
    pub body: BodyFile,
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
    /// Per vertex, the planner's steps ([`VertexSteps::derive`]).
    pub steps: VertexSteps,
    /// The planner's heuristic for straight routes, computed once when the graph was
    /// built (optional; absent in files written before it and in v2 files).
    pub straight: Option<Arc<StraightTable>>,
    /// The planner's cost-per-metre bound for a ladder of curvature ranges, computed once
    /// when the graph was built (optional; absent in files written before it).
    pub ladder: Option<Arc<RatioLadder>>,
}

/// The planner's least cost per metre λ and potentials for routes whose curvature stays
/// within `[−K, K]`, for a ladder of K (the planner crate's `heuristic` module computes and
/// uses it): with the fitness bounds of such a range they depend on the graph alone.
/// Valid only for the code that made it (`meta.code`) and the parameters it records.
#[derive(Debug, Clone, PartialEq)]
pub struct RatioLadder {
    /// The small fields.
    pub meta: LadderMeta,
    /// Per rung, the potential per vertex.
    pub potentials: Vec<Vec<f64>>,
}

/// [`RatioLadder`]'s small fields: its `ladm` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LadderMeta {
    /// The producing code ([`crate::build::code_id`]).
    pub code: String,
    /// The fitness scale σ it was computed for, radians.
    pub fitness_scale_rad: f64,
    /// Whether its transition costs are per metre (the planner's default basis).
    pub per_metre: bool,
    /// Per rung, the curvature bound K, per metre (increasing).
    pub kappas: Vec<f64>,
    /// Per rung, the least cost per metre λ.
    pub lambdas: Vec<f64>,
}

/// The planner's A* heuristic for a straight route, precomputed with the graph because on
/// a straight line it does not depend on the route (the planner crate's `heuristic`
/// module computes and uses it): the least cost per metre λ, the potentials, and the
/// first `levels + 1` rows of the table over distance levels (a reader may load fewer:
/// [`StraightTable::rows`]). Valid only for the code that made it (`code`) and the
/// parameters it records; a planner with other code or parameters ignores it and
/// computes its own.
#[derive(Debug, Clone, PartialEq)]
pub struct StraightTable {
    /// The small fields.
    pub meta: StraightMeta,
    /// Potential per vertex.
    pub potential: Vec<f64>,
    /// The rows loaded, level-major: `rows × vertices` values, at most `levels + 1` rows.
    pub table: Vec<f32>,
}

impl StraightTable {
    /// Number of rows loaded (levels 0 to `rows − 1`).
    pub fn rows(&self) -> usize {
        self.table.len().checked_div(self.potential.len()).unwrap_or(0)
    }
}

/// Which parts of the edges a graph reader loads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Edges {
    /// None (nor the planner's steps).
    None,
    /// Rows, targets, costs, natural successors and the planner's steps: not the weights.
    Costs,
    /// All.
    All,
}

/// Which rows of the straight-route table a graph reader loads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StraightRows {
    /// None (the table is left out).
    None,
    /// Levels 0 to this one (whole chunks; fewer if fewer are stored).
    UpTo(usize),
    /// All.
    All,
}

/// [`StraightTable`]'s small fields: its `strm` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StraightMeta {
    /// The producing code ([`crate::build::code_id`]).
    pub code: String,
    /// The fitness scale σ it was computed for, radians.
    pub fitness_scale_rad: f64,
    /// Whether its transition costs are per metre (the planner's default basis).
    pub per_metre: bool,
    /// The table's distance step, metres.
    pub step_m: f64,
    /// The highest level stored.
    pub levels: u32,
    /// Least cost per metre λ.
    pub lambda: f64,
}

/// The graph's small fields: its `meta` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraphMeta {
    /// See [`GraphFile::library_fingerprint`].
    pub library_fingerprint: [u8; 32],
    /// See [`GraphFile::body`].
    pub body: BodyFile,
    /// See [`GraphFile::params`].
    pub params: Vec<(String, String)>,
    /// See [`GraphFile::pruning`].
    pub pruning: PruningFile,
    /// Number of vertices.
    pub vertices: u64,
    /// Number of edges.
    pub edges: u64,
    /// Number of planner steps ([`VertexSteps`]).
    pub steps: u64,
}

/// What the planner needs of each vertex, computed once when the graph is built: the
/// frames a vertex adds after its first ([`VertexFile::play_range`]: its first frame
/// replaces the last frame so far, paper §4.2), each with the forward progress and the
/// clip's own turning of [`crate::locomotion`] at that frame. The steps of vertex `v` are
/// `start[v]..start[v + 1]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VertexSteps {
    /// Where each vertex's steps start (vertices + 1 entries).
    pub start: Vec<u32>,
    /// Forward progress of each step, metres.
    pub forward_m: Arc<Vec<f64>>,
    /// The clip's own turning in each step, radians.
    pub turn_rad: Arc<Vec<f64>>,
}

impl VertexSteps {
    /// The steps of these vertices of these clips (whose ground tracks are loaded).
    pub fn derive(clips: &[ClipFile], vertices: &[VertexFile], fps: f64) -> VertexSteps {
        let locos: Vec<_> = clips.iter().map(|c| crate::locomotion::locomotion(&c.ground, fps)).collect();
        let mut start = Vec::with_capacity(vertices.len() + 1);
        let (mut forward_m, mut turn_rad) = (Vec::new(), Vec::new());
        for v in vertices {
            start.push(forward_m.len() as u32);
            let (Some(loco), Some(clip)) = (locos.get(v.clip as usize), clips.get(v.clip as usize)) else { continue };
            let frames = v.play_range(clip.frames);
            for f in frames.start + 1..frames.end {
                forward_m.push(loco.forward_m.get(f).copied().unwrap_or(0.0));
                turn_rad.push(loco.turn_rad.get(f).copied().unwrap_or(0.0));
            }
        }
        start.push(forward_m.len() as u32);
        VertexSteps { start, forward_m: Arc::new(forward_m), turn_rad: Arc::new(turn_rad) }
    }
}

/// Which clips' frames a graph reader loads ([`GraphFile::load_with`]); the others keep
/// their records with empty per-frame arrays.
#[derive(Debug, Clone, Copy)]
pub enum Frames<'a> {
    /// Every clip's (graph v2 files always load all).
    All,
    /// None: what `mps plan` and `mps inspect` need.
    None,
    /// The clips of these vertices: what `mps assemble` needs for a plan.
    OfVertices(&'a [u32]),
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
    /// Reads and checks a graph file (format v2 or v3) with every clip's frames.
    pub fn load(path: &Path) -> Result<(Header, GraphFile), ArtifactError> {
        Self::load_with(path, Frames::All)
    }

    /// Reads and checks a graph file, loading the frames of the clips `frames` says.
    pub fn load_with(path: &Path, frames: Frames) -> Result<(Header, GraphFile), ArtifactError> {
        Self::load_parts(path, frames, Edges::All, StraightRows::All)
    }

    /// What `mps plan` needs for one route: no frames, the edges without their
    /// probabilities (`weights` is left empty: the planner prices edges by `costs`), and
    /// of the straight-route table the rows `straight` says (a straight route's length
    /// needs the levels up to it).
    pub fn load_for_plan(path: &Path, straight: StraightRows) -> Result<(Header, GraphFile), ArtifactError> {
        Self::load_parts(path, Frames::None, Edges::Costs, straight)
    }

    /// What `mps assemble` needs: the vertices, the clip records and the frames of the
    /// clips of `vertices`, without the edges and the planner's steps (a v3 file's edge
    /// and step sections are not read; those arrays are left empty).
    pub fn load_for_assembly(path: &Path, vertices: &[u32]) -> Result<(Header, GraphFile), ArtifactError> {
        Self::load_parts(path, Frames::OfVertices(vertices), Edges::None, StraightRows::None)
    }

    fn load_parts(
        path: &Path,
        frames: Frames,
        edges: Edges,
        straight: StraightRows,
    ) -> Result<(Header, GraphFile), ArtifactError> {
        let head = artifact::read_head(path)?;
        let header = artifact::decode_header(path, &head)?;
        let (g, partial) = match header.format_version {
            2 if header.kind == ArtifactKind::Graph => {
                let (_, old): (Header, super::compat::GraphFileV2) = artifact::load(path, ArtifactKind::Graph, 2)?;
                (old.upgrade(), false)
            }
            _ => {
                let file =
                    SectionedFile::open(path, ArtifactKind::Graph, VERSION).map_err(|e| e.readable(OLDEST_VERSION))?;
                (Self::read_sections(&file, frames, edges, straight)?, !matches!(frames, Frames::All))
            }
        };
        // (A v2 file always has every part.)
        let edges = if g.offsets.is_empty() {
            edges
        } else if g.weights.is_empty() {
            Edges::Costs
        } else {
            Edges::All
        };
        g.validate_loaded(partial, edges).map_err(ArtifactError::invalid(path, ArtifactKind::Graph))?;
        Ok((header, g))
    }

    fn read_sections(
        file: &SectionedFile,
        frames: Frames,
        edges: Edges,
        straight: StraightRows,
    ) -> Result<GraphFile, ArtifactError> {
        let meta: GraphMeta = file.decode(META)?;
        let too_big = |what: &str| file.invalid(format!("{what} count does not fit in memory"));
        let nv = usize::try_from(meta.vertices).map_err(|_| too_big("vertex"))?;
        let ne = usize::try_from(meta.edges).map_err(|_| too_big("edge"))?;
        let ns = usize::try_from(meta.steps).map_err(|_| too_big("step"))?;
        let vertices: Vec<VertexFile> = file
            .array(VERTICES, nv.checked_mul(4).ok_or_else(|| too_big("vertex"))?, u32::from_le_bytes)?
            .chunks_exact(4)
            .filter_map(|v| <[u32; 4]>::try_from(v).ok())
            .map(|[clip, start, end, primitive]| VertexFile { clip, start, end, primitive })
            .collect();
        let mut wanted: Vec<bool> = Vec::new();
        if let Frames::OfVertices(vs) = frames {
            for &v in vs {
                if let Some(c) = vertices.get(v as usize).map(|v| v.clip as usize) {
                    if wanted.len() <= c {
                        wanted.resize(c + 1, false);
                    }
                    if let Some(w) = wanted.get_mut(c) {
                        *w = true;
                    }
                }
            }
        }
        let load = |i: usize| match frames {
            Frames::All => true,
            Frames::None => false,
            Frames::OfVertices(_) => wanted.get(i).copied().unwrap_or(false),
        };
        let clips = clips::read(file, meta.body.skeleton.joints.len(), &load)?;
        let GraphMeta { library_fingerprint, body, params, pruning, .. } = meta;
        if edges == Edges::None {
            return Ok(GraphFile {
                library_fingerprint,
                body,
                params,
                clips,
                vertices,
                offsets: Vec::new(),
                targets: Vec::new(),
                weights: Vec::new(),
                costs: Vec::new(),
                natural: Vec::new(),
                pruning,
                steps: VertexSteps::default(),
                straight: None,
                ladder: None,
            });
        }
        let straight = match straight {
            _ if !file.has(STRAIGHT_META) => None,
            StraightRows::None => None,
            StraightRows::UpTo(_) | StraightRows::All => {
                let meta: StraightMeta = file.decode(STRAIGHT_META)?;
                let stored = (meta.levels as usize).saturating_add(1);
                let want = match straight {
                    StraightRows::UpTo(level) => level.saturating_add(1).min(stored),
                    _ => stored,
                };
                let potential = file.array(STRAIGHT_POTENTIAL, nv, f64::from_le_bytes)?;
                let mut table = Vec::new();
                for i in 0..want.div_ceil(STRAIGHT_CHUNK) {
                    let rows = STRAIGHT_CHUNK.min(stored - i * STRAIGHT_CHUNK);
                    let cells = rows.checked_mul(nv).ok_or_else(|| too_big("straight table"))?;
                    table.extend(file.array(straight_chunk(i), cells, f32::from_le_bytes)?);
                }
                Some(Arc::new(StraightTable { meta, potential, table }))
            }
        };
        let ladder = if file.has(LADDER_META) {
            let meta: LadderMeta = file.decode(LADDER_META)?;
            if meta.kappas.len() != meta.lambdas.len() {
                return Err(file.invalid("the ratio ladder's rungs do not match".into()));
            }
            let potentials = (0..meta.kappas.len())
                .map(|i| file.array(ladder_potential(i), nv, f64::from_le_bytes))
                .collect::<Result<Vec<_>, _>>()?;
            Some(Arc::new(RatioLadder { meta, potentials }))
        } else {
            None
        };
        let steps = VertexSteps {
            start: file.array(STEP_START, nv + 1, u32::from_le_bytes)?,
            forward_m: Arc::new(file.array(STEP_FORWARD, ns, f64::from_le_bytes)?),
            turn_rad: Arc::new(file.array(STEP_TURN, ns, f64::from_le_bytes)?),
        };
        Ok(GraphFile {
            library_fingerprint,
            body,
            params,
            clips,
            vertices,
            offsets: file.array(OFFSETS, nv + 1, u32::from_le_bytes)?,
            targets: file.array(TARGETS, ne, u32::from_le_bytes)?,
            weights: if edges == Edges::All { file.array(WEIGHTS, ne, f32::from_le_bytes)? } else { Vec::new() },
            costs: file.array(COSTS, ne, f32::from_le_bytes)?,
            natural: file.array(NATURAL, nv, u32::from_le_bytes)?,
            pruning,
            steps,
            straight,
            ladder,
        })
    }

    /// Writes the graph atomically (format v3), streaming the frames.
    pub fn save(&self, path: &Path, fingerprint: &Fingerprint) -> std::io::Result<()> {
        let meta = GraphMeta {
            library_fingerprint: self.library_fingerprint,
            body: self.body.clone(),
            params: self.params.clone(),
            pruning: self.pruning.clone(),
            vertices: self.vertices.len() as u64,
            edges: self.targets.len() as u64,
            steps: self.steps.forward_m.len() as u64,
        };
        let chunks = |t: &StraightTable| t.rows().div_ceil(STRAIGHT_CHUNK);
        let n = 10
            + clips::section_count(&self.clips)
            + self.straight.as_deref().map_or(0, |t| 2 + chunks(t))
            + self.ladder.as_deref().map_or(0, |l| 1 + l.potentials.len());
        crate::sections::save(path, ArtifactKind::Graph, VERSION, fingerprint, n, &mut |s| {
            s.bincode(META, &meta)?;
            clips::write(s, &self.clips)?;
            let vertices = self.vertices.iter().flat_map(|v| [v.clip, v.start, v.end, v.primitive]);
            s.section(VERTICES, |w| write_le(w, vertices, u32::to_le_bytes))?;
            s.section(OFFSETS, |w| write_le(w, self.offsets.iter().copied(), u32::to_le_bytes))?;
            s.section(TARGETS, |w| write_le(w, self.targets.iter().copied(), u32::to_le_bytes))?;
            s.section(WEIGHTS, |w| write_le(w, self.weights.iter().copied(), f32::to_le_bytes))?;
            s.section(COSTS, |w| write_le(w, self.costs.iter().copied(), f32::to_le_bytes))?;
            s.section(NATURAL, |w| write_le(w, self.natural.iter().copied(), u32::to_le_bytes))?;
            s.section(STEP_START, |w| write_le(w, self.steps.start.iter().copied(), u32::to_le_bytes))?;
            s.section(STEP_FORWARD, |w| write_le(w, self.steps.forward_m.iter().copied(), f64::to_le_bytes))?;
            s.section(STEP_TURN, |w| write_le(w, self.steps.turn_rad.iter().copied(), f64::to_le_bytes))?;
            if let Some(st) = &self.straight {
                s.bincode(STRAIGHT_META, &st.meta)?;
                s.section(STRAIGHT_POTENTIAL, |w| write_le(w, st.potential.iter().copied(), f64::to_le_bytes))?;
                let n = st.potential.len();
                for (i, rows) in st.table.chunks(STRAIGHT_CHUNK * n.max(1)).enumerate() {
                    s.section(straight_chunk(i), |w| write_le(w, rows.iter().copied(), f32::to_le_bytes))?;
                }
            }
            if let Some(l) = &self.ladder {
                s.bincode(LADDER_META, &l.meta)?;
                for (i, x) in l.potentials.iter().enumerate() {
                    s.section(ladder_potential(i), |w| write_le(w, x.iter().copied(), f64::to_le_bytes))?;
                }
            }
            Ok(())
        })
    }

    /// The successors of vertex `i` and their weights.
    pub fn successors(&self, i: usize) -> (&[u32], &[f32]) {
        let (a, b) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        (&self.targets[a..b], &self.weights[a..b])
    }

    /// Checks every index and length, so consumers may index without checks.
    pub fn validate(&self) -> Result<(), String> {
        self.validate_loaded(false, Edges::All)
    }

    /// [`GraphFile::validate`]; with `partial`, clips may lack their frames; with `edges`
    /// [`Edges::None`] only the vertices and clips are checked (see
    /// [`GraphFile::load_for_assembly`]), with [`Edges::Costs`] the weights must be empty.
    fn validate_loaded(&self, partial: bool, edges: Edges) -> Result<(), String> {
        super::library::validate_body(&self.body, &self.clips, partial)?;
        let nv = self.vertices.len();
        for (i, v) in self.vertices.iter().enumerate() {
            let Some(c) = self.clips.get(v.clip as usize) else {
                return Err(format!("vertex {i} refers to a missing clip"));
            };
            if v.start >= v.end || v.end > c.frames {
                return Err(format!("vertex {i} has frames {}..{} outside its clip", v.start, v.end));
            }
        }
        if edges == Edges::None {
            return Ok(());
        }
        if self.offsets.len() != nv + 1 || self.offsets.first() != Some(&0) {
            return Err("edge offsets do not match the vertices".into());
        }
        if self.offsets.windows(2).any(|w| w[0] > w[1]) || self.offsets[nv] as usize != self.targets.len() {
            return Err("edge offsets are not increasing or do not end at the edge count".into());
        }
        let weights = if edges == Edges::All { self.targets.len() } else { 0 };
        if self.weights.len() != weights || self.costs.len() != self.targets.len() || self.natural.len() != nv {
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
        let st = &self.steps;
        if st.start.len() != nv + 1
            || st.start.first() != Some(&0)
            || st.start.windows(2).any(|w| w[0] > w[1])
            || st.start.last().map(|&e| e as usize) != Some(st.forward_m.len())
            || st.turn_rad.len() != st.forward_m.len()
        {
            return Err("the planner's vertex steps do not match the vertices".into());
        }
        for (i, v) in self.vertices.iter().enumerate() {
            let n = v.play_range(self.clips[v.clip as usize].frames).len().saturating_sub(1);
            if (st.start[i + 1] - st.start[i]) as usize != n {
                return Err(format!(
                    "vertex {i} has {} planner steps, its frames make {n}",
                    st.start[i + 1] - st.start[i]
                ));
            }
        }
        if st.forward_m.iter().chain(st.turn_rad.iter()).any(|x| !x.is_finite()) {
            return Err("a planner step is not a finite number".into());
        }
        if let Some(t) = &self.straight {
            let m = &t.meta;
            let positive = |x: f64| x.is_finite() && x > 0.0;
            if !(m.lambda.is_finite() && m.lambda >= 0.0 && positive(m.step_m) && positive(m.fitness_scale_rad)) {
                return Err("the straight-route table's parameters are not valid numbers".into());
            }
            if t.potential.len() != nv || t.table.len() % nv.max(1) != 0 || t.rows() > m.levels as usize + 1 {
                return Err("the straight-route table does not match the vertices".into());
            }
            // (The table's values need no check: the planner's bound takes max(0, ·) and
            // the least of candidates, which a NaN cannot enter.)
            if t.potential.iter().any(|x| !x.is_finite()) {
                return Err("the straight-route table's potentials are not finite numbers".into());
            }
        }
        if let Some(l) = &self.ladder {
            let m = &l.meta;
            let rungs = m.kappas.len();
            if !(m.fitness_scale_rad.is_finite() && m.fitness_scale_rad > 0.0)
                || m.kappas.iter().any(|k| !(k.is_finite() && *k >= 0.0))
                || m.kappas.windows(2).any(|k| k[0] >= k[1])
                || m.lambdas.iter().any(|x| !(x.is_finite() && *x >= 0.0))
            {
                return Err("the ratio ladder's parameters are not valid numbers".into());
            }
            if m.lambdas.len() != rungs || l.potentials.len() != rungs || l.potentials.iter().any(|x| x.len() != nv) {
                return Err("the ratio ladder does not match the vertices".into());
            }
            if l.potentials.iter().flatten().any(|x| !x.is_finite()) {
                return Err("the ratio ladder's potentials are not finite numbers".into());
            }
        }
        Ok(())
    }
}
