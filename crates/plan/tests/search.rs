//! Both searches on a small constructed graph: straight, left-arc and right-arc walking.

mod common;

use common::{clip, Rows};
use mps_model::fingerprint::Fingerprint;
use mps_model::formats::graph::{GraphFile, VertexFile, NO_VERTEX};
use mps_model::formats::library::ClipFile;
use mps_model::route::Route;
use mps_plan::{plan, Config, PlanError, Search, Start};
use proptest::prelude::*;

const FRAMES: u32 = 120;
const PRIM: u32 = 10;

/// A clip walking at 1.2 m/s and turning at `turn` rad/s.
fn turning(name: &str, turn: f64) -> ClipFile {
    clip(name, FRAMES, 1.2, turn)
}

/// Clips turning at 0, +0.6 and −0.6 rad/s, cut into 10-frame vertices; every vertex may
/// follow every other, the natural successor being the likeliest.
fn graph() -> GraphFile {
    let clips = vec![turning("straight", 0.0), turning("left", 0.6), turning("right", -0.6)];
    let mut vertices = Vec::new();
    for c in 0..3u32 {
        for k in 0..FRAMES / PRIM {
            vertices.push(VertexFile {
                clip: c,
                start: k * PRIM,
                end: (k + 1) * PRIM,
                primitive: vertices.len() as u32,
            });
        }
    }
    let nv = vertices.len();
    let natural: Vec<u32> =
        (0..nv).map(|i| if (i + 1) % (FRAMES / PRIM) as usize == 0 { NO_VERTEX } else { i as u32 + 1 }).collect();
    let (mut offsets, mut targets, mut weights) = (vec![0u32], Vec::new(), Vec::new());
    for next in &natural {
        let raw: Vec<f64> = (0..nv).map(|j| if *next == j as u32 { 5.0 } else { 1.0 }).collect();
        let sum: f64 = raw.iter().sum();
        for (j, w) in raw.iter().enumerate() {
            targets.push(j as u32);
            weights.push((w / sum) as f32);
        }
        offsets.push(targets.len() as u32);
    }
    common::graph(
        clips,
        vertices,
        natural,
        Rows { offsets, targets, costs: weights.iter().map(|w| -w.log10()).collect(), weights },
    )
}

fn run(g: &GraphFile, route: &Route, search: Search) -> Result<mps_plan::Planned, PlanError> {
    plan(g, &Fingerprint::default(), route, &Config { search, ..Config::default() })
}

#[test]
fn a_left_circle_is_walked_with_left_turning_primitives() {
    let g = graph();
    g.validate().unwrap();
    let route = Route::parse("circle:radius=2").unwrap();
    let p = run(&g, &route, Search::Optimal).unwrap().plan;
    assert!((p.end_s_m - route.length_m()).abs() <= 0.25);
    let left = p.steps.iter().filter(|s| g.vertices[s.vertex as usize].clip == 1).count();
    assert!(left * 10 >= p.steps.len() * 9, "{left} of {} primitives turn left", p.steps.len());
    assert!((p.cost - p.cost_transition - p.cost_fitness).abs() < 1e-9);
    // Frames: each primitive plays its 10 frames plus its successor's first (11, clipped
    // at the clip's end), the first of which replaces the last frame so far.
    let played: usize = p.steps.iter().map(|s| g.vertices[s.vertex as usize].play_range(FRAMES).len() - 1).sum();
    assert_eq!(p.frames as usize, 1 + played);
}

#[test]
fn a_line_is_walked_straight() {
    let g = graph();
    let p = run(&g, &Route::parse("line:length=6").unwrap(), Search::Paper).unwrap().plan;
    assert!(p.steps.iter().all(|s| g.vertices[s.vertex as usize].clip == 0));
}

