//! plan: finding the primitive sequence along a route (paper §4.1).
//!
//! Reads a motion graph and a route, searches for the sequence of primitives with the
//! smallest total cost `Σ −lg P(MP_j | MP_i) − lg P(MP_j | R, s)` whose motion ends at the
//! route's end ([`search`]), and returns it as a [`PlanFile`] recording the route
//! positions, the cost and its two parts, the search statistics and the graph's
//! fingerprint. Three searches share the cost model: the default bounded A*
//! (`Search::Bounded`, a plan costing at most (1 + ε) × the optimum), the exact A* over
//! (primitive, route position) (`Search::Optimal`) and the paper's adapted Dijkstra
//! (`Search::Paper`).
//!
//! ```no_run
//! use mps_plan::{plan, Config};
//! use mps_model::formats::graph::{GraphFile, StraightRows};
//! let (header, graph) = GraphFile::load("walks.mpsgraph".as_ref()).unwrap();
//! let route = mps_model::route::Route::parse("circle:radius=3").unwrap();
//! let planned = plan(&graph, &header.fingerprint, &route, &Config::default()).unwrap();
//! println!("{} primitives, cost {:.2}", planned.plan.steps.len(), planned.plan.cost);
//! ```
#![deny(missing_docs)]

pub mod batch;
mod bounds;
pub mod control;
mod fill;
pub mod fitness;
pub mod heuristic;
mod paper;
pub mod ratio;
pub mod search;
mod shapes;
mod simd;
mod stored;
pub mod view;
pub mod window;

#[cfg(test)]
mod testing;

use mps_model::fingerprint::{Fingerprint, FingerprintBuilder};
use mps_model::formats::graph::{GraphFile, StraightRows};
use mps_model::formats::plan::{self, PlanFile, PlanStep};
use mps_model::progress::{Progress, Silent};
use mps_model::route::Route;
use rayon::prelude::*;
pub use search::NoPlan;

/// Which search to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Search {
    /// Weighted A* (heuristic × (1 + ε)) over the states of `Optimal`: a plan costing at
    /// most (1 + ε) × `Optimal`'s, and never more than the paper search's.
    Bounded,
    /// Optimal A* over (primitive, discretised route position).
    Optimal,
    /// The paper's adapted Dijkstra over the levelled graph.
    Paper,
}

impl Search {
    /// `bounded`, `optimal` or `paper`.
    pub fn name(self) -> &'static str {
        match self {
            Search::Bounded => "bounded",
            Search::Optimal => "optimal",
            Search::Paper => "paper",
        }
    }

    /// The search of a name: `bounded`, `optimal` (or its old name `astar`) or `paper`.
    pub fn parse(name: &str) -> Option<Search> {
        match name {
            "bounded" => Some(Search::Bounded),
            "optimal" | "astar" => Some(Search::Optimal),
            "paper" => Some(Search::Paper),
            _ => None,
        }
    }
}

/// The first primitive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// A* starts from every primitive at once; the paper's search (which needs one start
    /// vertex) from the one that fits the route's beginning best.
    Auto,
    /// This graph vertex.
    Vertex(u32),
}

