//! A*'s heuristic: a lower bound on the cost (transition and fitness) of finishing the
//! route from a vertex with a given remaining length r (to the goal, `L − tol`).
//!
//! It has two parts.
//!
//! 1. **Cost per metre** ([`crate::ratio`]): the least ratio λ of cost to forward progress
//!    over the graph's cycles, and potentials x with reduced edge costs
//!    `ĉ(v, w) = c(v, w) + F_w − λ·a_w + x(w) − x(v) ≥ 0` (`a_w` the advance of w, `F_w`
//!    a fitness bound valid on the whole route). A sequence v → u₁ → … → u_m covering
//!    r then costs exactly `λ·r + x(v) + [λ·(Σa − r) + Σĉ − x(u_m)]`.
//! 2. **A table J over distance levels** for the bracket: `J[v][k]` bounds it from below
//!    for `r ∈ [kΔ, (k+1)Δ)`, by a backward dynamic programme
//!
//!    `J[v][k] = min over edges v → w of ĉ_k(v, w) + min(J[w][j], J[w][j + 1])`,
//!    `j = k − ⌈a_w/Δ⌉`, and `J[w][j < 0] = −x(w)` (the goal reached),
//!
//!    where ĉ_k uses w's fitness bound for level k. After w the remaining length lies in
//!    `[kΔ − a_w, (k+1)Δ − a_w)`, which touches at most levels j and j + 1, so taking the
//!    smaller never overestimates. Because λ·r is computed exactly at query time, the
//!    table's rounding of distances costs only the small bracket, not λ per step: on a
//!    10k-primitive graph this cut A*'s expansions on a 40 m line from 4.1M (a table of
//!    transition costs alone) to 16k.
//!
//! `h(v, r) = max(0, λ·r + x(v) + J[v][⌊r/Δ⌋])` never overestimates, so A* stays optimal.
//!
//! **Fitness bounds** (module `bounds`). A frame of w with forward step `d_f` and own
//! turning `Δh_f` is forced through `|Δθ_route − Δh_f|`, and the route turns on that step
//! by `d_f·κ` for a curvature κ in the range of the route's curvature over the stretch the
//! frame can cover (the heading table is piecewise linear, so this holds exactly for it).
//! So `F ≥ Σ_f dist(Δh_f, d_f·[κ_lo, κ_hi]) / (σ ln 10)`. For the table the stretch of
//! each frame is known to within Δ (one load per frame from
//! [`crate::fitness::CellRuns`], runs of curvature cells covering it); for λ it is the
//! whole route. On a line or a circle the range is a point and the bound is w's exact
//! fitness. Near a polyline's (filleted) corner the range is wide; there the table's
//! bounds also use the route's headings (exact range queries on
//! [`crate::fitness::CurvatureIndex`]): a frame's turning lies between the heading
//! differences of where it can start and end, and a run of frames near the corner cannot
//! all be spared it, `Σ_f |Δθ_f − Δh_f| ≥ |Σ_f Δθ_f − Σ_f Δh_f|`, with the run's turning
//! bounded the same way.
//! Every bound also adds w's [`PlanGraph::step_floor`], the least its control terms
//! ([`crate::control`]) can cost wherever it is placed.
//!
//! **Straight routes.** On a line every bound is the vertex's exact fitness on a line and
//! the rows count distance back from the goal, so λ, the potentials and the first rows
//! are the same for every straight route: [`straight_table`] computes them once, `mps
//! graph` stores them with the graph, and [`CostToGo::new`] reads them (and computes only
//! the levels beyond them) when the view and knobs are those they were made for.
//!
//! Vertices that do not move forward are left out, as in the searches. The table has
//! `vertices × (K + 1)` entries with `Δ = max(MIN_STEP_M, reach / MAX_LEVELS)` (the
//! finer [`FINE_STEP_M`] on routes that are largely stretches of one curvature but not
//! one throughout: a polyline's fillets are placed twice as precisely); building it
//! costs `edges × K` steps (levels in parallel over vertices) plus, on routes whose
//! curvature varies, one fitness bound per vertex and level.

use crate::bounds::{
    heading_lens, least_forced_yaw_quick, least_forced_yaw_quick_stepped, least_forced_yaw_runs,
    least_forced_yaw_stepped, reach_extent, shape_forced_yaw, vertex_bounds, HEADING_RUNS_FROM,
};
use crate::fill::{fill, Levels};
use crate::fitness::{CurvatureIndex, HeadingTable, ONE_CURVATURE, TABLE_STEP_M};
use crate::ratio::RatioBound;
use crate::shapes::Shapes;
use crate::stored::{ladder_rung, stored};
pub use crate::stored::{ratio_ladder, straight_levels, straight_table, LADDER_KAPPAS, STRAIGHT_LEVELS};
use crate::view::PlanGraph;
use mps_model::formats::graph::StraightTable;
use rayon::prelude::*;
use std::sync::Arc;