#[test]
fn failures_are_reasons_not_hangs() {
    let g = graph();
    let route = Route::parse("line:length=40").unwrap();
    let cfg = Config { max_expansions: 10, ..Config::default() };
    let e = plan(&g, &Fingerprint::default(), &route, &cfg).unwrap_err();
    assert!(matches!(e, PlanError::NoPlan(mps_plan::NoPlan::Budget(10))), "{e}");
    assert!(e.to_string().contains("--max-expansions"));
    // A tolerance far below a step's length on a route no sum of steps can hit.
    let cfg = Config { end_tolerance_m: 1e-6, search: Search::Paper, max_expansions: 2_000_000, ..Config::default() };
    let e = plan(&g, &Fingerprint::default(), &Route::parse("line:length=0.7").unwrap(), &cfg).unwrap_err();
    assert!(e.to_string().contains("no sequence of primitives ends within"), "{e}");
    // A route shorter than every primitive's advance less the tolerance: no plan by any
    // search, rather than one primitive passing the end by more than the tolerance.
    let short = Route::parse("line:length=0.01").unwrap();
    let tight = |search| Config { search, end_tolerance_m: 0.05, ..Config::default() };
    for search in [Search::Bounded, Search::Optimal, Search::Paper] {
        let e = plan(&g, &Fingerprint::default(), &short, &tight(search)).unwrap_err();
        assert!(e.to_string().contains("no sequence of primitives ends within 0.05 m"), "{search:?}: {e}");
    }
    let bad = Config { start: Start::Vertex(999), ..Config::default() };
    assert!(plan(&g, &Fingerprint::default(), &route, &bad).unwrap_err().to_string().contains("--start 999"));
}