/// Every knob of the planner; all enter the plan's fingerprint.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// The search.
    pub search: Search,
    /// The first primitive.
    pub start: Start,
    /// How close to the route's end the motion must end, metres.
    pub end_tolerance_m: f64,
    /// Fitness scale σ, radians of forced yaw per factor e (see [`fitness`]).
    pub fitness_scale_rad: f64,
    /// The bounded search's ε: its plan costs at most (1 + ε) × the optimal search's.
    pub epsilon: f64,
    /// A*'s route-position resolution, metres.
    pub position_step_m: f64,
    /// Most states a search may expand before giving up.
    pub max_expansions: u64,
    /// Only clips with this label (`--style`); a route segment's own style overrides it.
    pub style: Option<String>,
    /// The motion's mean forward speed, m/s (`--speed`); a segment's own overrides it.
    pub speed_m_per_s: Option<f64>,
    /// The weights of the style and speed terms ([`control`]).
    pub control: control::Weights,
    /// Costs per metre of route, or the paper's per primitive ([`view::CostBasis`]).
    pub cost_basis: view::CostBasis,
    /// The bounded search's window on long routes, metres ([`window`]; 0: one search
    /// over the whole route).
    pub horizon_m: f64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            search: Search::Bounded,
            start: Start::Auto,
            end_tolerance_m: 0.25,
            fitness_scale_rad: 0.05,
            epsilon: 0.5,
            position_step_m: 0.05,
            max_expansions: 5_000_000,
            style: None,
            speed_m_per_s: None,
            control: control::Weights { off_style_per_m: 10.0, style_window_m: 1.0, speed_per_m: 15.0 },
            cost_basis: view::CostBasis::PerMetre,
            horizon_m: 40.0,
        }
    }
}

impl Config {
    /// The paper preset (`--paper`): the paper's adapted Dijkstra (`Search::Paper`) and
    /// its cost summed per primitive; the fitness scale and the end tolerance (which the
    /// paper leaves open) and any style or speed asked for stay as given.
    pub fn paper_preset(self) -> Config {
        Config { search: Search::Paper, cost_basis: view::CostBasis::PerPrimitive, ..self }
    }
}

/// Why planning failed.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// Bad parameters or inputs (exit 2).
    #[error("{0}")]
    Config(String),
    /// The search found no plan (exit 1).
    #[error("{0}")]
    NoPlan(NoPlan),
    /// A style or speed asked for that the graph cannot give: an unknown style is bad
    /// input (exit 2), a speed outside the clips' range no result (exit 1).
    #[error("{0}")]
    Control(control::ControlError),
}

/// A plan and what it took to find it.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The plan artifact's payload.
    pub plan: PlanFile,
    /// The plan artifact's fingerprint.
    pub fingerprint: Fingerprint,
}

/// Longest route planned, metres: about four and a half hours of walking. A plan's
/// memory grows with its length (about 21 MB per km, its frames and the windows' search
/// state), so a route of the 1,000 km that a route may span needed 21 GB.
pub const MAX_ROUTE_M: f64 = 20_000.0;

/// Shortest window `--horizon` accepts, metres: a window's plan commits 90 % of it
/// (`window::COMMIT_SHARE`), and a shorter one would commit less than a few primitives.
pub const MIN_WINDOW_M: f64 = 5.0;

fn validate(graph: &GraphFile, cfg: &Config) -> Result<(), PlanError> {
    let bad = |m: String| Err(PlanError::Config(m));
    if !(cfg.end_tolerance_m.is_finite() && cfg.end_tolerance_m > 0.0) {
        return bad(format!("--end-tolerance must be a positive number of metres, got {}", cfg.end_tolerance_m));
    }
    if !(cfg.fitness_scale_rad.is_finite() && cfg.fitness_scale_rad > 0.0) {
        return bad(format!("--fitness-scale must be a positive number of radians, got {}", cfg.fitness_scale_rad));
    }
    if !(cfg.position_step_m.is_finite() && cfg.position_step_m > 0.0) {
        return bad(format!("--position-step must be a positive number of metres, got {}", cfg.position_step_m));
    }
    if !(cfg.epsilon.is_finite() && cfg.epsilon >= 0.0) {
        return bad(format!("--epsilon must be a number ≥ 0, got {}", cfg.epsilon));
    }
    if cfg.max_expansions == 0 {
        return bad("--max-expansions must be at least 1".into());
    }
    if !(cfg.horizon_m.is_finite() && (cfg.horizon_m == 0.0 || cfg.horizon_m >= MIN_WINDOW_M)) {
        return bad(format!("--horizon must be 0 (off) or at least {MIN_WINDOW_M} metres, got {}", cfg.horizon_m));
    }
    if let Some(v) = cfg.speed_m_per_s {
        if !(v.is_finite() && v > 0.0) {
            return bad(format!("--speed must be a positive number of metres per second, got {v}"));
        }
    }
    if cfg.style.as_deref().is_some_and(|s| s.trim().is_empty()) {
        return bad("--style must be a clip label, got an empty one".into());
    }
    let w = &cfg.control;
    for (name, v) in
        [("--off-style-cost", w.off_style_per_m), ("--style-window", w.style_window_m), ("--speed-cost", w.speed_per_m)]
    {
        if !(v.is_finite() && v >= 0.0) {
            return bad(format!("{name} must be a non-negative number, got {v}"));
        }
    }
    if let Start::Vertex(v) = cfg.start {
        if v as usize >= graph.vertices.len() {
            return bad(format!(
                "--start {v}: the graph has {} vertices (0 to {})",
                graph.vertices.len(),
                graph.vertices.len().saturating_sub(1)
            ));
        }
    }
    Ok(())
}

