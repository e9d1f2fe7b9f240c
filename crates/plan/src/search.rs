//! The searches over primitive sequences (paper §4.1), on one cost model.
//!
//! Appending MP_j at route position s costs `−lg P(MP_j | MP_i) − lg P(MP_j | R, s)`
//! (transition, from the graph's edge weight, plus fitness, see [`crate::fitness`]); the
//! route position then advances by MP_j's forward progress. A sequence is complete when
//! its end lies within the end tolerance of the route's end (on either side: a plan may
//! not overshoot by more than the tolerance). The first primitive pays its fitness too.
//!
//! - [`astar`]: optimal search over states (primitive, route position discretised to
//!   `position_step_m`) with the heuristic of [`crate::heuristic`] (least cost per metre
//!   plus a table of what the route's remaining stretch adds, fitness included). It never
//!   overestimates, so the first goal state expanded is optimal over these states (states
//!   reached again more cheaply are reopened). Merging positions within a bin could still
//!   lose a plan the paper's search finds, so [`astar_checked`] then runs the paper's
//!   search for a plan cheaper than A*'s ([`paper_below`], or as A* runs it
//!   [`paper_check`], the same search level by level on all cores), keeping only states
//!   whose cost plus heuristic stays below it: the result is never more expensive than
//!   the paper's, and the check usually costs a handful of states (on large tiled
//!   libraries, whose copies make many near-equal paths, hundreds of thousands).
//! - [`sweep`]: the same optimum over the same states by a dynamic programme in route
//!   order. On small graphs A* expands nearly every state (the many near-equal walk
//!   cycles leave most states within the heuristic's slack of the optimum: on the paper's
//!   48-vertex graph it expanded 173,000 of the 192,000 states of a 200 m polyline), and
//!   the sweep does that work without a priority queue, in memory order, about 1.6×
//!   faster. [`optimal`] runs A* and switches to the sweep once A* has expanded 1/8 of a
//!   state space small enough to sweep (1/32 of one small enough to sweep in tens of
//!   milliseconds).
//!
//! Both optimal searches skip a successor whose state already holds a path no dearer
//! than the step with the heuristic table's lower bound on its fitness, so the fitness,
//! the costly part of a step, is computed for about two of a vertex's twenty successors;
//! and neither changes a node that can have children (A* gives a state reached more
//! cheaply a new node; the sweep replaces a state's path in place only before the state is
//! expanded), so every parent chain is a real path with the positions its costs were
//! computed at.
//! - The bounded search (`Search::Bounded`, the default) is the same A* and sweep with the
//!   heuristic weighted by w = 1 + ε ([`Problem::weight`]): A* orders states by
//!   `g + w·h` and the sweep drops states with `g + w·h` at or above the best goal. With an
//!   admissible h and states reached more cheaply reopened, weighted A* returns a plan
//!   costing at most w × the optimum (Pohl 1970; Pearl, *Heuristics*, 1984, §7.2): a state
//!   on the optimal plan with its optimal g has `g + w·h ≤ w·(g + h) ≤ w·C*`, so it is
//!   expanded (or, in the sweep, kept) before any goal dearer than w·C* is accepted. The
//!   bound is against the optimum over the same (vertex, position bin) states, i.e. what
//!   `Search::Optimal` finds, to the within-bin merging both share; the paper check then
//!   keeps the result no dearer than the paper's. A proptest checks it on random graphs.
//! - [`paper`]: the paper's adapted Dijkstra over the levelled graph, as written: a vertex
//!   is (level, primitive), level i + 1 holding every successor of level i's vertices;
//!   `Extract-Min` takes the cheapest vertex of `Q`, moves it to `S` and updates its
//!   successors on the next level with `d = Vc.d + cost` and `p_end = Vc.p_end +
//!   advance`; it stops when the extracted vertex's `p_end` approximates the route's end.
//!   Where the paper says "update the Vi in Q" we keep the smaller `d` (the Dijkstra
//!   reading; overwriting unconditionally would let a later, worse path replace a better
//!   one). Because a vertex is (level, primitive), two paths that reach one primitive at
//!   one level with different route positions are merged: the paper's search is exact
//!   only if position did not matter, which is why A* can find cheaper plans.

