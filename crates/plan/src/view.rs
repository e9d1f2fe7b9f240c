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
//! Costs are per metre of route (docs/DECISIONS.md, "No run bias"). Transition costs are
//! events: a clip played at twice the pace needs half the jumps per metre, so summed per
//! primitive they favour fast motion. Each edge's cost is therefore weighted by
//! `speed / v_ref`, its target's measured forward speed over the graph's median vertex
//! speed: a plan then pays its jumps per second of motion times the time its metres take
//! at the common pace `v_ref`, whatever its own pace. The fitness is not weighted: it is
//! already an integral of forced turning along the route (a straight clip on a curve of
//! curvature κ is forced through κ per metre at any pace), and weighting it too made the
//! slowest clip the cheapest on every curve (measured: `walk_sad` at 0.6 m/s on all Bandai
//! clips' sine). [`CostBasis::PerPrimitive`] keeps the paper's sum (`--paper`).
//!
//! [`VertexFile::play_range`]: mps_model::formats::graph::VertexFile::play_range

use mps_model::formats::graph::{GraphFile, RatioLadder, StraightTable, VertexSteps, NO_VERTEX};
use rayon::prelude::*;
use std::sync::Arc;

/// How a vertex's costs are weighted (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CostBasis {
    /// Per metre of route: transition costs weighted by the target's speed over the median's.
    PerMetre,
    /// The paper's sum over primitives, unweighted.
    PerPrimitive,
}

/// Per-vertex motion and per-edge costs.
#[derive(Debug, Clone)]
pub struct PlanGraph {
    /// Whether each vertex may be used at all (a style filter; see [`PlanGraph::restrict`]).
    pub allowed: Vec<bool>,
    /// Each vertex's clip.
    pub clip: Vec<u32>,
    /// Each vertex's pace: the mean forward speed of its clip over the gait cycle around
    /// it ([`cycle_speed`]), metres per second.
    pub speed_m_per_s: Vec<f64>,
    /// A lower bound on what each vertex costs besides its transition and fitness,
    /// wherever it is placed (the control terms' least value, [`crate::control`]; 0
    /// without control). The heuristic adds it to its fitness bounds.
    pub step_floor: Vec<f64>,
    /// The weight of the transition costs into each vertex (1, or its speed over the
    /// median speed: [`CostBasis`]); `cost` already carries it.
    pub cost_weight: Vec<f64>,
    /// Steps of each vertex: `step_start[v]..step_start[v + 1]` index `forward_m`/`turn_rad`.
    pub step_start: Vec<u32>,
    /// Forward progress of each step, metres.
    pub forward_m: Arc<Vec<f64>>,
    /// The clip's own turning in each step, radians.
    pub turn_rad: Arc<Vec<f64>>,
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
    /// The graph's stored heuristic for straight routes ([`crate::heuristic`]). It holds
    /// only for the view it was computed on (cost basis, no vertex filtered out, no
    /// control floors): the heuristic checks that before using it.
    pub straight: Option<Arc<StraightTable>>,
    /// The graph's stored cost-per-metre bounds for a ladder of curvature ranges
    /// ([`crate::heuristic`]), under the same conditions.
    pub ladder: Option<Arc<RatioLadder>>,
    /// The basis of the transition costs.
    pub basis: CostBasis,
}

/// Vertices per parallel block when deriving the view.
const BLOCK: usize = 4096;

/// `out` cut at the increasing offsets `ends` (the last its length): the pieces.
fn split_at<'a, T>(mut out: &'a mut [T], ends: &[usize]) -> Vec<&'a mut [T]> {
    let (mut pieces, mut at) = (Vec::with_capacity(ends.len()), 0);
    for &end in ends {
        let (piece, rest) = std::mem::take(&mut out).split_at_mut(end - at);
        pieces.push(piece);
        (out, at) = (rest, end);
    }
    pieces
}

