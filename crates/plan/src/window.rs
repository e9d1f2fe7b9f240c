//! Receding-horizon planning for long routes (issue #17): the bounded search over
//! overlapping windows of the route, each committing the start of its plan.
//!
//! On one search over a whole long route the heuristic's gap to the true cost grows with
//! the length (each stretch adds its own), and weighted A* expands everything within
//! ε·h of the best: on the 12k-primitive tiled graph a 25 m stretch of the 200 m wander
//! takes 371 states, 50 m 50k, the whole route over 4.6M (docs/BENCHMARKS.md). A window
//! keeps the gap that of a short route. Window i covers `[s_i, s_i + W]` (W =
//! [`crate::Config::horizon_m`]); its plan starts where the committed motion ends, from
//! the last committed primitive (whose transition it pays, [`Problem::entry`]); the steps
//! that start within the first [`COMMIT_SHARE`] of the window are committed, and the next
//! window starts after them. The last window reaches the route's end within the
//! tolerance, like a whole-route search. So the time grows linearly with the length, and
//! the seams are ordinary transitions chosen by a search that saw the next W − C metres.
//!
//! What is given up: the plan's cost bound. Each window's plan costs at most (1 + ε) ×
//! the best over that window from where the previous one left off, but a commitment may
//! be one the whole route's optimum would not make, so the plan records no bound
//! (`bound = none`, with `horizon_m` and `windows`). The paper search's check is not run
//! per window (it searches a whole route from one start). Windowed plans are only made
//! by the bounded search, without style or speed terms, on routes longer than
//! [`WINDOWED_FROM`] windows whose whole search is too large to sweep ([`is_windowed`]);
//! `--horizon 0` turns them off.

use crate::fitness::{fitness_cost, forced_yaw_at, HeadingTable};
use crate::heuristic::{CostToGo, RoutePerMetre};
use crate::search::{optimal, Found, NoPlan, Problem, Step};
use mps_model::route::Route;

/// Share of a window whose steps (by where they start) are committed; the rest is seen,
/// not kept.
pub const COMMIT_SHARE: f64 = 0.75;
/// The last window is the rest of the route once that is at most this many windows (so
/// it is between about 3/4 and 3/2 of a window long).
pub const LAST_WINDOWS: f64 = 1.5;
/// Routes longer than this many windows are planned in windows.
pub const WINDOWED_FROM: f64 = 2.0;

/// True if a route of `length_m` whose whole search has `states` (vertex, position bin)
/// states is planned in windows of `window_m` (0: never): when it is longer than
/// [`WINDOWED_FROM`] windows and its state space is too large for the exhaustive sweep
/// ([`crate::search::SWEEP_STATES`]). Where the sweep can take the whole route, its plan
/// is close to the optimum and windows only cost: on the paper's 48-vertex graph the
/// 200 m wander costs 305.6 whole and 323.7 in 40 m windows, a 1 km line 497.6 and 619.4
/// (each window's weighted A* stops at its first goal).
pub fn is_windowed(length_m: f64, window_m: f64, states: usize) -> bool {
    window_m > 0.0 && length_m > WINDOWED_FROM * window_m && states > crate::search::SWEEP_STATES
}

/// A plan made in windows, and how many.
#[derive(Debug, Clone)]
pub struct Windowed {
    /// The plan, positions and costs on the whole route.
    pub found: Found,
    /// Windows searched.
    pub windows: usize,
}

/// Plans `route` in windows of `window_m`; `base` is the whole route's problem (its
/// graph, the route's heading table, tolerance, fitness scale, weight, budget and
/// progress), `starts` the first window's start vertices. Positions and fitness costs of
/// the result are those on the whole route.
pub fn plan(
    base: &Problem,
    route: &Route,
    window_m: f64,
    starts: &[usize],
    position_step_m: f64,
) -> Result<Windowed, NoPlan> {
    let g = base.graph;
    let length_m = route.length_m();
    let commit_m = window_m * COMMIT_SHARE;
    let (mut from_m, mut entry) = (0.0f64, None::<usize>);
    let mut steps: Vec<Step> = Vec::new();
    let (mut expanded, mut windows) = (0u64, 0usize);
    let per_metre = RoutePerMetre::new(g, base.table, base.fitness_scale_rad);
    let end_s_m = loop {
        // The last window takes the rest when that is at most LAST_WINDOWS windows, so
        // that it is never a short stretch the entry's successors cannot end in.
        let last = length_m - from_m <= LAST_WINDOWS * window_m;
        let to_m = if last { length_m } else { from_m + window_m };
        let table = HeadingTable::part(route, from_m, to_m);
        let budget = base.max_expansions.saturating_sub(expanded).max(1);
        let p = Problem { table: &table, length_m: to_m - from_m, max_expansions: budget, entry, ..*base };
        let here: Vec<usize> = match entry {
            None => starts.to_vec(),
            Some(u) => g.successors(u).map(|(w, _)| w).filter(|&w| g.moves_forward(w)).collect(),
        };
        let cost_to_go =
            CostToGo::with_per_metre(g, &table, p.length_m - p.tolerance_m, p.fitness_scale_rad, Some(&per_metre));
        let found = optimal(&p, &cost_to_go, &here, position_step_m).map_err(|e| e.after(expanded))?;
        expanded += found.expanded;
        windows += 1;
        // The steps to keep: all in the last window; else those starting within the
        // committed share (at least one, so that every window moves on).
        let keep =
            if last { found.steps.len() } else { found.steps.iter().take_while(|s| s.s_m < commit_m).count().max(1) };
        for s in &found.steps[..keep] {
            steps.push(Step { s_m: from_m + s.s_m, ..*s });
        }
        if last {
            break from_m + found.end_s_m;
        }
        let end = found.steps[keep - 1];
        from_m += end.s_m + g.advance_m[end.vertex];
        entry = Some(end.vertex);
        if from_m >= length_m - base.tolerance_m {
            break from_m;
        }
    };
    // Each step's fitness where it lies on the whole route (`base`'s table; a window's is
    // sampled from its own start, and holds its last heading beyond its end).
    for s in &mut steps {
        let (offsets, turns) = g.offsets(s.vertex);
        s.cost_fitness = fitness_cost(forced_yaw_at(base.table, s.s_m, offsets, turns), base.fitness_scale_rad);
    }
    Ok(Windowed { found: Found { steps, end_s_m, expanded }, windows })
}