use crate::control::Control;
use crate::fitness::{fitness_cost, forced_yaw_at, HeadingTable, ONE_CURVATURE, TABLE_STEP_M};
use crate::heuristic::CostToGo;
pub use crate::paper::{paper, paper_below, paper_check};
use crate::view::PlanGraph;
use mps_model::progress::{Progress, Silent};
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Node index of each search state. FxHash: the default SipHash costs more than the rest
/// of a relaxation, and these keys (vertex indices and position bins) are not untrusted.
/// Nothing iterates the maps, so their order cannot reach a plan.
pub(crate) type StateMap<K, V = u32> = FxHashMap<K, V>;

/// What a search needs besides the graph.
#[derive(Clone, Copy)]
pub struct Problem<'a> {
    /// The planner's view of the graph.
    pub graph: &'a PlanGraph,
    /// The route's headings.
    pub table: &'a HeadingTable,
    /// Route length, metres.
    pub length_m: f64,
    /// Allowed distance of the plan's end from the route's end, metres.
    pub tolerance_m: f64,
    /// Fitness scale σ, radians.
    pub fitness_scale_rad: f64,
    /// Most states a search may expand.
    pub max_expansions: u64,
    /// The heuristic's weight w = 1 + ε in A*'s and the sweep's ordering and pruning: the
    /// plan found costs at most w × the optimum over their states (1: exact).
    pub weight: f64,
    /// Told the states expanded as a search goes (a spinner on a terminal).
    pub progress: &'a dyn Progress,
    /// Style and speed terms added to each step's fitness ([`crate::control`]).
    pub control: Option<&'a Control>,
    /// The vertex the motion continues from (a window of [`crate::window`] after the
    /// first): a plan's first primitive then pays its transition from it too, and only
    /// its successors can start.
    pub entry: Option<usize>,
}

/// One primitive of a found sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The vertex.
    pub vertex: usize,
    /// Route position of its first frame.
    pub s_m: f64,
    /// Transition cost into it.
    pub cost_transition: f64,
    /// Its fitness cost.
    pub cost_fitness: f64,
}

/// A found sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// The primitives in order.
    pub steps: Vec<Step>,
    /// Where the last frame lands.
    pub end_s_m: f64,
    /// States expanded.
    pub expanded: u64,
}

impl Found {
    /// The total cost: every step's transition and fitness.
    pub fn cost(&self) -> f64 {
        self.steps.iter().map(|s| s.cost_transition + s.cost_fitness).sum()
    }
}

/// Why a search found nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoPlan {
    /// The expansion budget ran out.
    #[error("the search expanded {0} states (--max-expansions) without reaching the route's end; raise the budget or loosen --end-tolerance")]
    Budget(u64),
    /// Every sequence was explored.
    #[error("no sequence of primitives ends within {tolerance_m} m of the route's end (explored {expanded} states); loosen --end-tolerance or use a library with more varied primitives")]
    Unreachable {
        /// The tolerance.
        tolerance_m: f64,
        /// States explored.
        expanded: u64,
    },
    /// No primitive moves forward.
    #[error("no primitive of the graph moves the body forward, so no route can be followed")]
    NoUsableVertex,
}

impl NoPlan {
    /// States the failed search expanded.
    pub fn expanded(&self) -> u64 {
        match self {
            NoPlan::Budget(n) => *n,
            NoPlan::Unreachable { expanded, .. } => *expanded,
            NoPlan::NoUsableVertex => 0,
        }
    }

    /// The same failure after `before` more states expanded (by earlier searches).
    pub fn after(self, before: u64) -> NoPlan {
        match self {
            NoPlan::Budget(n) => NoPlan::Budget(n + before),
            NoPlan::Unreachable { tolerance_m, expanded } => {
                NoPlan::Unreachable { tolerance_m, expanded: expanded + before }
            }
            NoPlan::NoUsableVertex => NoPlan::NoUsableVertex,
        }
    }
}