/// Finest distance step of the table, metres.
pub const MIN_STEP_M: f64 = 0.1;
/// The table's distance step on routes made mostly of stretches of one curvature (a
/// polyline's straight segments and fillets; [`FINE_SHARED`]), metres. There the per-level
/// fitness bounds are mostly shared rows, so halving the step costs about twice the
/// table's relaxation, and the finer windows place the fillets twice as precisely: on the
/// 12k-primitive tiled graph the zig-zag `polyline:0,0;2,3;0,6;2,9;0,12` went from 200k
/// expanded states to 153 (docs/DECISIONS.md, "Bounded search"). On routes whose
/// curvature varies everywhere (a sine) every level's row is its own and the step stays
/// [`MIN_STEP_M`].
pub const FINE_STEP_M: f64 = 0.05;
/// Least share of levels whose vertices see one curvature for [`FINE_STEP_M`] (the
/// zig-zag's is 0.45, a sine's and the figure-eight's 0). A route of one curvature (a
/// line, a circle) keeps [`MIN_STEP_M`]: its fitness bounds are exact already.
pub const FINE_SHARED: f64 = 0.25;
/// Most distance levels of the table.
pub const MAX_LEVELS: usize = 1024;
/// Fewest distance levels the edge budget may leave.
pub const MIN_LEVELS: usize = 64;
/// Most cells (vertices × levels) of the table, 512 MB of `f32`. The levels are not made
/// coarser to save build time on large graphs: since natural continuations cost 0, a
/// level much longer than a primitive's advance lets the table's rounding drop most of
/// λ·r's bracket, and A* explodes (100k tiled graph, 40 m line: 0.41 m levels, over 60 s;
/// 0.1 m levels, 101 states; docs/DECISIONS.md, "Bounded search").
pub const TABLE_CELLS: usize = 1 << 27;
/// Fewest of a group's levels that need a vertex's tight-loop or quick bound for which
/// it is computed for all the group's levels at once (fewer, level by level: the group's
/// loop does the work of all 16; 100k tiled graph, zig-zag, quick bound: 1.45–1.54 s with
/// 4 against 1.53–1.64 with 1).
const GROUP_LEVELS: usize = 4;
/// Levels per task of the per-level fitness bounds.
const BOUND_LEVELS: usize = 16;

/// J's rows, level-major: built for the route, the graph's stored straight-route rows
/// when they cover every level, or straight rows a windowed route's first straight window
/// built for the rest (both shared, not copied; rows past the route's levels unread).
#[derive(Debug, Clone)]
enum Table {
    Built(Vec<f32>),
    Stored(Arc<StraightTable>),
    Shared(Arc<Vec<f32>>),
}

impl Table {
    fn cells(&self) -> &[f32] {
        match self {
            Table::Built(cells) => cells,
            Table::Stored(t) => &t.table,
            Table::Shared(cells) => cells,
        }
    }
}

/// The heuristic's lower bounds on the vertices' fitness costs.
#[derive(Debug, Clone)]
enum Fitness {
    /// One per vertex: the route's curvature is constant.
    One(Vec<f32>),
    /// A row per level (`per_row` levels to a row) for a start in the level's window, of
    /// a slot per shape: vertex v's is `shapes.slot[v]`, near-alike vertices sharing one
    /// ([`crate::shapes`]).
    Levels { rows: Vec<f32>, shapes: Arc<Shapes> },
}

/// A row of lower bounds on the vertices' fitness costs ([`CostToGo::fitness_floors`]).
#[derive(Clone, Copy)]
pub struct Floors<'a> {
    pub(crate) row: &'a [f32],
    pub(crate) slot: Option<&'a [u32]>,
}

impl Floors<'_> {
    /// Vertex v's bound.
    #[inline]
    pub fn at(&self, v: usize) -> f32 {
        match self.slot {
            Some(slot) => self.row[slot[v] as usize],
            None => self.row[v],
        }
    }
}

/// λ and potentials for every stretch of one route (the windows of [`crate::window`]):
/// from fitness bounds over the route's whole curvature range and the straight
/// continuation beyond its ends, widened by `PER_METRE_MARGIN` (a window's table samples
/// the headings from its own start, which can round a cell's curvature a little past the
/// whole table's), so that every window's per-level bounds are at least these and its
/// reduced costs stay ≥ 0. Each window then skips policy iteration. Where the graph's
/// stored ladder holds, its least rung covering that range is taken instead
/// ([`ratio_ladder`]; the same widening), and the plan runs no policy iteration at all.
#[derive(Debug)]
pub struct RoutePerMetre {
    lambda: f64,
    potential: Vec<f64>,
    /// The graph's shapes ([`crate::shapes`]), made by the first window that needs them
    /// (with the address of the graph they were made for) and shared by the rest: on the
    /// 100k-primitive graph they take a pass over 3M frames.
    shapes: std::sync::OnceLock<(usize, Arc<Shapes>)>,
    /// The rows of the route's straight windows ([`StraightRows`]), made by the first that
    /// needs them and extended by a longer one: on a straight stretch the rows count
    /// distance back from the window's goal, so every straight window of the route has the
    /// same (a 1 km line: 27 windows).
    straight: std::sync::Mutex<Option<StraightRows>>,
}

/// J's rows on straight windows of one route ([`RoutePerMetre`]): for the graph at an
/// address, the table's step, λ and the windows' one curvature (bits), and whether λ and
/// the potentials are the graph's stored ones or the route's; as many rows as the longest
/// window so far needed.
#[derive(Debug)]
struct StraightRows {
    key: (usize, u64, u64, u64, bool),
    rows: usize,
    cells: Arc<Vec<f32>>,
}

/// How far [`RoutePerMetre`] widens the route's curvature range, per metre.
pub(crate) const PER_METRE_MARGIN: f64 = 1e-3;

impl RoutePerMetre {
    /// λ and the potentials on `g` for the route of `table`, fitness scale `sigma_rad`: the
    /// stored rung's where the ladder holds, else by policy iteration.
    pub fn new(g: &PlanGraph, table: &HeadingTable, sigma_rad: f64) -> RoutePerMetre {
        let (lo, hi) = route_curvature(table);
        if let Some((lambda, x)) = ladder_rung(g, sigma_rad, (lo, hi)) {
            return RoutePerMetre {
                lambda,
                potential: x.to_vec(),
                shapes: Default::default(),
                straight: Default::default(),
            };
        }
        let kappa = (lo.min(0.0) - PER_METRE_MARGIN, hi.max(0.0) + PER_METRE_MARGIN);
        let scale = 1.0 / (sigma_rad * std::f64::consts::LN_10);
        let ratio = RatioBound::new(g, &vertex_bounds(g, kappa, scale));
        RoutePerMetre {
            lambda: ratio.per_metre(),
            potential: ratio.potentials().to_vec(),
            shapes: Default::default(),
            straight: Default::default(),
        }
    }
}

