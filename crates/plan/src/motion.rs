//! The graph as the planner sees it: per vertex, how far it carries the body along the
//! route and how it turns, frame by frame; per edge, its transition cost.
//!
//! Everything here is derived once from the graph artifact (no search-time decoding) and
//! from its per-vertex records only, never from frames: the graph stores each vertex's
//! steps ([`VertexSteps`], computed when it was built). A vertex plays the frames of
//! [`VertexFile::play_range`]; its first frame replaces the last frame of the motion so
//! far (paper §4.2), so it contributes one step per further frame, each advancing the
//! route position by the frame's forward progress ([`mps_model::locomotion`]).
//!
//! [`VertexSteps`]: mps_model::formats::graph::VertexSteps
//!
//! [`VertexFile::play_range`]: mps_model::formats::graph::VertexFile::play_range

use mps_model::formats::graph::GraphFile;

/// Per-vertex motion and per-edge costs.
#[derive(Debug, Clone)]
pub struct PlanGraph {
    /// Steps of each vertex: `step_start[v]..step_start[v + 1]` index `forward_m`/`turn_rad`.
    pub step_start: Vec<u32>,
    /// Forward progress of each step, metres.
    pub forward_m: Vec<f64>,
    /// The clip's own turning in each step, radians.
    pub turn_rad: Vec<f64>,
    /// Forward progress from the vertex's first frame to the end of each step, metres.
    pub offset_m: Vec<f64>,
    /// Total forward progress of each vertex, metres.
    pub advance_m: Vec<f64>,
    /// Frames each vertex adds after the first (its length minus one).
    pub added_frames: Vec<u32>,
    /// CSR edges, as in the graph file but without the edges into vertices that do not
    /// move forward.
    pub offsets: Vec<u32>,
    /// Edge targets.
    pub targets: Vec<u32>,
    /// The transition cost of each edge, as the graph prices it (its `costs` parameter).
    pub cost: Vec<f64>,
}

impl PlanGraph {
    /// Derives the planner's view of a (validated) graph.
    pub fn new(g: &GraphFile) -> PlanGraph {
        let nv = g.vertices.len();
        let mut pg = PlanGraph {
            step_start: Vec::with_capacity(nv + 1),
            forward_m: Vec::new(),
            turn_rad: Vec::new(),
            offset_m: Vec::new(),
            advance_m: Vec::with_capacity(nv),
            added_frames: Vec::with_capacity(nv),
            offsets: Vec::with_capacity(nv + 1),
            targets: Vec::with_capacity(g.targets.len()),
            cost: Vec::with_capacity(g.targets.len()),
        };
        let st = &g.steps;
        pg.forward_m = st.forward_m.clone();
        pg.turn_rad = st.turn_rad.clone();
        pg.offset_m.reserve(st.forward_m.len());
        for v in 0..nv {
            let (a, b) = (st.start[v] as usize, st.start[v + 1] as usize);
            pg.step_start.push(a as u32);
            let mut adv = 0.0;
            for &f in &st.forward_m[a..b] {
                adv += f;
                pg.offset_m.push(adv);
            }
            pg.advance_m.push(adv);
            pg.added_frames.push((b - a) as u32);
        }
        pg.step_start.push(pg.forward_m.len() as u32);
        // Edges into vertices that do not move forward are dropped: no search uses them.
        for v in 0..nv {
            pg.offsets.push(pg.targets.len() as u32);
            let (a, b) = (g.offsets[v] as usize, g.offsets[v + 1] as usize);
            for (&t, &c) in g.targets[a..b].iter().zip(&g.costs[a..b]) {
                if pg.moves_forward(t as usize) {
                    pg.targets.push(t);
                    pg.cost.push(c as f64);
                }
            }
        }
        pg.offsets.push(pg.targets.len() as u32);
        pg
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.advance_m.len()
    }

    /// True without vertices.
    pub fn is_empty(&self) -> bool {
        self.advance_m.is_empty()
    }

    /// The steps of vertex `v`: (forward progress, own turning) per frame after the first.
    pub fn steps(&self, v: usize) -> impl Iterator<Item = (f64, f64)> + '_ {
        let (a, b) = (self.step_start[v] as usize, self.step_start[v + 1] as usize);
        self.forward_m[a..b].iter().copied().zip(self.turn_rad[a..b].iter().copied())
    }

    /// The steps of vertex `v` as (offsets from its first frame, own turnings): the form
    /// [`crate::fitness::forced_yaw_at`] takes.
    pub fn offsets(&self, v: usize) -> (&[f64], &[f64]) {
        let (a, b) = (self.step_start[v] as usize, self.step_start[v + 1] as usize);
        (&self.offset_m[a..b], &self.turn_rad[a..b])
    }

    /// The successors of `v` with their transition costs.
    pub fn successors(&self, v: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (a, b) = (self.offsets[v] as usize, self.offsets[v + 1] as usize);
        self.targets[a..b].iter().map(|t| *t as usize).zip(self.cost[a..b].iter().copied())
    }

    /// True if `v` carries the body forward at all (a vertex that doesn't can never help
    /// reach the end of a route and is left out of every search).
    pub fn moves_forward(&self, v: usize) -> bool {
        self.advance_m[v] > 1e-4
    }
}