impl<'a> Problem<'a> {
    /// The problem of walking a route of `length_m` whose headings are `table` on `graph`,
    /// with the planner knobs of `cfg`.
    pub fn new(graph: &'a PlanGraph, table: &'a HeadingTable, length_m: f64, cfg: &crate::Config) -> Problem<'a> {
        Problem {
            graph,
            table,
            length_m,
            tolerance_m: cfg.end_tolerance_m,
            fitness_scale_rad: cfg.fitness_scale_rad,
            max_expansions: cfg.max_expansions,
            weight: match cfg.search {
                crate::Search::Bounded => 1.0 + cfg.epsilon,
                crate::Search::Optimal | crate::Search::Paper => 1.0,
            },
            progress: &Silent,
            control: None,
            entry: None,
        }
    }

    /// The problem with the control terms of `control` added to every step.
    pub fn with_control(self, control: Option<&'a Control>) -> Problem<'a> {
        Problem { control, ..self }
    }

    /// The transition into a plan's first primitive v: from [`Problem::entry`] (the
    /// cheapest edge; infinite without one), 0 at a route's start.
    fn entry_cost(&self, v: usize) -> f64 {
        self.entry.map_or(0.0, |u| {
            self.graph.successors(u).filter(|&(w, _)| w == v).map(|(_, c)| c).fold(f64::INFINITY, f64::min)
        })
    }

    /// Fitness cost of vertex `v` placed from `s`.
    fn fitness(&self, v: usize, s_m: f64) -> f64 {
        let (offsets, turns) = self.graph.offsets(v);
        fitness_cost(forced_yaw_at(self.table, s_m, offsets, turns), self.fitness_scale_rad)
    }

    /// Where the goal begins: the route's end less the tolerance.
    pub(crate) fn goal_m(&self) -> f64 {
        self.length_m - self.tolerance_m
    }

    pub(crate) fn is_goal(&self, s_m: f64) -> bool {
        s_m >= self.goal_m()
    }

    pub(crate) fn overshoots(&self, s_m: f64) -> bool {
        s_m > self.length_m + self.tolerance_m
    }

    /// No plan ends within the tolerance, after `expanded` states.
    pub(crate) fn unreachable(&self, expanded: u64) -> NoPlan {
        NoPlan::Unreachable { tolerance_m: self.tolerance_m, expanded }
    }

    /// Whether the paper's search may begin at `start`: not if it does not move, or passes
    /// the route's end by more than the tolerance, as A* refuses such starts.
    pub(crate) fn paper_start(&self, start: usize) -> Result<(), NoPlan> {
        if !self.graph.moves_forward(start) || self.overshoots(self.graph.advance_m[start]) {
            return Err(self.no_start(&[start]));
        }
        Ok(())
    }

    /// Why none of `starts` can begin a plan: nothing moves forward, or every start passes
    /// the route's end by more than the tolerance (a route shorter than any primitive's
    /// advance less it).
    pub(crate) fn no_start(&self, starts: &[usize]) -> NoPlan {
        if starts.iter().any(|&v| self.graph.moves_forward(v)) {
            self.unreachable(0)
        } else {
            NoPlan::NoUsableVertex
        }
    }
}

/// A search's fitness costs: [`Problem::fitness`], with a shortcut where the route's
/// curvature is one value κ over everything the primitive's frames can reach. There the
/// route turns by κ·d on a step of d, so the forced yaw is `Σ_f |κ·d_f − Δh_f|`, which is
/// remembered per vertex for the last such κ (most of a line, circle or polyline has
/// one curvature): a range query instead of a table read per frame.
pub(crate) struct FitnessMemo<'a> {
    p: &'a Problem<'a>,
    /// Per vertex: least and greatest offset of its frames from its first.
    reach: Vec<(f64, f64)>,
    /// The least extent of any vertex's frames, and the route's longest stretch of one
    /// curvature, metres.
    shortest_reach: f64,
    longest_run_m: f64,
    /// Per vertex: the curvature and cost of its last one-curvature evaluation, and the
    /// placements over which that curvature holds for all of its frames.
    last: Vec<Memo>,
}

/// A vertex's last one-curvature fitness.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Memo {
    kappa: f64,
    cost: f64,
    /// Placements `s` in `[from, to]` see only this curvature.
    from: f64,
    to: f64,
}

