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
//!
//! **Each window's search is bounded too** ([`Caps`]). A window's table is most of its
//! time and its search a few hundred states on smooth routes, so it is first built with
//! rows of fitness bounds shared by four levels ([`ROW_M`]: a quarter of the bounds' work,
//! a looser heuristic; not on the fine step, whose corners need their own levels): 100k
//! tiled graph, 200 m wander, 10.6 → 5.7 s, 1,458 → 2,254 states. Where that search
//! passes `row_states` the window is searched again with a row per level, and so is the
//! rest of the plan (a 200 m sine's first window passes 20k states with rows; with a row
//! per level its windows take 3–27k). Where a search with a row per level passes
//! `window_states`, the window is searched again at half the length, down to
//! [`MIN_WINDOW_M`], and the rest of the plan keeps that length: on a zig-zag the gap
//! grows with every corner, and a 40 m window took 0.8M states (12k graph) where 10 m take
//! 0.1–15k. The 198 m zig-zag went from 15.9 s to 4.4 s on the 12k graph, and from no plan
//! (5M states, 50 s) to one in 30 s on the 100k graph (docs/DECISIONS.md, "Bounded
//! windows").

use crate::fitness::{fitness_cost, forced_yaw_at, HeadingTable};
use crate::heuristic::{CostToGo, RoutePerMetre};
use crate::search::{optimal, Found, NoPlan, Problem, Step};
use crate::MIN_WINDOW_M;
use mps_model::route::Route;

/// Share of a window whose steps (by where they start) are committed; the rest is seen,
/// not kept. A window's table costs its length's levels, so a plan's levels per committed
/// metre are 1/share: 0.9 takes 1.11 where ¾ took 1.33, for plans within −1.7 … +0.4 %
/// of ¾'s cost on five 200–250 m routes (12k and 100k tiled graphs; docs/DECISIONS.md,
/// "Bounded windows").
pub const COMMIT_SHARE: f64 = 0.9;
/// The last window is the rest of the route once that is at most this many windows (so
/// it is between about half and 3/2 of a window long).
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

/// Width of a row of a window's fitness bounds, metres ([`CostToGo::with_per_metre`]).
pub const ROW_M: f64 = 0.4;

/// How many states a window's searches may expand before the planner changes course.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Caps {
    /// With rows of bounds [`ROW_M`] wide; past them the window is searched again with a
    /// row per level, and so are the plan's later windows.
    pub row_states: u64,
    /// With a row per level; past them the window is searched again at half the length
    /// (down to [`MIN_WINDOW_M`]), and so are the plan's later windows.
    pub window_states: u64,
}

impl Default for Caps {
    fn default() -> Caps {
        Caps { row_states: 20_000, window_states: 100_000 }
    }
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
    plan_capped(base, route, window_m, starts, position_step_m, Caps::default())
}

/// [`plan`], with these [`Caps`].
pub fn plan_capped(
    base: &Problem,
    route: &Route,
    window_m: f64,
    starts: &[usize],
    position_step_m: f64,
    caps: Caps,
) -> Result<Windowed, NoPlan> {
    let g = base.graph;
    let length_m = route.length_m();
    let (mut from_m, mut entry) = (0.0f64, None::<usize>);
    let mut steps: Vec<Step> = Vec::new();
    let (mut expanded, mut windows) = (0u64, 0usize);
    let per_metre = RoutePerMetre::new(g, base.table, base.fitness_scale_rad);
    // The window's length now (halved where a search passed `caps.window_states`, and kept
    // so for the windows after), and whether rows of bounds still do.
    let (mut now_m, mut rows) = (window_m, true);
    let end_s_m = loop {
        // The last window takes the rest when that is at most LAST_WINDOWS windows, so
        // that it is never a short stretch the entry's successors cannot end in.
        let last = length_m - from_m <= LAST_WINDOWS * now_m;
        let to_m = if last { length_m } else { from_m + now_m };
        let table = HeadingTable::part(route, from_m, to_m);
        let budget = base.max_expansions.saturating_sub(expanded).max(1);
        let p = Problem { table: &table, length_m: to_m - from_m, max_expansions: budget, entry, ..*base };
        let here: Vec<usize> = match entry {
            None => starts.to_vec(),
            Some(u) => g.successors(u).map(|(w, _)| w).filter(|&w| g.moves_forward(w)).collect(),
        };
        let halve = now_m / 2.0 >= MIN_WINDOW_M;
        let found = match search(&p, &per_metre, &here, position_step_m, caps, &mut rows, halve) {
            Searched::Found(found) => found,
            Searched::Over(spent) => {
                expanded += spent;
                now_m /= 2.0;
                continue;
            }
            Searched::Failed(e) => return Err(e.after(expanded)),
        };
        expanded += found.expanded;
        windows += 1;
        let commit_m = now_m * COMMIT_SHARE;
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

/// What one window's [`search`] came to.
enum Searched {
    /// A plan (its states those of every attempt).
    Found(Found),
    /// The search passed [`Caps::window_states`], after this many states in all: the
    /// window is to be searched again at half the length.
    Over(u64),
    /// No plan.
    Failed(NoPlan),
}

/// One window's search `p` from `here`: first, while `rows` (they have done so far), with
/// rows of bounds [`ROW_M`] wide and at most `caps.row_states` states; then with a row per
/// level, at most `caps.window_states` states if the window may be `halve`d.
fn search(
    p: &Problem,
    per_metre: &RoutePerMetre,
    here: &[usize],
    position_step_m: f64,
    caps: Caps,
    rows: &mut bool,
    halve: bool,
) -> Searched {
    let cost_to_go = |row_m: f64| {
        CostToGo::with_per_metre(
            p.graph,
            p.table,
            p.length_m - p.tolerance_m,
            p.fitness_scale_rad,
            Some(per_metre),
            row_m,
        )
    };
    let within = |cap: u64| Problem { max_expansions: cap, ..*p };
    let mut spent = 0;
    // The table with a row per level: this one where rows are not shared (a constant
    // curvature, the fine step).
    let mut each = None;
    if *rows {
        let shared = cost_to_go(ROW_M);
        if shared.shares_rows() {
            match optimal(&within(p.max_expansions.min(caps.row_states)), &shared, here, position_step_m) {
                Ok(found) => return Searched::Found(found),
                Err(NoPlan::Budget(n)) if n < p.max_expansions => {
                    spent = n;
                    *rows = false;
                }
                Err(e) => return Searched::Failed(e),
            }
        } else {
            each = Some(shared);
        }
    }
    let each = each.unwrap_or_else(|| cost_to_go(0.0));
    let rest = p.max_expansions - spent;
    let cap = if halve { rest.min(caps.window_states) } else { rest };
    match optimal(&within(cap), &each, here, position_step_m) {
        Ok(found) => Searched::Found(Found { expanded: found.expanded + spent, ..found }),
        Err(NoPlan::Budget(n)) if n < rest => Searched::Over(spent + n),
        Err(e) => Searched::Failed(e.after(spent)),
    }
}