/// The table of a straight window (one curvature `kappa` throughout, λ `lambda` and
/// potentials the graph's stored ones if `stored` else `per_metre`'s, step `step_m`,
/// `levels` levels) on `g`: the rows the route's earlier straight windows made
/// (`per_metre`) if they reach that far, else `build`'s, given those rows as a prefix, and
/// kept for the next. Without `per_metre` (a whole route) just `build`'s.
fn straight_rows(
    g: &PlanGraph,
    per_metre: Option<&RoutePerMetre>,
    (step_m, lambda, kappa, stored, levels): (f64, f64, f64, bool, usize),
    build: impl FnOnce(Option<(&[f32], usize)>) -> Vec<f32>,
) -> Table {
    let Some(mut kept) = per_metre.and_then(|r| r.straight.lock().ok()) else {
        return Table::Built(build(None));
    };
    let key = (g as *const PlanGraph as usize, step_m.to_bits(), lambda.to_bits(), kappa.to_bits(), stored);
    let prefix = match kept.as_ref().filter(|k| k.key == key) {
        Some(k) if k.rows > levels => return Table::Shared(k.cells.clone()),
        Some(k) => Some((k.cells.clone(), k.rows - 1)),
        None => None,
    };
    let cells = Arc::new(build(prefix.as_ref().map(|(c, last)| (&c[..], *last))));
    *kept = Some(StraightRows { key, rows: levels + 1, cells: cells.clone() });
    Table::Shared(cells)
}

/// `g`'s shapes ([`crate::shapes`]): those `per_metre` keeps for the graph it was made on
/// (made there on first use), else new ones.
fn shapes_of(g: &PlanGraph, per_metre: Option<&RoutePerMetre>) -> Arc<Shapes> {
    let address = g as *const PlanGraph as usize;
    let kept = per_metre.map(|r| r.shapes.get_or_init(|| (address, Arc::new(Shapes::new(g, true)))));
    match kept {
        Some((at, shapes)) if *at == address && shapes.slot.len() == g.len() => shapes.clone(),
        _ => Arc::new(Shapes::new(g, true)),
    }
}

/// The least and greatest curvature of the route of `table` and of its straight
/// continuation beyond the ends (κ = 0).
fn route_curvature(table: &HeadingTable) -> (f64, f64) {
    let curvature = table.curvature_index();
    curvature.range(-TABLE_STEP_M, curvature.length_m() + TABLE_STEP_M)
}

/// The heuristic: λ, the potentials and the table J.
#[derive(Debug, Clone)]
pub struct CostToGo {
    step_m: f64,
    levels: usize,
    n: usize,
    table: Table,
    /// Least cost per metre λ.
    lambda: f64,
    /// Potentials x per vertex.
    potential: Vec<f64>,
    /// Fitness lower bounds, per vertex or per level.
    fitness: Fitness,
    /// Levels per row of `fitness` (when per level).
    per_row: usize,
}

impl Drop for CostToGo {
    /// A built table's cells go to the next table ([`crate::fill::recycle`]).
    fn drop(&mut self) {
        if let Table::Built(cells) = &mut self.table {
            crate::fill::recycle(std::mem::take(cells));
        }
    }
}

impl CostToGo {
    /// The table for a route of these headings whose goal lies `goal_m` metres along it;
    /// fitness costs use the scale `sigma_rad` (see [`crate::fitness`]).
    pub fn new(g: &PlanGraph, table: &HeadingTable, goal_m: f64, sigma_rad: f64) -> CostToGo {
        CostToGo::with_per_metre(g, table, goal_m, sigma_rad, None, 0.0)
    }