impl<'a> FitnessMemo<'a> {
    pub(crate) fn new(p: &'a Problem<'a>) -> FitnessMemo<'a> {
        let reach: Vec<(f64, f64)> = (0..p.graph.len())
            .map(|v| {
                let offsets = p.graph.offsets(v).0;
                (offsets.iter().copied().fold(0.0, f64::min), offsets.iter().copied().fold(0.0, f64::max))
            })
            .collect();
        let shortest_reach = reach.iter().map(|(lo, hi)| hi - lo + 2.0 * TABLE_STEP_M).fold(f64::INFINITY, f64::min);
        let longest_run_m = p.table.curvature_index().longest_run_m();
        let none = Memo { kappa: f64::NAN, cost: 0.0, from: f64::INFINITY, to: f64::NEG_INFINITY };
        FitnessMemo { p, reach, shortest_reach, longest_run_m, last: vec![none; p.graph.len()] }
    }

    /// The cost of vertex `v` placed from `s_m` besides its transition: its fitness plus
    /// the control terms (≥ 0, so the heuristic's fitness bounds still hold).
    pub(crate) fn cost(&mut self, v: usize, s_m: f64) -> f64 {
        self.shape_cost(v, s_m) + self.control_cost(v, s_m)
    }

    /// The control terms of vertex `v` placed from `s_m` (0 without control).
    pub(crate) fn control_cost(&self, v: usize, s_m: f64) -> f64 {
        self.p.control.map_or(0.0, |c| c.cost(v, s_m, self.p.graph.advance_m[v]))
    }

    /// The fitness cost of vertex `v` placed from `s_m`.
    fn shape_cost(&mut self, v: usize, s_m: f64) -> f64 {
        let (cost, memo) = self.shape(v, s_m);
        if let Some(m) = memo {
            self.last[v] = m;
        }
        cost
    }

    /// [`FitnessMemo::cost`] of each vertex of `vs` (distinct) placed at the route's start,
    /// on all cores (a large graph's A* starts from every vertex), memos as
    /// [`FitnessMemo::cost`] leaves them one by one.
    fn start_costs(&mut self, vs: &[usize]) -> Vec<f64> {
        let this = &*self;
        let costs: Vec<(f64, Option<Memo>)> = vs
            .par_iter()
            .with_min_len(1024)
            .map(|&v| {
                let (fit, memo) = this.shape(v, 0.0);
                (fit + this.control_cost(v, 0.0), memo)
            })
            .collect();
        vs.iter()
            .zip(costs)
            .map(|(&v, (cost, memo))| {
                if let Some(m) = memo {
                    self.last[v] = m;
                }
                cost
            })
            .collect()
    }

    /// Stores `memo` as vertex `v`'s last one-curvature evaluation.
    pub(crate) fn remember(&mut self, v: usize, memo: Memo) {
        self.last[v] = memo;
    }

    /// The fitness cost of vertex `v` placed from `s_m`, and the memo to store for it.
    pub(crate) fn shape(&self, v: usize, s_m: f64) -> (f64, Option<Memo>) {
        self.shape_after(v, s_m, None)
    }

    /// [`FitnessMemo::shape`] with `newer` (if any) in place of `v`'s stored memo.
    pub(crate) fn shape_after(&self, v: usize, s_m: f64, newer: Option<Memo>) -> (f64, Option<Memo>) {
        let memo = newer.unwrap_or(self.last[v]);
        if s_m >= memo.from && s_m <= memo.to {
            return (memo.cost, None);
        }
        let (behind, ahead) = self.reach[v];
        // No stretch of one curvature is as long as the vertex reaches (a sine), and none
        // beyond the ends either: the shortcut cannot apply.
        if self.shortest_reach > self.longest_run_m && s_m + behind >= 0.0 && s_m + ahead <= self.p.length_m {
            return (self.p.fitness(v, s_m), None);
        }
        let curvature = self.p.table.curvature_index();
        let (from, to) = (s_m + behind - TABLE_STEP_M, s_m + ahead + TABLE_STEP_M);
        let Some((kappa, (lo, hi))) = curvature.one_curvature_span(from, to) else {
            return (self.p.fitness(v, s_m), None);
        };
        let cost = if (memo.kappa - kappa).abs() <= ONE_CURVATURE {
            memo.cost
        } else {
            let yaw: f64 = self.p.graph.steps(v).map(|(d, turn)| (kappa * d - turn).abs()).sum();
            fitness_cost(yaw, self.p.fitness_scale_rad)
        };
        (cost, Some(Memo { kappa, cost, from: lo - behind + TABLE_STEP_M, to: hi - ahead - TABLE_STEP_M }))
    }
}

/// Expansions between two progress reports.
pub(crate) const PROGRESS_EVERY: u64 = 1 << 14;

/// Tells the problem's progress every [`PROGRESS_EVERY`] expansions.
pub(crate) fn tick(p: &Problem, expanded: u64) {
    if expanded.is_multiple_of(PROGRESS_EVERY) {
        p.progress.advance(PROGRESS_EVERY);
    }
}

/// A search node: a primitive placed at a route position, reached with cost `g` (24
/// bytes: searches make hundreds of thousands, and on a fresh process every page of them
/// costs). Where it starts (its parent's end) and its two costs are recovered when a plan
/// is traced.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Node {
    /// Route position after this primitive (where the next one starts).
    pub(crate) s_end: f64,
    pub(crate) g: f64,
    pub(crate) vertex: u32,
    pub(crate) parent: u32,
}

const NO_PARENT: u32 = u32::MAX;