/// The plan's fingerprint: the graph's fingerprint, the route's canonical text and
/// segments, and every parameter (style and speed included).
pub fn fingerprint(graph_fingerprint: &Fingerprint, route: &Route, cfg: &Config) -> Fingerprint {
    let mut fp = FingerprintBuilder::new();
    fp.str("artifact", "mps plan").u64("version", plan::VERSION as u64);
    fp.str("code", &mps_model::build::code_id());
    fp.fingerprint("graph", graph_fingerprint).str("route", route.spec()).str("config", &format!("{cfg:?}"));
    if !route.segments().is_empty() {
        fp.str("segments", &format!("{:?}", route.segments()));
    }
    fp.finish()
}

/// The straight-route heuristic of `graph` for the default planner knobs (costs per
/// metre, the default fitness scale), which `mps graph` stores with the graph so that a
/// plan of a straight route reads it instead of computing it
/// ([`heuristic::straight_table`]); `None` when no vertex moves forward.
pub fn straight_table(graph: &GraphFile) -> Option<std::sync::Arc<mps_model::formats::graph::StraightTable>> {
    let pg = view::PlanGraph::with_basis(graph, view::CostBasis::PerMetre);
    heuristic::straight_table(&pg, Config::default().fitness_scale_rad).map(std::sync::Arc::new)
}

/// The cost-per-metre bounds of `graph` for a ladder of curvature ranges, for the default
/// planner knobs, which `mps graph` stores with the graph so that a plan of a route whose
/// curvature varies reads them instead of running policy iteration
/// ([`heuristic::ratio_ladder`]); `None` when no vertex moves forward.
pub fn ratio_ladder(graph: &GraphFile) -> Option<std::sync::Arc<mps_model::formats::graph::RatioLadder>> {
    let pg = view::PlanGraph::with_basis(graph, view::CostBasis::PerMetre);
    heuristic::ratio_ladder(&pg, Config::default().fitness_scale_rad).map(std::sync::Arc::new)
}

/// What of the graph's stored straight-route table a plan of `route` with `cfg` reads:
/// the rows up to the route's length if the route is straight and the search uses the
/// heuristic without control terms, else none.
pub fn straight_rows(route: &Route, cfg: &Config) -> StraightRows {
    let plain = cfg.search != Search::Paper
        && cfg.style.is_none()
        && cfg.speed_m_per_s.is_none()
        && route.segments().is_empty();
    // A route too long to plan is refused by the plan itself, without a table first.
    if !plain || route.length_m() > MAX_ROUTE_M {
        return StraightRows::None;
    }
    let table = fitness::HeadingTable::new(route);
    match heuristic::straight_levels(&table, route.length_m(), route.length_m() - cfg.end_tolerance_m) {
        Some(levels) => StraightRows::UpTo(levels),
        None => StraightRows::None,
    }
}

/// Plans `route` on `graph` (whose artifact fingerprint is `graph_fingerprint`).
pub fn plan(
    graph: &GraphFile,
    graph_fingerprint: &Fingerprint,
    route: &Route,
    cfg: &Config,
) -> Result<Planned, PlanError> {
    plan_with(graph, graph_fingerprint, route, cfg, &Silent)
}