fn route_strategy() -> impl Strategy<Value = String> {
    prop_oneof![
        common::line_routes(2.0..20.0),
        common::circle_routes(1.5..6.0),
        common::sine_routes(5.0..15.0),
        prop::collection::vec((-6.0f64..6.0, -6.0f64..6.0), 2..5).prop_map(|pts| {
            let mut s = String::from("polyline:0,0");
            let mut at = (0.0, 0.0);
            for (dx, dz) in pts {
                at = (at.0 + dx, at.1 + dz.abs() + 1.0);
                s.push_str(&format!(";{:.2},{:.2}", at.0, at.1));
            }
            s
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    // On the same cost model, A* is never more expensive than the paper's search, and both
    // end at the route's end.
    #[test]
    fn astar_is_never_worse_than_the_paper(spec in route_strategy()) {
        let g = graph();
        let route = Route::parse(&spec).unwrap();
        let a = run(&g, &route, Search::Optimal).unwrap().plan;
        let p = run(&g, &route, Search::Paper).unwrap().plan;
        for plan in [&a, &p] {
            prop_assert!((plan.end_s_m - route.length_m()).abs() <= 0.25 + 1e-9, "{spec}: ends at {}", plan.end_s_m);
        }
        prop_assert!(a.cost <= p.cost + 1e-9, "{spec}: astar {} > paper {}", a.cost, p.cost);
    }
}

/// Regression: A* merges route positions within a bin and once returned 38.2125 where the
/// paper's search found 38.1668 on this polyline.
#[test]
fn astar_not_worse_than_paper_on_a_polyline_where_bins_merged_its_plan() {
    let g = graph();
    let route = Route::parse("polyline:0,0;-2.72,3.88;-1.86,5.22;1.97,10.23").unwrap();
    let a = run(&g, &route, Search::Optimal).unwrap().plan;
    let p = run(&g, &route, Search::Paper).unwrap().plan;
    assert!(a.cost <= p.cost + 1e-9, "astar {} > paper {}", a.cost, p.cost);
}

/// The exact least cost of finishing the route from vertex `v` ending at `s` (every
/// sequence, no merging; positions memoised to 1e-7 m), or +∞ if none.
fn exact_cost_to_go(
    pg: &mps_plan::view::PlanGraph,
    table: &mps_plan::fitness::HeadingTable,
    (length, tol, sigma): (f64, f64, f64),
    v: usize,
    s: f64,
    memo: &mut std::collections::HashMap<(usize, i64), f64>,
) -> f64 {
    if s >= length - tol {
        return 0.0;
    }
    let key = (v, (s * 1e7).round() as i64);
    if let Some(&c) = memo.get(&key) {
        return c;
    }
    let mut best = f64::INFINITY;
    for (w, c) in pg.successors(v) {
        let next = s + pg.advance_m[w];
        if !pg.moves_forward(w) || next > length + tol {
            continue;
        }
        let fit = mps_plan::fitness::fitness_cost(mps_plan::fitness::forced_yaw(table, s, pg.steps(w)), sigma);
        best = best.min(c + fit + exact_cost_to_go(pg, table, (length, tol, sigma), w, next, memo));
    }
    memo.insert(key, best);
    best
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    // A*'s heuristic never overestimates the exact cost to go, from any vertex at any of
    // the positions a plan can reach.
    #[test]
    fn the_heuristic_never_overestimates(spec in route_strategy(), at in 0.0f64..1.0) {
        let g = graph();
        let pg = mps_plan::view::PlanGraph::new(&g);
        let route = Route::parse(&spec).unwrap();
        let table = mps_plan::fitness::HeadingTable::new(&route);
        let (length, tol, sigma) = (route.length_m(), 0.25, Config::default().fitness_scale_rad);
        let h = mps_plan::heuristic::CostToGo::new(&pg, &table, length - tol, sigma);
        let mut memo = std::collections::HashMap::new();
        // Positions up to about ten steps short of the end (where the exact search stays
        // small).
        for s in [length - tol - 3.5 * at, length - tol - 1.2, length - tol - 0.3] {
            let s = s.max(0.0);
            for v in 0..pg.len() {
                let exact = exact_cost_to_go(&pg, &table, (length, tol, sigma), v, s, &mut memo);
                let bound = h.at(v, length - tol - s);
                prop_assert!(bound <= exact + 1e-4, "{spec}: v{v} at {s:.2}: h {bound} > exact {exact}");
            }
        }
    }
}

/// Checks that a found sequence is a real path: every step starts where the previous one
/// ended, uses an edge of the graph with its cost, and carries the fitness of the place it
/// starts at (recomputed exactly).
fn check_path(
    pg: &mps_plan::view::PlanGraph,
    table: &mps_plan::fitness::HeadingTable,
    f: &mps_plan::search::Found,
) -> Result<(), String> {
    let sigma = Config::default().fitness_scale_rad;
    let mut s = 0.0;
    for (i, step) in f.steps.iter().enumerate() {
        if (step.s_m - s).abs() > 1e-9 {
            return Err(format!("step {i} starts at {} but the previous one ended at {s}", step.s_m));
        }
        if i > 0 {
            let from = f.steps[i - 1].vertex;
            let cost = pg.successors(from).find(|&(t, _)| t == step.vertex).map(|(_, c)| c);
            if cost.is_none_or(|c| (c - step.cost_transition).abs() > 1e-9) {
                return Err(format!(
                    "step {i}: edge {from} → {} costs {cost:?}, not {}",
                    step.vertex, step.cost_transition
                ));
            }
        }
        let fit =
            mps_plan::fitness::fitness_cost(mps_plan::fitness::forced_yaw(table, s, pg.steps(step.vertex)), sigma);
        if (fit - step.cost_fitness).abs() > 1e-6 {
            return Err(format!("step {i}: fitness {} recorded, {fit} recomputed", step.cost_fitness));
        }
        s += pg.advance_m[step.vertex];
    }
    if (s - f.end_s_m).abs() > 1e-9 {
        return Err(format!("the steps end at {s}, the plan says {}", f.end_s_m));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    // A* and the sweep over the same states find real paths (contiguous positions, graph
    // edges, fitness where each step starts) of about the same cost: both are optimal over
    // (vertex, position bin) states, and differ only where merging positions within a bin
    // kept different paths.
    #[test]
    fn astar_and_the_sweep_find_real_paths_of_one_cost(spec in route_strategy()) {
        use mps_plan::search::{astar, sweep, Problem};
        let g = graph();
        let pg = mps_plan::view::PlanGraph::new(&g);
        let route = Route::parse(&spec).unwrap();
        let table = mps_plan::fitness::HeadingTable::new(&route);
        let cfg = Config { search: Search::Optimal, ..Config::default() };
        let p = Problem::new(&pg, &table, route.length_m(), &cfg);
        let h = mps_plan::heuristic::CostToGo::new(&pg, &table, p.length_m - p.tolerance_m, p.fitness_scale_rad);
        let starts: Vec<usize> = (0..pg.len()).collect();
        let a = astar(&p, &h, &starts, cfg.position_step_m, cfg.max_expansions).unwrap();
        let s = sweep(&p, &h, &starts, cfg.position_step_m).unwrap();
        for (name, f) in [("A*", &a), ("sweep", &s)] {
            prop_assert!(check_path(&pg, &table, f).is_ok(), "{spec}: {name}: {:?}", check_path(&pg, &table, f));
            prop_assert!(p.length_m - f.end_s_m <= p.tolerance_m + 1e-9);
        }
        prop_assert!((a.cost() - s.cost()).abs() <= 0.01 * a.cost().max(s.cost()), "{spec}: A* {} sweep {}", a.cost(), s.cost());
    }
}