impl Node {
    /// Vertex `v` as a plan's first primitive, at the route's start: it pays its fitness
    /// (and its transition from the problem's entry, if it has one).
    pub(crate) fn first(p: &Problem, v: usize, fitness: f64) -> Node {
        let g = p.entry_cost(v) + fitness;
        Node { s_end: p.graph.advance_m[v], g, vertex: v as u32, parent: NO_PARENT }
    }

    /// Vertex `t` after node `parent` (`cur`), over an edge costing `ct`, with fitness `cf`.
    pub(crate) fn next(p: &Problem, cur: &Node, parent: u32, t: usize, ct: f64, cf: f64) -> Node {
        Node { s_end: cur.s_end + p.graph.advance_m[t], g: cur.g + ct + cf, vertex: t as u32, parent }
    }
}

/// A heap entry ordered by smallest key first, then by node index (deterministic ties).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Entry {
    pub(crate) key: f64,
    pub(crate) node: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.key.total_cmp(&self.key).then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The plan ending at node `at`: each step starts where its parent ended, and its costs
/// are those the search added (the edge's, and the fitness where it starts).
pub(crate) fn trace(p: &Problem, fitness: &mut FitnessMemo, nodes: &[Node], mut at: u32, expanded: u64) -> Found {
    let end_s_m = nodes[at as usize].s_end;
    let mut steps = Vec::new();
    while at != NO_PARENT {
        let n = &nodes[at as usize];
        let v = n.vertex as usize;
        let (s_m, cost_transition) = match nodes.get(n.parent as usize) {
            Some(parent) => {
                let edges = p.graph.successors(parent.vertex as usize).filter(|&(t, _)| t == v);
                (parent.s_end, edges.map(|(_, c)| c).fold(f64::INFINITY, f64::min))
            }
            None => (0.0, p.entry_cost(v)),
        };
        steps.push(Step { vertex: v, s_m, cost_transition, cost_fitness: fitness.cost(v, s_m) });
        at = n.parent;
    }
    steps.reverse();
    Found { steps, end_s_m, expanded }
}

/// A* from any of `starts`, then the paper's search from `paper_start` as a check (see
/// the module docs): the cheaper of the two, with both searches' expansions counted.
pub fn astar_checked(
    p: &Problem,
    starts: &[usize],
    position_step_m: f64,
    paper_start: Option<usize>,
) -> Result<Found, NoPlan> {
    let cost_to_go = CostToGo::new(p.graph, p.table, p.goal_m(), p.fitness_scale_rad);
    let found = optimal(p, &cost_to_go, starts, position_step_m);
    let bound = found.as_ref().map_or(f64::INFINITY, Found::cost);
    let spent = found.as_ref().map_or_else(|e| e.expanded(), |f| f.expanded);
    let check = match paper_start {
        Some(v) => paper_check(p, v, bound, &cost_to_go),
        None => Err(NoPlan::NoUsableVertex),
    };
    match (found, check) {
        (_, Ok(Some(cheaper))) => Ok(Found { expanded: cheaper.expanded + spent, ..cheaper }),
        (Ok(f), Ok(None)) => Ok(f),
        (Ok(f), Err(e)) => Ok(Found { expanded: f.expanded + e.expanded(), ..f }),
        (Err(e), _) => Err(e),
    }
}

/// Largest state space (vertices × position bins) that [`optimal`] may sweep.
pub const SWEEP_STATES: usize = 1 << 22;
/// [`optimal`] gives up on A* and sweeps once A* has expanded this fraction (1/·) of
/// the state space. A sweep state costs about half an A* expansion, so switching after
/// 1/f of the space costs at most about 1 + f/2 times pure A* (where A* would have
/// finished just after the switch: 5× here) and saves 1 − 1/f − 1/2 of it where A* would
/// have expanded everything (37 % here).
pub const SWEEP_AFTER: usize = 8;
/// On state spaces up to this size a whole sweep takes some tens of milliseconds at most,
/// so there [`optimal`] switches after 1/32 of the space ([`SWEEP_AFTER_SMALL`]): the
/// worst case is then small in absolute terms, and the exhaustive case (the paper's small
/// graph) saves 47 %.
pub const SWEEP_SMALL_STATES: usize = 1 << 19;
/// The fraction (1/·) for state spaces up to [`SWEEP_SMALL_STATES`].
pub const SWEEP_AFTER_SMALL: usize = 32;