/// [`plan`], telling `progress` the states the search expands (phase `search`, no total).
pub fn plan_with(
    graph: &GraphFile,
    graph_fingerprint: &Fingerprint,
    route: &Route,
    cfg: &Config,
    progress: &dyn Progress,
) -> Result<Planned, PlanError> {
    validate(graph, cfg)?;
    let pg = view::PlanGraph::with_basis(graph, cfg.cost_basis);
    plan_on_with(graph, &pg, graph_fingerprint, route, cfg, progress)
}

/// Plans on an already derived [`view::PlanGraph`] of `graph` (for many routes on one
/// graph); `graph` supplies what the plan records of each step's vertex (clip, frames)
/// and the clip names.
pub fn plan_on(
    graph: &GraphFile,
    pg: &view::PlanGraph,
    graph_fingerprint: &Fingerprint,
    route: &Route,
    cfg: &Config,
) -> Result<Planned, PlanError> {
    plan_on_with(graph, pg, graph_fingerprint, route, cfg, &Silent)
}

/// [`plan_on`], telling `progress` the states the search expands.
pub fn plan_on_with(
    graph: &GraphFile,
    pg: &view::PlanGraph,
    graph_fingerprint: &Fingerprint,
    route: &Route,
    cfg: &Config,
    progress: &dyn Progress,
) -> Result<Planned, PlanError> {
    debug_assert_eq!(pg.len(), graph.vertices.len(), "the PlanGraph is not derived from this graph");
    if route.length_m() > MAX_ROUTE_M {
        return Err(PlanError::Config(format!(
            "the route is {:.0} m long; routes of at most {MAX_ROUTE_M:.0} m are planned (split a longer one)",
            route.length_m()
        )));
    }
    let w = cfg.control;
    let control = control::Control::new(graph, pg, route, cfg.style.as_deref(), cfg.speed_m_per_s, w)
        .map_err(PlanError::Control)?;
    // The graph this plan searches: without the vertices a style filters out, and with the
    // speed terms' floors for the heuristic (a copy only when either applies).
    let mut own = control.as_ref().and_then(control::Control::allowed).map(|a| pg.restrict(&a));
    if let Some(c) = control.as_ref().filter(|c| c.has_speed()) {
        let g = own.get_or_insert_with(|| pg.clone());
        g.step_floor = (0..g.len()).map(|v| c.floor(v, g.advance_m[v])).collect();
    }
    let pg = own.as_ref().unwrap_or(pg);
    // One style over the whole route is the filter alone: no cost term to add.
    let terms = control.as_ref().filter(|c| !c.is_filter_only());
    let table = fitness::HeadingTable::new(route);
    let problem =
        search::Problem { progress, ..search::Problem::new(pg, &table, route.length_m(), cfg) }.with_control(terms);
    // The paper search needs one start: the given vertex, or the best fit to the route's
    // beginning.
    let paper_start = match cfg.start {
        Start::Vertex(v) => Some(v as usize),
        // (On all cores: a large graph has 100k candidates; the order of the least is total.)
        Start::Auto => (0..pg.len())
            .into_par_iter()
            .filter(|&v| pg.moves_forward(v))
            .map(|v| (fitness::fitness_cost(fitness::forced_yaw(&table, 0.0, pg.steps(v)), cfg.fitness_scale_rad), v))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
            .map(|(_, v)| v),
    };
    let paper = || paper_start.map_or(Err(NoPlan::NoUsableVertex), |v| search::paper(&problem, v));
    progress.start("search", 0);
    let mut windows = None;
    let found = match cfg.search {
        Search::Paper => paper(),
        Search::Bounded | Search::Optimal => {
            let starts: Vec<usize> = match cfg.start {
                Start::Auto => (0..pg.len()).collect(),
                Start::Vertex(v) => vec![v as usize],
            };
            let space = search::state_space(&problem, cfg.position_step_m);
            if cfg.search == Search::Bounded
                && terms.is_none()
                && window::is_windowed(route.length_m(), cfg.horizon_m, space)
            {
                window::plan(&problem, route, cfg.horizon_m, &starts, cfg.position_step_m).map(|w| {
                    windows = Some(w.windows);
                    w.found
                })
            } else {
                search::astar_checked(&problem, &starts, cfg.position_step_m, paper_start)
            }
        }
    };
    progress.finish();
    let found = found.map_err(PlanError::NoPlan)?;
    let steps: Vec<PlanStep> = found
        .steps
        .iter()
        .map(|s| {
            let v = graph.vertices[s.vertex];
            PlanStep {
                vertex: s.vertex as u32,
                clip: v.clip,
                start: v.start,
                end: v.end,
                s_m: s.s_m,
                cost_transition: s.cost_transition,
                cost_fitness: s.cost_fitness,
            }
        })
        .collect();
    let cost_transition: f64 = steps.iter().map(|s| s.cost_transition).sum();
    let cost_fitness: f64 = steps.iter().map(|s| s.cost_fitness).sum();
    let frames = 1 + found.steps.iter().map(|s| pg.added_frames[s.vertex]).sum::<u32>();
    let mut params = params(cfg);
    params.push(("fps".into(), graph.body.fps.to_string()));
    if let Some(n) = windows {
        // A windowed plan has no bound on the whole route's cost (crate::window).
        if let Some(b) = params.iter_mut().find(|(k, _)| k == "bound") {
            b.1 = "none".into();
        }
        params.push(("horizon_m".into(), cfg.horizon_m.to_string()));
        params.push(("windows".into(), n.to_string()));
    }
    if let Some(c) = &control {
        params.push(("control".into(), c.describe()));
    }
    let plan = PlanFile {
        graph_fingerprint: graph_fingerprint.0,
        route: route.spec().to_string(),
        route_length_m: route.length_m(),
        search: cfg.search.name().to_string(),
        params,
        clips: graph.clips.iter().map(|c| c.name.clone()).collect(),
        steps,
        frames,
        end_s_m: found.end_s_m,
        cost: cost_transition + cost_fitness,
        cost_transition,
        cost_fitness,
        expanded: found.expanded,
    };
    Ok(Planned { plan, fingerprint: fingerprint(graph_fingerprint, route, cfg) })
}

