//! What the planner's integration tests share: a graph from its parts.

use mps_model::formats::graph::{GraphFile, PruningFile, VertexFile, VertexSteps};
use mps_model::formats::library::{ClipFile, GroundFrame};
use mps_model::formats::skeleton::{BodyFile, JointFile, SkeletonFile};
use proptest::prelude::*;
use std::ops::Range;

/// Frames per second of the test clips.
pub const FPS: f64 = 30.0;

/// Edges as compressed rows: row starts, targets, transition costs and weights.
pub struct Rows {
    pub offsets: Vec<u32>,
    pub targets: Vec<u32>,
    pub costs: Vec<f32>,
    pub weights: Vec<f32>,
}

/// A graph of these clips, vertices, natural successors and edges, on a skeleton of one
/// root joint (no feet), with the planner's steps derived.
pub fn graph(clips: Vec<ClipFile>, vertices: Vec<VertexFile>, natural: Vec<u32>, rows: Rows) -> GraphFile {
    let root = JointFile {
        name: "Hips".into(),
        parent: None,
        offset: [0.0; 3],
        channels: vec![0, 1, 2, 5, 3, 4],
        end_site: None,
    };
    let body =
        BodyFile { skeleton: SkeletonFile { joints: vec![root] }, fps: FPS, hips: 0, hip_joints: None, feet: None };
    let mut g = GraphFile {
        library_fingerprint: [0; 32],
        body,
        params: vec![],
        clips,
        vertices,
        offsets: rows.offsets,
        targets: rows.targets,
        weights: rows.weights,
        costs: rows.costs,
        natural,
        pruning: PruningFile::default(),
        steps: VertexSteps::default(),
        straight: None,
        ladder: None,
    };
    g.steps = VertexSteps::derive(&g.clips, &g.vertices, FPS);
    // As `mps graph` writes it.
    g.straight = mps_plan::straight_table(&g);
    g.ladder = mps_plan::ratio_ladder(&g);
    g
}

/// A clip of `frames` frames walking at `speed` m/s and turning at `turn` rad/s.
pub fn clip(name: &str, frames: u32, speed: f64, turn: f64) -> ClipFile {
    let (mut x, mut z, mut h) = (0.0f64, 0.0f64, 0.0f64);
    let mut ground = Vec::new();
    for _ in 0..frames {
        ground.push(GroundFrame { x: x as f32, z: z as f32, heading_rad: h as f32, height_m: 0.9 });
        x += speed / FPS * h.sin();
        z += speed / FPS * h.cos();
        h += turn / FPS;
    }
    ClipFile {
        name: name.into(),
        source_fingerprint: [0; 32],
        source_frames: frames,
        skipped_frames: 0,
        source_fps: FPS,
        metres_per_unit: 1.0,
        frames,
        translations: vec![[0.0, 0.9, 0.0]; frames as usize],
        rotations: vec![[0.0, 0.0, 0.0, 1.0]; frames as usize],
        ground,
        contacts: vec![0; frames as usize],
        facts: Default::default(),
        labels: mps_model::labels::labels_of(name),
    }
}

/// Random line routes with a length in `length_m`, as route specs.
#[allow(dead_code)]
pub fn line_routes(length_m: Range<f64>) -> impl Strategy<Value = String> {
    length_m.prop_map(|l| format!("line:length={l:.2}"))
}

/// Random circle routes, either way round, with a radius in `radius_m`.
#[allow(dead_code)]
pub fn circle_routes(radius_m: Range<f64>) -> impl Strategy<Value = String> {
    (radius_m, prop::bool::ANY)
        .prop_map(|(r, cw)| format!("circle:radius={r:.2},direction={}", if cw { "cw" } else { "ccw" }))
}

/// Random sine routes (amplitude 0.2–1.5 m, wavelength 4–10 m) with a length in
/// `length_m`.
#[allow(dead_code)]
pub fn sine_routes(length_m: Range<f64>) -> impl Strategy<Value = String> {
    (0.2f64..1.5, 4.0f64..10.0, length_m)
        .prop_map(|(a, w, l)| format!("sine:amplitude={a:.2},wavelength={w:.2},length={l:.2}"))
}