/// The optimal plan over (vertex, position bin) states: by A*, or, where A* turns out to
/// expand a good part of a small state space (see [`sweep`]), by a sweep (the expansions
/// of both counted).
pub fn optimal(p: &Problem, cost_to_go: &CostToGo, starts: &[usize], position_step_m: f64) -> Result<Found, NoPlan> {
    let space = state_space(p, position_step_m);
    if space > SWEEP_STATES {
        return astar(p, cost_to_go, starts, position_step_m, p.max_expansions);
    }
    let fraction = if space <= SWEEP_SMALL_STATES { SWEEP_AFTER_SMALL } else { SWEEP_AFTER };
    let limit = ((space / fraction) as u64).clamp(1, p.max_expansions);
    match astar(p, cost_to_go, starts, position_step_m, limit) {
        Err(NoPlan::Budget(spent)) if spent < p.max_expansions => {
            let rest = Problem { max_expansions: p.max_expansions - spent, ..*p };
            match sweep(&rest, cost_to_go, starts, position_step_m) {
                Ok(f) => Ok(Found { expanded: f.expanded + spent, ..f }),
                Err(e) => Err(e.after(spent)),
            }
        }
        other => other,
    }
}

/// Position bins of A*'s states: `round(s / step)` for `s` in `[0, L + tol]`.
/// The problem's (vertex, position bin) states: what [`optimal`] would sweep.
pub fn state_space(p: &Problem, position_step_m: f64) -> usize {
    p.graph.len().saturating_mul(bin_count(p, position_step_m))
}

fn bin_count(p: &Problem, position_step_m: f64) -> usize {
    ((p.length_m + p.tolerance_m) / position_step_m + 0.5).max(0.0) as usize + 1
}

/// Most (vertex, position bin) states A* indexes in flat arrays (12 bytes each, allocated
/// zeroed so that pages are touched only where states are); larger problems use a hash
/// map.
const DENSE_STATES: usize = 1 << 24;

/// The map from (vertex, position bin) to the state's best path so far: its node and that
/// node's cost (kept here so that checking a successor against it does not touch the node
/// array).
enum StateIndex {
    /// `node[bin·n + v]` = node index + 1 (0: not reached) and `g[bin·n + v]` its cost.
    Dense {
        node: Vec<u32>,
        g: Vec<f64>,
        n: usize,
    },
    Hashed(StateMap<(u32, i64), (u32, f64)>),
}

impl StateIndex {
    /// The index for `n` vertices and `bins` position bins: flat if `dense` allows.
    fn new(n: usize, bins: usize, dense: usize) -> StateIndex {
        match n.checked_mul(bins) {
            Some(size) if size <= dense => StateIndex::Dense { node: vec![0; size], g: vec![0.0; size], n },
            _ => StateIndex::Hashed(StateMap::default()),
        }
    }

    fn get(&self, v: u32, bin: i64) -> (u32, f64) {
        match self {
            StateIndex::Dense { node, g, n } => {
                let i = bin as usize * n + v as usize;
                (node[i], g[i])
            }
            StateIndex::Hashed(map) => map.get(&(v, bin)).copied().unwrap_or_default(),
        }
    }

    /// True if the state already has a path costing at most `g`.
    fn covers(&self, v: u32, bin: i64, g: f64) -> bool {
        let (node, best) = self.get(v, bin);
        node != 0 && best <= g + 1e-12
    }

    /// The state's best node, if any.
    fn node(&self, v: u32, bin: i64) -> Option<u32> {
        self.get(v, bin).0.checked_sub(1)
    }

    fn set(&mut self, v: u32, bin: i64, at: u32, cost: f64) {
        match self {
            StateIndex::Dense { node, g, n } => {
                let i = bin as usize * *n + v as usize;
                node[i] = at + 1;
                g[i] = cost;
            }
            StateIndex::Hashed(map) => {
                map.insert((v, bin), (at + 1, cost));
            }
        }
    }
}