/// Seconds of the window over which a vertex's pace is measured: about one gait cycle,
/// so that a quarter step's acceleration or braking within the cycle does not count.
pub const PACE_WINDOW_S: f64 = 1.0;

/// Each vertex's natural predecessor (the vertex whose natural successor it is), or
/// `NO_VERTEX`.
fn predecessors(natural: &[u32]) -> Vec<u32> {
    let mut before = vec![NO_VERTEX; natural.len()];
    for (v, &n) in natural.iter().enumerate() {
        if let Some(b) = before.get_mut(n as usize) {
            *b = v as u32;
        }
    }
    before
}

/// The mean forward speed over about [`PACE_WINDOW_S`] centred on vertex `v`: its own
/// steps and, a vertex at a time on alternate sides, those of the vertices before and
/// after it in its clip (the natural chain, which the graph stores without frames), m/s.
fn chain_speed(st: &VertexSteps, natural: &[u32], before: &[u32], v: usize, fps: f64) -> f64 {
    let steps = |v: usize| &st.forward_m[st.start[v] as usize..st.start[v + 1] as usize];
    let want = (PACE_WINDOW_S * fps).round() as usize;
    let (mut sum, mut n) = (steps(v).iter().sum::<f64>(), steps(v).len());
    let (mut back, mut ahead) = (before[v], natural[v]);
    while n < want && (back != NO_VERTEX || ahead != NO_VERTEX) {
        if back != NO_VERTEX {
            let w = back as usize;
            sum += steps(w).iter().sum::<f64>();
            n += steps(w).len();
            back = before[w];
        }
        if ahead != NO_VERTEX && n < want {
            let w = ahead as usize;
            sum += steps(w).iter().sum::<f64>();
            n += steps(w).len();
            ahead = natural[w];
        }
    }
    if n > 0 {
        sum * fps / n as f64
    } else {
        0.0
    }
}

impl PlanGraph {
    /// Derives the planner's view of a (validated) graph, costs per metre.
    pub fn new(g: &GraphFile) -> PlanGraph {
        PlanGraph::with_basis(g, CostBasis::PerMetre)
    }