    /// [`CostToGo::new`], with λ and the potentials given (`per_metre`, made for a route this
    /// table is a stretch of) instead of computed, and on routes whose curvature varies
    /// (but for the fine step, [`FINE_STEP_M`]) each row of per-level fitness bounds shared
    /// by as many levels as fit in `row_m` metres (at least one): a row's bound holds for a
    /// start anywhere in its levels' windows together, so it is looser, and costs a row's
    /// share of the bounds' time ([`CostToGo::shares_rows`]).
    pub fn with_per_metre(
        g: &PlanGraph,
        table: &HeadingTable,
        goal_m: f64,
        sigma_rad: f64,
        per_metre: Option<&RoutePerMetre>,
        row_m: f64,
    ) -> CostToGo {
        let n = g.len();
        let reach = goal_m.max(0.0);
        let (behind, ahead) = reach_extent(g);
        let scale = 1.0 / (sigma_rad * std::f64::consts::LN_10);
        // Fitness bounds. The frames of a vertex w placed at level k (starting somewhere
        // in (goal − (k+1)Δ, goal − kΔ]) each cover a stretch known to within Δ; the route
        // turns on it by the frame's forward step times a curvature in that stretch's range.
        let curvature = table.curvature_index();
        let whole_kappa = curvature.range(behind - TABLE_STEP_M, goal_m + ahead + TABLE_STEP_M);
        // On a line or a circle one bound holds everywhere.
        let constant = whole_kappa.0 == whole_kappa.1;
        // As fine as the least step allows, within MAX_LEVELS and the table's memory
        // budget: FINE_STEP_M where the route is largely stretches of one curvature but not
        // one curvature throughout (many levels then share a row of fitness bounds, see
        // below), else MIN_STEP_M.
        let budget = (TABLE_CELLS / n.max(1)).clamp(MIN_LEVELS, MAX_LEVELS);
        let shared = |step_m: f64| {
            let levels = (reach / step_m).ceil() as usize;
            let one = (0..=levels)
                .filter(|&k| {
                    let (lo, hi) = (goal_m - (k + 1) as f64 * step_m, goal_m - k as f64 * step_m);
                    curvature.one_curvature(lo + behind - TABLE_STEP_M, hi + ahead + TABLE_STEP_M).is_some()
                })
                .count();
            one as f64 / (levels + 1) as f64
        };
        let inside_kappa = curvature.range_within(0.0, goal_m);
        let fine = inside_kappa.1 - inside_kappa.0 > ONE_CURVATURE && shared(FINE_STEP_M) >= FINE_SHARED;
        let least_step = if fine { FINE_STEP_M } else { MIN_STEP_M };
        let step_m = (reach / budget as f64).max(least_step);
        let levels = (reach / step_m).ceil() as usize;
        let bounds_for = |kappa: (f64, f64)| vertex_bounds(g, kappa, scale);
        let whole = bounds_for(whole_kappa);
        // Levels per row of fitness bounds: a row holds for starts anywhere in its levels'
        // windows together. Not on the fine step: there most rows are shared by levels of
        // one curvature already, and the corners between need their levels' own.
        let per_row = if fine { 1 } else { ((row_m / step_m + 1e-9).floor() as usize).max(1) };
        // (On such a route, the bounds per level and shape; a window's route keeps the
        // graph's shapes for all its windows.)
        let per_level: Option<(Vec<f32>, Arc<Shapes>)> = (!constant).then(|| {
            let grid = Grid { goal_m, step_m, levels, per_row, reach: (behind, ahead), scale };
            let shapes = shapes_of(g, per_metre);
            (level_bounds(g, curvature, grid, &shapes), shapes)
        });
        let fit_at = |k: usize| -> Floors {
            match &per_level {
                None => Floors { row: &whole, slot: None },
                Some((rows, shapes)) => {
                    let width = shapes.width();
                    Floors { row: &rows[(k / per_row) * width..(k / per_row + 1) * width], slot: Some(&shapes.slot) }
                }
            }
        };
        // A straight route's table is the graph's stored one as far as that goes
        // ([`straight_table`]): its λ, potentials and rows are what this build would compute.
        let straight = whole_kappa.0.abs() <= ONE_CURVATURE && whole_kappa.1.abs() <= ONE_CURVATURE;
        if let Some(t) = stored(g, sigma_rad, step_m).filter(|_| constant && straight) {
            let (lambda, x) = (t.meta.lambda, t.potential.clone());
            let table = if t.rows() > levels {
                Table::Stored(t.clone())
            } else {
                straight_rows(g, per_metre, (step_m, lambda, whole_kappa.0, true, levels), |kept| {
                    let prefix = kept.or(Some((&t.table[..], t.rows() - 1)));
                    fill(g, &fit_at, Levels { step_m, levels }, lambda, &x, prefix, false)
                        .expect("a non-strict build always finishes")
                })
            };
            return CostToGo { step_m, levels, n, table, lambda, potential: x, fitness: Fitness::One(whole), per_row };
        }
        // λ and the potentials given (a window's), or on a route whose curvature varies
        // those of the graph's stored rung covering it (the whole route's curvature and
        // beyond its ends, which every level's bounds see a part of), instead of policy
        // iteration. (A circle's own bounds are its exact fitness, which a range cannot
        // match.)
        let varies = inside_kappa.1 - inside_kappa.0 > ONE_CURVATURE;
        let given = match per_metre {
            Some(r) => Some((r.lambda, r.potential.clone())),
            None if varies => ladder_rung(g, sigma_rad, route_curvature(table)).map(|(lambda, x)| (lambda, x.to_vec())),
            None => None,
        };
        if let Some((lambda, x)) = given {
            let build = |prefix: Option<(&[f32], usize)>| {
                fill(g, &fit_at, Levels { step_m, levels }, lambda, &x, prefix, false)
                    .expect("a non-strict build always finishes")
            };
            // (A straight window's rows are those of every straight window of its route.)
            let table = if constant && straight {
                straight_rows(g, per_metre, (step_m, lambda, whole_kappa.0, false, levels), build)
            } else {
                Table::Built(build(None))
            };
            let fitness = match per_level {
                None => Fitness::One(whole),
                Some((rows, shapes)) => Fitness::Levels { rows, shapes },
            };
            return CostToGo { step_m, levels, n, table, lambda, potential: x, fitness, per_row };
        }
        // The rounding-free part: the least cost per metre λ and potentials x
        // (crate::ratio). First with the fitness bounds of the route's own stretch (on a
        // circle, its exact curvature), which leaves the reduced costs of the last levels
        // (whose frames may reach past the end, where the heading is held) possibly below
        // 0: the table is still exact then, unless a level's relaxation does not settle,
        // and then it is rebuilt with bounds that hold past the end too (reduced costs
        // ≥ 0 everywhere).
        let inside = bounds_for(inside_kappa);
        let build = |fit_for_ratio: &[f32], strict: bool| -> Option<(Vec<f32>, f64, Vec<f64>)> {
            let ratio = RatioBound::new(g, fit_for_ratio);
            let (lambda, x) = (ratio.per_metre(), ratio.potentials().to_vec());
            let h = fill(g, &fit_at, Levels { step_m, levels }, lambda, &x, None, strict)?;
            Some((h, lambda, x))
        };
        let (h, lambda, x) =
            build(&inside, true).or_else(|| build(&whole, false)).expect("a non-strict build always finishes");
        let fitness = match per_level {
            None => Fitness::One(whole),
            Some((rows, shapes)) => Fitness::Levels { rows, shapes },
        };
        CostToGo { step_m, levels, n, table: Table::Built(h), lambda, potential: x, fitness, per_row }
    }

    /// Whether rows of per-level fitness bounds are shared by several levels (`row_m`).
    pub fn shares_rows(&self) -> bool {
        self.per_row > 1 && matches!(self.fitness, Fitness::Levels { .. })
    }