/// Optimal search over (vertex, position bin) from any of `starts` with the heuristic
/// `cost_to_go` (see the module docs).
///
/// A successor's fitness, the costly part of a step, is computed only when its state has
/// no path already as cheap as the step with the heuristic table's lower bound on that
/// fitness. Nodes are never changed once made (a state reached more cheaply gets a new
/// node), so every parent chain is a real path with the positions its costs were computed
/// at.
/// It stops with [`NoPlan::Budget`] after `limit` expansions.
pub fn astar(
    p: &Problem,
    cost_to_go: &CostToGo,
    starts: &[usize],
    position_step_m: f64,
    limit: u64,
) -> Result<Found, NoPlan> {
    let g = p.graph;
    let mut fitness = FitnessMemo::new(p);
    let goal = p.goal_m();
    let h = |v: usize, s: f64| cost_to_go.at(v, goal - s);
    let per_bin = 1.0 / position_step_m;
    // Positions are ≥ 0 here, so adding ½ and truncating rounds.
    let bin = |s: f64| (s * per_bin + 0.5) as i64;
    let mut nodes: Vec<Node> = Vec::new();
    let mut states = StateIndex::new(g.len(), bin_count(p, position_step_m), DENSE_STATES);
    let mut heap = BinaryHeap::new();
    // Stores n as its state's path if it is the cheapest yet, and queues it.
    let add = |nodes: &mut Vec<Node>, states: &mut StateIndex, heap: &mut BinaryHeap<Entry>, n: Node| {
        let b = bin(n.s_end);
        if states.covers(n.vertex, b, n.g) {
            return;
        }
        let i = nodes.len() as u32;
        nodes.push(n);
        states.set(n.vertex, b, i, n.g);
        heap.push(Entry { key: n.g + p.weight * h(n.vertex as usize, n.s_end), node: i });
    };
    let first: Vec<usize> =
        starts.iter().copied().filter(|&v| g.moves_forward(v) && !p.overshoots(g.advance_m[v])).collect();
    for (&v, cost) in first.iter().zip(fitness.start_costs(&first)) {
        add(&mut nodes, &mut states, &mut heap, Node::first(p, v, cost));
    }
    if nodes.is_empty() {
        return Err(p.no_start(starts));
    }
    let mut expanded = 0u64;
    // Every node is queued once, when made, so it comes up once.
    while let Some(Entry { node, .. }) = heap.pop() {
        let cur = nodes[node as usize];
        // A node superseded by a cheaper path to its state.
        if states.node(cur.vertex, bin(cur.s_end)) != Some(node) {
            continue;
        }
        expanded += 1;
        tick(p, expanded);
        if p.is_goal(cur.s_end) {
            return Ok(trace(p, &mut fitness, &nodes, node, expanded));
        }
        if expanded >= limit {
            return Err(NoPlan::Budget(expanded));
        }
        let floors = cost_to_go.fitness_floors(goal - cur.s_end);
        for (t, ct) in g.successors(cur.vertex as usize) {
            let s_end = cur.s_end + g.advance_m[t];
            if p.overshoots(s_end) {
                continue;
            }
            if states.covers(t as u32, bin(s_end), cur.g + ct + floors.at(t) as f64) {
                continue;
            }
            let cf = fitness.cost(t, cur.s_end);
            add(&mut nodes, &mut states, &mut heap, Node::next(p, &cur, node, t, ct, cf));
        }
    }
    Err(p.unreachable(expanded))
}