/// The factor w of the plan's cost bound, cost ≤ w × the optimal search's: 1 + ε for the
/// bounded search, 1 for the optimal one, none for the paper's (recorded in the plan's
/// parameters as `bound`).
pub fn bound(cfg: &Config) -> Option<f64> {
    match cfg.search {
        Search::Bounded => Some(1.0 + cfg.epsilon),
        Search::Optimal => Some(1.0),
        Search::Paper => None,
    }
}

fn params(cfg: &Config) -> Vec<(String, String)> {
    let kv = |k: &str, v: String| (k.to_string(), v);
    vec![
        kv("search", cfg.search.name().into()),
        kv(
            "start",
            match cfg.start {
                Start::Auto => "auto".into(),
                Start::Vertex(v) => format!("vertex {v}"),
            },
        ),
        kv("end_tolerance_m", cfg.end_tolerance_m.to_string()),
        kv("fitness_scale_rad", cfg.fitness_scale_rad.to_string()),
        kv("epsilon", cfg.epsilon.to_string()),
        kv("bound", bound(cfg).map_or("none".into(), |w| w.to_string())),
        kv("position_step_m", cfg.position_step_m.to_string()),
        kv("max_expansions", cfg.max_expansions.to_string()),
        kv("style", cfg.style.clone().unwrap_or_else(|| "-".into())),
        kv("speed_m_per_s", cfg.speed_m_per_s.map_or("-".into(), |v| v.to_string())),
        kv(
            "cost_basis",
            match cfg.cost_basis {
                view::CostBasis::PerMetre => "per metre of route",
                view::CostBasis::PerPrimitive => "per primitive (the paper's)",
            }
            .into(),
        ),
    ]
}