    /// Lower bounds on every vertex's fitness cost when its first frame lies `remaining_m`
    /// metres before the goal (the bounds the table used for that start), by vertex.
    pub fn fitness_floors(&self, remaining_m: f64) -> Floors<'_> {
        match &self.fitness {
            Fitness::One(row) => Floors { row, slot: None },
            Fitness::Levels { rows, shapes } => {
                // Starts beyond the goal are never expanded; level 0's window is the nearest.
                let row = ((remaining_m.max(0.0) / self.step_m) as usize).min(self.levels) / self.per_row;
                let width = shapes.width();
                Floors { row: &rows[row * width..(row + 1) * width], slot: Some(&shapes.slot) }
            }
        }
    }

    /// Asks the processor to start loading the table cell that [`CostToGo::at`] reads for
    /// `v` and `remaining_m` (nothing else happens): a search that looks up many
    /// successors at random in the table (160 MB on the 100k-primitive graph) then waits
    /// for their loads together instead of one after another.
    #[inline]
    pub fn prefetch(&self, v: usize, remaining_m: f64) {
        #[cfg(target_arch = "x86_64")]
        if remaining_m > 0.0 {
            if let Some(cell) = self.table.cells().get(self.cell(v, remaining_m)) {
                use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
                // SAFETY: a prefetch only hints the cache; `cell` is a valid reference, and
                // SSE, which the instruction needs, is part of every x86-64 processor.
                unsafe { _mm_prefetch::<_MM_HINT_T0>((cell as *const f32).cast::<i8>()) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (v, remaining_m);
    }

    /// The lower bound on the cost of finishing a route whose goal lies `remaining_m`
    /// metres ahead, right after vertex `v` (0 once the goal is reached).
    pub fn at(&self, v: usize, remaining_m: f64) -> f64 {
        if remaining_m <= 0.0 {
            return 0.0;
        }
        (self.lambda * remaining_m + self.potential[v] + self.table.cells()[self.cell(v, remaining_m)] as f64).max(0.0)
    }

    /// The table cell of vertex `v` with `remaining_m` (> 0) metres to go.
    #[inline]
    fn cell(&self, v: usize, remaining_m: f64) -> usize {
        // Positive, so truncation is the floor.
        let k = ((remaining_m / self.step_m) as usize).min(self.levels);
        k * self.n + v
    }
}

/// Where the per-level fitness bounds are wanted: the goal, the table's step and highest
/// level, levels per row, the vertices' reach behind and ahead ([`reach_extent`]), and the
/// fitness scale (per radian).
#[derive(Clone, Copy)]
struct Grid {
    goal_m: f64,
    step_m: f64,
    levels: usize,
    per_row: usize,
    reach: (f64, f64),
    scale: f64,
}

/// The per-level fitness bounds of [`CostToGo::with_per_metre`] on a route whose
/// curvature varies: a row per `per_row` levels, of a slot per shape of `shapes` (near-alike
/// vertices merged into one, [`crate::shapes`]; vertex v's slot `shapes.slot[v]`).
fn level_bounds(g: &PlanGraph, curvature: &CurvatureIndex, grid: Grid, shapes: &Shapes) -> Vec<f32> {
    let Grid { goal_m, step_m, levels, per_row, reach: (behind, ahead), scale } = grid;
    let bounds_for = |kappa: (f64, f64)| vertex_bounds(g, kappa, scale);
    // Below, a "level" of the bounds is a row: `per_row` levels of the table.
    let (step_m, levels) = (step_m * per_row as f64, levels / per_row);
    let window = |k: usize| (goal_m - (k + 1) as f64 * step_m, goal_m - k as f64 * step_m);
    // Where the curvature is one value over everything a level's vertices can
    // reach, the bound is that curvature's, the same for every such level: those
    // rows are computed once per value (most of a polyline is straight).
    // (A circle's cells differ by rounding: its rows cover that spread.)
    let level_kappa: Vec<Option<f64>> = (0..=levels)
        .map(|k| {
            let (lo, hi) = window(k);
            curvature.one_curvature(lo + behind - TABLE_STEP_M, hi + ahead + TABLE_STEP_M)
        })
        .collect();
    let spread = 2.0 * ONE_CURVATURE;
    // The vertices as shapes, near-alike vertices sharing one (crate::shapes): a
    // row holds a bound per shape.
    let width = shapes.width();
    let mut rows: Vec<(f64, Vec<f32>)> = Vec::new();
    for kappa in level_kappa.iter().flatten() {
        if !rows.iter().any(|r| (r.0 - kappa).abs() <= ONE_CURVATURE) {
            rows.push((*kappa, shapes.compact(&bounds_for((kappa - spread, kappa + spread)))));
        }
    }
    let row_of = |kappa: f64| rows.iter().find(|r| (r.0 - kappa).abs() <= ONE_CURVATURE).map(|r| &r.1);
    // The shortest stretch a shape can reach from a level's window.
    let shortest_reach =
        shapes.reach.iter().map(|r| step_m + r.1 - r.0 + 2.0 * TABLE_STEP_M).fold(f64::INFINITY, f64::min);
    let longest_run = curvature.longest_run_m();
    // Every stretch start the levels' frames ask for.
    // (And the windows of the last group's levels past the table's, which the
    // stepped bounds compute and never read.)
    let first_m = goal_m - (levels + 1 + BOUND_LEVELS) as f64 * step_m + behind - 2.0 * TABLE_STEP_M;
    // Δ in cells, if whole: the levels' windows then step back by it and a group's
    // bounds take one tight loop (`least_forced_yaw_stepped`).
    let step_cells = Some((step_m / TABLE_STEP_M).round())
        .filter(|c| *c >= 1.0 && (c * TABLE_STEP_M - step_m).abs() <= 1e-9 * step_m)
        .map(|c| c as usize);
    let lens = shapes.lens(step_m);
    let runs = curvature.runs(lens.0..=lens.1, first_m, goal_m + ahead);
    let lens = HEADING_RUNS_FROM..=heading_lens(step_m);
    let headings = curvature.heading_runs(lens, first_m, goal_m + ahead + step_m);
    // A shape's bound at level k where the curvature is one value over all that
    // its members can reach there (not every vertex's reach): that curvature's, as
    // in `rows`.
    let one = |k: usize, c: usize| -> Option<f32> {
        let (lo, hi) = window(k);
        let (back, on) = shapes.reach[c];
        let kappa = curvature.one_curvature(lo + back - TABLE_STEP_M, hi + on + TABLE_STEP_M)?;
        Some((shape_forced_yaw(shapes, c, (kappa - spread, kappa + spread)) * scale + shapes.floor[c]) as f32)
    };
    let shared_row = |k: usize| level_kappa[k].and_then(row_of);
    let mut per_level = crate::fill::zeroed_cells((levels + 1) * width);
    // Into the table's own rows, each task a group of levels written in place: the
    // levels' rows of one curvature copied, the others' bounds shape by shape with
    // the tight loop over all of the group's levels at once (a shape's frames read
    // once a group; level by level over all vertices, the 100k-primitive graph's
    // frames were streamed from memory once per level, most of the bounds' time).
    per_level.par_chunks_mut(width * BOUND_LEVELS).enumerate().for_each(|(group, out)| {
        let first = group * BOUND_LEVELS;
        let count = out.len() / width;
        let mut own = Vec::with_capacity(count);
        for (i, row) in out.chunks_mut(width).enumerate() {
            match shared_row(first + i) {
                Some(shared) => row.copy_from_slice(shared),
                None => own.push(i),
            }
        }
        if own.is_empty() {
            return;
        }
        // No shape sees one curvature on these levels when every stretch it can
        // reach lies inside the route and is longer than the route's longest run of
        // one curvature (a sine's is a cell).
        let inside = window(first + count - 1).0 + behind - TABLE_STEP_M >= 0.0
            && window(first).1 + ahead + TABLE_STEP_M <= curvature.length_m();
        let none_one = inside && shortest_reach > longest_run + TABLE_STEP_M;
        let mine: [bool; BOUND_LEVELS] = std::array::from_fn(|i| !none_one && own.contains(&i));
        for c in 0..shapes.len() {
            let ones: [Option<f32>; BOUND_LEVELS] =
                std::array::from_fn(|i| if mine[i] { one(first + i, c) } else { None });
            // Elsewhere the tight loop's bound, for all the group's levels at once
            // (the windows past its last level are never read), or where that has
            // none the quick bound.
            let needed = own.iter().filter(|&&i| ones[i].is_none()).count();
            let tight: [Option<f64>; BOUND_LEVELS] = match step_cells {
                Some(step) if needed >= GROUP_LEVELS => least_forced_yaw_stepped(shapes, &runs, c, window(first), step),
                _ => std::array::from_fn(|i| {
                    (mine[i] && ones[i].is_none())
                        .then(|| least_forced_yaw_runs(shapes, &runs, c, window(first + i)))
                        .flatten()
                }),
            };
            // Near a corner the quick bound, for all the group's levels at once where
            // the levels step by whole cells.
            let near_corner = own.iter().filter(|&&i| ones[i].is_none() && tight[i].is_none()).count() >= GROUP_LEVELS;
            let quick: Option<[f64; BOUND_LEVELS]> = match step_cells {
                Some(step) if near_corner => {
                    least_forced_yaw_quick_stepped(shapes, &runs, &headings, c, window(first), step)
                }
                _ => None,
            };
            for &i in &own {
                out[i * width + c] = ones[i].unwrap_or_else(|| {
                    let yaw = tight[i].or(quick.map(|q| q[i])).unwrap_or_else(|| {
                        least_forced_yaw_quick(shapes, curvature, Some((&runs, &headings)), c, window(first + i))
                    });
                    (yaw * scale + shapes.floor[c]) as f32
                });
            }
        }
    });
    per_level
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::route::Route;

    /// A random graph: vertices of 4–15 frames walking forward with some turning, five
    /// random successors each.
    fn random_graph(seed: u64, n: usize) -> PlanGraph {
        random_graph_of(seed, n, 4)
    }

    /// [`random_graph`] with vertices of `least` to `least + 11` frames.
    fn random_graph_of(seed: u64, n: usize, least: usize) -> PlanGraph {
        let mut uniform = crate::testing::uniform(seed);
        let vertices: Vec<Vec<(f64, f64)>> = (0..n)
            .map(|i| {
                let rate = uniform(-0.8, 0.8);
                (0..least + i % 12).map(|_| (uniform(0.01, 0.06), uniform(-0.01, 0.01) + 0.03 * rate)).collect()
            })
            .collect();
        let mut edges = Vec::new();
        for v in 0..n {
            for _ in 0..5 {
                let w = (uniform(0.0, n as f64) as usize).min(n - 1);
                edges.push((v, w, uniform(0.0, 2.0)));
            }
            edges.push((v, (v + 1) % n, 0.0));
        }
        edges.sort_by_key(|e| (e.0, e.1));
        edges.dedup_by_key(|e| (e.0, e.1));
        crate::testing::plan_graph(&vertices, &edges)
    }

    fn line_costs(g: &PlanGraph, length_m: f64, sigma: f64) -> CostToGo {
        let route = Route::parse(&format!("line:length={length_m}")).unwrap();
        CostToGo::new(g, &HeadingTable::new(&route), length_m - 0.25, sigma)
    }

    fn same(a: &CostToGo, b: &CostToGo) -> bool {
        let bits = |t: &[f32]| t.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        a.lambda.to_bits() == b.lambda.to_bits()
            && a.potential == b.potential
            && bits(&a.table.cells()[..(a.levels + 1) * a.n]) == bits(&b.table.cells()[..(b.levels + 1) * b.n])
            && (a.step_m, a.levels) == (b.step_m, b.levels)
    }

    /// The straight windows of one route share their rows (`RoutePerMetre`), grown by a
    /// longer window: each window's table is bit for bit the one it would build alone,
    /// with the graph's stored rows and without, and a curved window shares nothing.
    #[test]
    fn straight_windows_share_rows_that_are_what_each_would_build() {
        use crate::window::ROW_M;
        let sigma = 0.35;
        for seed in [5u64, 91] {
            let plain = random_graph(0x51ed_2701_aa3c_9b11 ^ seed, 60);
            let mut stored = plain.clone();
            stored.straight = straight_table(&plain, sigma).map(Arc::new);
            for g in [&plain, &stored] {
                let long = Route::parse("line:length=80").unwrap();
                let shared = RoutePerMetre::new(g, &HeadingTable::new(&long), sigma);
                for length in [14.0, 25.0, 9.0, 25.0, 31.0] {
                    let route = Route::parse(&format!("line:length={length}")).unwrap();
                    let table = HeadingTable::new(&route);
                    let alone = RoutePerMetre::new(g, &HeadingTable::new(&long), sigma);
                    let a = CostToGo::with_per_metre(g, &table, length - 0.25, sigma, Some(&alone), ROW_M);
                    let b = CostToGo::with_per_metre(g, &table, length - 0.25, sigma, Some(&shared), ROW_M);
                    assert!(same(&a, &b), "seed {seed}, {length} m, stored rows {}", g.straight.is_some());
                    let rows = ((length - 0.25) / MIN_STEP_M).ceil() as usize + 1;
                    if g.straight.as_ref().is_none_or(|t| t.rows() < rows) {
                        let kept = shared.straight.lock().unwrap().as_ref().map_or(0, |k| k.rows);
                        assert!(kept >= rows, "seed {seed}, {length} m: {kept} rows kept, {rows} needed");
                    }
                }
                let circle = Route::parse("circle:radius=2").unwrap();
                let before = shared.straight.lock().unwrap().as_ref().map(|k| k.rows);
                let c = CostToGo::with_per_metre(g, &HeadingTable::new(&circle), 12.0, sigma, Some(&shared), ROW_M);
                assert!(matches!(c.table, Table::Built(_)), "a curved window builds its own");
                assert_eq!(before, shared.straight.lock().unwrap().as_ref().map(|k| k.rows));
            }
        }
    }

    /// Rows of bounds shared by several levels (`row_m`) are still lower bounds on every
    /// vertex's fitness wherever in their levels it starts (and differ from a row per level
    /// somewhere, so that the rows are in use; a bound need not be monotone in its window,
    /// since a wider one may take another of the bounds). The fine step and a line share
    /// none.
    #[test]
    fn a_row_of_bounds_holds_for_every_start_in_its_levels() {
        use crate::fitness::{fitness_cost, forced_yaw_at};
        let sigma = 0.35;
        let g = random_graph(0x9e37_79b9_7f4a_7c15, 60);
        // A sine and a curve drawn as points (fillets at every point, as the bench wander).
        let drawn = "polyline:0,0;0.1,0.5;0.3,1;0.6,1.4;1,1.7;1.5,1.9;2,2;2.5,1.9;2.9,1.6;3.2,1.2;3.4,0.7";
        for spec in ["sine:amplitude=0.5,wavelength=4,length=8", drawn] {
            let route = Route::parse(spec).unwrap();
            let table = HeadingTable::new(&route);
            let goal = route.length_m() - 0.25;
            let (each, rows) = (
                CostToGo::with_per_metre(&g, &table, goal, sigma, None, 0.0),
                CostToGo::with_per_metre(&g, &table, goal, sigma, None, 0.4),
            );
            assert!(rows.per_row >= 4 && rows.shares_rows() && !each.shares_rows(), "{spec}: {} a row", rows.per_row);
            let mut looser = 0;
            for i in 0..400 {
                let r = goal * i as f64 / 400.0;
                let (a, b) = (each.fitness_floors(r), rows.fitness_floors(r));
                for w in (0..g.len()).filter(|&w| g.moves_forward(w)) {
                    let (offsets, turns) = g.offsets(w);
                    let exact = fitness_cost(forced_yaw_at(&table, goal - r, offsets, turns), sigma);
                    assert!(b.at(w) as f64 <= exact + 1e-5, "{spec}: {w} at {r}: {} > {exact}", b.at(w));
                    looser += usize::from(b.at(w) < a.at(w));
                }
            }
            assert!(looser > 0, "{spec}: the rows are the levels' bounds");
        }
        // Not on the fine step (a zig-zag's), nor on a line.
        for spec in ["polyline:0,0;1,1.5;0,3;1,4.5", "line:length=6"] {
            let route = Route::parse(spec).unwrap();
            let h = CostToGo::with_per_metre(&g, &HeadingTable::new(&route), 5.0, sigma, None, 0.4);
            assert!(!h.shares_rows(), "{spec}");
        }
    }

    /// The table satisfies its recurrence at every level and vertex: a cell is the least
    /// over the vertex's edges of the reduced cost, the target's fitness bound and the
    /// smaller of the target's two cells after it (the goal's floor below level 0). The
    /// random graphs' vertices cover 1 to 5 levels and more, so the in-level relaxation
    /// (a vertex covering one level) is checked too.
    #[test]
    fn every_cell_of_the_table_is_the_least_over_its_vertexs_edges() {
        let route = Route::parse("sine:amplitude=0.5,wavelength=4,length=8").unwrap();
        for seed in [5u64, 99, 4242] {
            let g = random_graph_of(0x51_7cc1_b727_220a ^ seed, 80, 1);
            let h = CostToGo::new(&g, &HeadingTable::new(&route), 7.75, 0.35);
            let (n, cells) = (g.len(), h.table.cells());
            let covers: Vec<i64> = g.advance_m.iter().map(|a| (a / h.step_m).ceil() as i64).collect();
            assert!((1..=5).all(|c| covers.contains(&c)), "seed {seed}: vertices cover 1 to 5 levels");
            let cell = |k: i64, w: usize| if k < 0 { -h.potential[w] as f32 } else { cells[k as usize * n + w] };
            for k in 0..=h.levels {
                let fit = h.fitness_floors((k as f64 + 0.5) * h.step_m);
                for v in 0..n {
                    let want = g
                        .successors(v)
                        .filter(|&(w, _)| g.moves_forward(w))
                        .map(|(w, c)| {
                            let reduced = (c - h.lambda * g.advance_m[w] + h.potential[w] - h.potential[v]) as f32;
                            let j = k as i64 - covers[w];
                            reduced + fit.at(w) + cell(j, w).min(cell(j + 1, w))
                        })
                        .fold(f32::INFINITY, f32::min);
                    let got = cells[k * n + v];
                    assert!(
                        (got == want) || (got - want).abs() <= 1e-5 * want.abs().max(1.0),
                        "seed {seed}, level {k}, vertex {v}: {got} against {want}"
                    );
                }
            }
        }
    }

    /// The stored straight-route table is exactly what a line's build computes, for lines
    /// within its levels and beyond them; it is used (a changed table changes the result)
    /// only for this code, this σ and a graph without filters or control floors.
    #[test]
    fn a_stored_straight_table_is_what_a_line_would_build_and_is_used_only_where_it_holds() {
        let sigma = 0.35;
        for seed in [3u64, 77, 1234] {
            let g = random_graph(0x9e37_79b9_7f4a_7c15 ^ seed, 60);
            let mut with = g.clone();
            with.straight = straight_table(&g, sigma).map(std::sync::Arc::new);
            assert_eq!(with.straight.as_ref().unwrap().meta.levels as usize, STRAIGHT_LEVELS);
            for length in [0.3, 2.0, 7.5, 10.25, 10.3, 14.0, 31.0] {
                assert!(
                    same(&line_costs(&g, length, sigma), &line_costs(&with, length, sigma)),
                    "seed {seed}, {length} m"
                );
            }
            // A tampered table shows whether it is read.
            let mut tampered = (**with.straight.as_ref().unwrap()).clone();
            tampered.table.iter_mut().for_each(|x| *x += 1.0);
            let mut t = g.clone();
            t.straight = Some(std::sync::Arc::new(tampered.clone()));
            assert!(!same(&line_costs(&g, 5.0, sigma), &line_costs(&t, 5.0, sigma)), "the stored table is read");
            assert!(same(&line_costs(&g, 5.0, 0.5), &line_costs(&t, 5.0, 0.5)), "another σ");
            let circle = Route::parse("circle:radius=2").unwrap();
            let on_circle = |g: &PlanGraph| CostToGo::new(g, &HeadingTable::new(&circle), 12.0, sigma);
            assert!(same(&on_circle(&g), &on_circle(&t)), "a curved route");
            let mut filtered = t.clone();
            filtered.allowed[7] = false;
            let mut plain = g.clone();
            plain.allowed[7] = false;
            assert!(same(&line_costs(&plain, 5.0, sigma), &line_costs(&filtered, 5.0, sigma)), "a style filter");
            let mut floored = t.clone();
            floored.step_floor[3] = 0.5;
            let mut plain = g.clone();
            plain.step_floor[3] = 0.5;
            assert!(same(&line_costs(&plain, 5.0, sigma), &line_costs(&floored, 5.0, sigma)), "control floors");
            let mut other = tampered;
            other.meta.code.push_str(" other");
            t.straight = Some(std::sync::Arc::new(other));
            assert!(same(&line_costs(&g, 5.0, sigma), &line_costs(&t, 5.0, sigma)), "other code");
        }
    }

    /// The stored ratio ladder: every rung's λ and potentials keep the reduced costs ≥ 0
    /// under each level's bounds of a sine and a zig-zag inside its range; a route whose
    /// curvature varies reads the least rung covering it (a changed rung changes its
    /// table), while a circle, another σ, a style filter, control floors and other code
    /// do not.
    #[test]
    fn a_stored_ratio_ladder_is_feasible_and_read_only_where_it_holds() {
        let sigma = 0.35;
        let g = random_graph(0x2545_f491_4f6c_dd1d, 60);
        let mut with = g.clone();
        with.ladder = ratio_ladder(&g, sigma).map(std::sync::Arc::new);
        let ladder = with.ladder.clone().unwrap();
        assert_eq!(ladder.meta.kappas, LADDER_KAPPAS.to_vec());
        let costs = |g: &PlanGraph, spec: &str, sigma: f64| {
            let route = Route::parse(spec).unwrap();
            CostToGo::new(g, &HeadingTable::new(&route), route.length_m() - 0.25, sigma)
        };
        let (sine, zigzag) = ("sine:amplitude=0.5,wavelength=4,length=8", "polyline:0,0;1,1.5;0,3;1,4.5");
        for spec in [sine, zigzag] {
            let h = costs(&with, spec, sigma);
            let (lambda, x) = (h.lambda, &h.potential);
            assert!(ladder.meta.lambdas.contains(&lambda), "{spec}: λ {lambda} is a rung's");
            for k in 0..=h.levels {
                let fit = h.fitness_floors(k as f64 * h.step_m);
                for v in (0..g.len()).filter(|&v| g.moves_forward(v)) {
                    for (w, c) in g.successors(v).filter(|&(w, _)| g.moves_forward(w)) {
                        let reduced = c + fit.at(w) as f64 - lambda * g.advance_m[w] + x[w] - x[v];
                        assert!(reduced >= -1e-5, "{spec}: level {k}, {v} → {w}: {reduced}");
                    }
                }
            }
        }
        // A changed rung shows whether it is read.
        let mut tampered = (*ladder).clone();
        tampered.meta.lambdas.iter_mut().for_each(|l| *l *= 0.5);
        let mut t = g.clone();
        t.ladder = Some(std::sync::Arc::new(tampered.clone()));
        assert!(!same(&costs(&with, sine, sigma), &costs(&t, sine, sigma)), "the ladder is read");
        assert!(same(&costs(&g, "circle:radius=2", sigma), &costs(&t, "circle:radius=2", sigma)), "a circle");
        assert!(same(&costs(&g, sine, 0.5), &costs(&t, sine, 0.5)), "another σ");
        let (mut filtered, mut plain) = (t.clone(), g.clone());
        filtered.allowed[7] = false;
        plain.allowed[7] = false;
        assert!(same(&costs(&plain, sine, sigma), &costs(&filtered, sine, sigma)), "a style filter");
        let (mut floored, mut plain) = (t.clone(), g.clone());
        floored.step_floor[3] = 0.5;
        plain.step_floor[3] = 0.5;
        assert!(same(&costs(&plain, sine, sigma), &costs(&floored, sine, sigma)), "control floors");
        tampered.meta.code.push_str(" other");
        t.ladder = Some(std::sync::Arc::new(tampered));
        assert!(same(&costs(&g, sine, sigma), &costs(&t, sine, sigma)), "other code");
    }
}