/// The same optimum over the same states as [`astar`], by a forward sweep: every edge
/// moves the body forward, so position bins can be settled in route order (a dynamic
/// programme, a state's path the cheapest arrival from earlier bins, or from its own bin
/// for primitives advancing less than half a bin). Where A* would expand most states
/// anyway (small graphs, whose many near-equal cycles leave most states within the
/// heuristic's slack of the optimum), this does the same work without a priority queue
/// and in memory order. States that cannot finish below the best goal reached so far
/// (`g + h ≥` its cost) are not extended. Needs `n × bins` slots in memory.
pub fn sweep(p: &Problem, cost_to_go: &CostToGo, starts: &[usize], position_step_m: f64) -> Result<Found, NoPlan> {
    let g = p.graph;
    let mut fitness = FitnessMemo::new(p);
    let n = g.len();
    let goal = p.goal_m();
    let limit = p.length_m + p.tolerance_m;
    let per_bin = 1.0 / position_step_m;
    // Positions are ≥ 0 here, so adding ½ and truncating rounds.
    let bin = |s: f64| (s * per_bin + 0.5) as usize;
    let bins = bin(limit) + 1;
    // Per state (`bin·n + v`): its best cost so far plus one (costs are ≥ 0, so 0 means
    // not reached and the arrays can start zeroed, untouched) and that path's node + 1.
    let mut best_g = vec![0.0f64; n * bins];
    let mut node_of = vec![0u32; n * bins];
    let covered = |best_g: &[f64], i: usize, cost: f64| best_g[i] != 0.0 && best_g[i] <= cost + 1.0 + 1e-12;
    // About one node per state (a path is replaced in place until its state is expanded);
    // reserved, not touched, so that the array never moves.
    let mut nodes: Vec<Node> = Vec::with_capacity(n * bins + n * bins / 4);
    let mut best: Option<u32> = None;
    for &v in starts.iter().filter(|&&v| g.moves_forward(v)) {
        let first = Node::first(p, v, fitness.cost(v, 0.0));
        let i = bin(first.s_end.min(limit)) * n + v;
        if p.overshoots(first.s_end) || covered(&best_g, i, first.g) {
            continue;
        }
        nodes.push(first);
        (best_g[i], node_of[i]) = (first.g + 1.0, nodes.len() as u32);
        if p.is_goal(first.s_end) && best.is_none_or(|j| first.g < nodes[j as usize].g) {
            best = Some(nodes.len() as u32 - 1);
        }
    }
    if nodes.is_empty() {
        return Err(p.no_start(starts));
    }
    let mut expanded = 0u64;
    let mut queue: Vec<u32> = Vec::new();
    // Per vertex, the last node expanded (+ 1): a vertex can be queued twice in one bin.
    let mut done = vec![0u32; n];
    // The edges of one expansion that pass the cheap test, gathered without branching.
    let degree = (0..n).map(|v| (g.offsets[v + 1] - g.offsets[v]) as usize).max().unwrap_or(0);
    let mut passed = vec![0u32; degree];
    // Each edge's target, cost and the target's advance side by side: the cheap test reads
    // one record per edge.
    let edges: Vec<(f64, f64, usize)> =
        g.targets.iter().zip(&g.cost).map(|(&t, &c)| (c, g.advance_m[t as usize], t as usize)).collect();
    for b in 0..bins {
        queue.extend((0..n as u32).rev().filter(|&v| node_of[b * n + v as usize] != 0));
        while let Some(v) = queue.pop() {
            let node = node_of[b * n + v as usize] - 1;
            let cur = nodes[node as usize];
            // Expanded already, or a goal (extending one only adds cost).
            if done[v as usize] == node + 1 || p.is_goal(cur.s_end) {
                continue;
            }
            done[v as usize] = node + 1;
            if best
                .is_some_and(|j| cur.g + p.weight * cost_to_go.at(v as usize, goal - cur.s_end) >= nodes[j as usize].g)
            {
                continue;
            }
            expanded += 1;
            tick(p, expanded);
            if expanded >= p.max_expansions {
                return Err(NoPlan::Budget(expanded));
            }
            // First the cheap test for every edge: the successor's state must not already
            // hold a path as cheap as this step with its fitness at the table's bound.
            let floors = cost_to_go.fitness_floors(goal - cur.s_end);
            let (from, to) = (g.offsets[v as usize] as usize, g.offsets[v as usize + 1] as usize);
            let mut count = 0;
            for (k, &(cost, advance, t)) in edges[from..to].iter().enumerate() {
                let s_end = cur.s_end + advance;
                let i = bin(s_end.min(limit)) * n + t;
                let bound = cur.g + cost + floors.at(t) as f64;
                passed[count] = k as u32;
                count += usize::from(s_end <= limit && !covered(&best_g, i, bound));
            }
            // Then the fitness, for the few that passed.
            for &k in &passed[..count] {
                let e = from + k as usize;
                let t = g.targets[e] as usize;
                let next = Node::next(p, &cur, node, t, g.cost[e], fitness.cost(t, cur.s_end));
                let (at, i) = (bin(next.s_end), bin(next.s_end) * n + t);
                if covered(&best_g, i, next.g) {
                    continue;
                }
                // A state's path not yet expanded has no children: it is replaced in place
                // (every state of a later bin; one of this bin only before its expansion),
                // unless it is the best goal so far (a bin can straddle the goal's start).
                let slot = match node_of[i] {
                    0 => None,
                    k if (at > b || done[t] != k) && best != Some(k - 1) => Some(k - 1),
                    _ => None,
                };
                let index = match slot {
                    Some(k) => {
                        nodes[k as usize] = next;
                        k
                    }
                    None => {
                        nodes.push(next);
                        nodes.len() as u32 - 1
                    }
                };
                (best_g[i], node_of[i]) = (next.g + 1.0, index + 1);
                if p.is_goal(next.s_end) && best.is_none_or(|j| next.g < nodes[j as usize].g) {
                    best = Some(index);
                }
                if at == b {
                    queue.push(t as u32);
                }
            }
        }
    }
    match best {
        Some(i) => Ok(trace(p, &mut fitness, &nodes, i, expanded)),
        None => Err(p.unreachable(expanded)),
    }
}