    /// Derives the planner's view of a (validated) graph with costs on `basis`.
    pub fn with_basis(g: &GraphFile, basis: CostBasis) -> PlanGraph {
        let before = predecessors(&g.natural);
        let nv = g.vertices.len();
        let mut pg = PlanGraph {
            allowed: vec![true; nv],
            clip: g.vertices.iter().map(|v| v.clip).collect(),
            // Filled below.
            speed_m_per_s: Vec::new(),
            cost_weight: Vec::new(),
            step_floor: vec![0.0; nv],
            step_start: g.steps.start.clone(),
            // Shared with the graph, not copied.
            forward_m: g.steps.forward_m.clone(),
            turn_rad: g.steps.turn_rad.clone(),
            offset_m: vec![0.0; g.steps.forward_m.len()],
            advance_m: vec![0.0; nv],
            added_frames: vec![0; nv],
            offsets: Vec::new(),
            targets: Vec::new(),
            cost: Vec::new(),
            straight: g.straight.clone(),
            ladder: g.ladder.clone(),
            basis,
        };
        let st = &g.steps;
        // Per vertex, in blocks on all cores (a 100k-vertex graph's view is part of every
        // plan's time), each block writing its own stretch of the arrays.
        let blocks: Vec<usize> = (0..nv).step_by(BLOCK).chain([nv]).collect();
        let block_ends =
            |ends: &dyn Fn(usize) -> usize| -> Vec<usize> { blocks[1..].iter().map(|&b| ends(b)).collect() };
        let offsets = split_at(&mut pg.offset_m, &block_ends(&|b| st.start[b] as usize));
        let advances = pg.advance_m.chunks_mut(BLOCK).zip(pg.added_frames.chunks_mut(BLOCK));
        offsets.into_par_iter().zip(advances.collect::<Vec<_>>()).enumerate().for_each(
            |(k, (offset, (adv, added)))| {
                let first = st.start[blocks[k]] as usize;
                for (i, v) in (blocks[k]..blocks[k + 1]).enumerate() {
                    let (a, b) = (st.start[v] as usize, st.start[v + 1] as usize);
                    let mut sum = 0.0;
                    for (o, &f) in offset[a - first..b - first].iter_mut().zip(&st.forward_m[a..b]) {
                        sum += f;
                        *o = sum;
                    }
                    adv[i] = sum;
                    added[i] = (b - a) as u32;
                }
            },
        );
        pg.speed_m_per_s =
            (0..nv).into_par_iter().map(|v| chain_speed(st, &g.natural, &before, v, g.body.fps)).collect();
        let reference = pg.median_speed();
        pg.cost_weight = match basis {
            CostBasis::PerMetre if reference > 0.0 => {
                pg.speed_m_per_s.iter().map(|s| (s / reference).max(0.0)).collect()
            }
            _ => vec![1.0; nv],
        };
        // Edges into vertices that do not move forward are dropped: no search uses them.
        // Counted per vertex, then each block fills its stretch.
        let kept = |v: usize| {
            (g.offsets[v] as usize..g.offsets[v + 1] as usize).filter(|&e| pg.moves_forward(g.targets[e] as usize))
        };
        let counts: Vec<u32> = (0..nv).into_par_iter().map(|v| kept(v).count() as u32).collect();
        let mut offsets = Vec::with_capacity(nv + 1);
        offsets.push(0u32);
        for c in &counts {
            offsets.push(offsets[offsets.len() - 1] + c);
        }
        let edges = offsets[nv] as usize;
        let (mut targets, mut cost) = (vec![0u32; edges], vec![0.0f64; edges]);
        let cuts = block_ends(&|b| offsets[b] as usize);
        let pieces = split_at(&mut targets, &cuts).into_iter().zip(split_at(&mut cost, &cuts));
        pieces.collect::<Vec<_>>().into_par_iter().enumerate().for_each(|(k, (to, price))| {
            for (i, e) in (blocks[k]..blocks[k + 1]).flat_map(kept).enumerate() {
                let t = g.targets[e];
                to[i] = t;
                price[i] = g.costs[e] as f64 * pg.cost_weight[t as usize];
            }
        });
        (pg.offsets, pg.targets, pg.cost) = (offsets, targets, cost);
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

    /// True if `v` may be used and carries the body forward at all (a vertex that doesn't
    /// can never help reach the end of a route and is left out of every search).
    pub fn moves_forward(&self, v: usize) -> bool {
        self.allowed[v] && self.advance_m[v] > 1e-4
    }

    /// The median speed of the vertices that move forward (0 without any), m/s.
    pub fn median_speed(&self) -> f64 {
        let mut s: Vec<f64> =
            (0..self.len()).filter(|&v| self.moves_forward(v)).map(|v| self.speed_m_per_s[v]).collect();
        if s.is_empty() {
            return 0.0;
        }
        s.sort_by(f64::total_cmp);
        s[s.len() / 2]
    }

    /// The graph without the vertices `allowed` excludes (they no longer move forward, so
    /// every search and bound leaves them out) and without the edges into them.
    pub fn restrict(&self, allowed: &[bool]) -> PlanGraph {
        let mut pg = self.clone();
        for (a, &b) in pg.allowed.iter_mut().zip(allowed) {
            *a &= b;
        }
        let (mut offsets, mut targets, mut cost) = (Vec::with_capacity(self.len() + 1), Vec::new(), Vec::new());
        for v in 0..self.len() {
            offsets.push(targets.len() as u32);
            for (t, c) in self.successors(v) {
                if pg.allowed[t] {
                    targets.push(t as u32);
                    cost.push(c);
                }
            }
        }
        offsets.push(targets.len() as u32);
        (pg.offsets, pg.targets, pg.cost) = (offsets, targets, cost);
        pg
    }
}
