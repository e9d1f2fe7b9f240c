//! The bounded search's promise on random small graphs: whenever the optimal search finds
//! a plan, the bounded one finds one too, costing at most (1 + ε) × the optimal plan's.

mod common;

use common::{clip, Rows};
use mps_model::fingerprint::Fingerprint;
use mps_model::formats::graph::{GraphFile, VertexFile, NO_VERTEX};
use mps_model::route::Route;
use mps_plan::window::Caps;
use mps_plan::{plan, Config, Search};
use proptest::prelude::*;

/// A random graph: clips of random speed and turning cut into primitives of random
/// lengths, and near-copies of each (repeated takes, whose primitives the heuristic's
/// bounds merge into classes), each vertex followed by its natural successor (cost 0) and
/// by a random set of other vertices at random costs.
#[derive(Debug, Clone)]
struct Spec {
    /// Per clip: speed m/s, turn rad/s and primitive lengths in frames.
    clips: Vec<(f64, f64, Vec<u32>)>,
    /// Near-copies of every clip, and how far each copy's speed (relative) and turning
    /// (rad/s) are off the clip's, times its number.
    copies: usize,
    wobble: f64,
    /// Per vertex (in clip order, truncated or cycled to the vertex count): its jumps, as
    /// (target index modulo the vertex count, cost).
    jumps: Vec<Vec<(usize, f64)>>,
}

fn spec_strategy() -> impl Strategy<Value = Spec> {
    let clip = (0.6f64..1.8, -0.9f64..0.9, prop::collection::vec(6u32..16, 3..8));
    let jumps = prop::collection::vec(prop::collection::vec((0usize..64, 0.05f64..3.0), 1..5), 1..40);
    (prop::collection::vec(clip, 2..5), jumps, 0usize..3, 1e-4f64..3e-3)
        .prop_map(|(clips, jumps, copies, wobble)| Spec { clips, copies, wobble, jumps })
}

fn graph(spec: &Spec) -> GraphFile {
    let mut clips = Vec::new();
    let mut vertices = Vec::new();
    let mut natural = Vec::new();
    let takes = spec.clips.iter().flat_map(|(speed, turn, lengths)| {
        (0..=spec.copies).map(move |k| {
            let off = spec.wobble * k as f64;
            (speed * (1.0 + off), turn + off, lengths)
        })
    });
    for (c, (speed, turn, lengths)) in takes.enumerate() {
        let frames: u32 = lengths.iter().sum::<u32>() + 1;
        clips.push(clip(&format!("clip{c}"), frames, speed, turn));
        let mut start = 0;
        for (k, len) in lengths.iter().enumerate() {
            let v = vertices.len() as u32;
            vertices.push(VertexFile { clip: c as u32, start, end: start + len, primitive: v });
            natural.push(if k + 1 < lengths.len() { v + 1 } else { NO_VERTEX });
            start += len;
        }
    }
    let nv = vertices.len();
    let (mut offsets, mut targets, mut costs) = (vec![0u32], Vec::new(), Vec::new());
    for (v, &next) in natural.iter().enumerate() {
        let mut row: Vec<(u32, f32)> = Vec::new();
        if next != NO_VERTEX {
            row.push((next, 0.0));
        }
        for &(t, c) in &spec.jumps[v % spec.jumps.len()] {
            let t = (t % nv) as u32;
            if !row.iter().any(|r| r.0 == t) {
                row.push((t, c as f32));
            }
        }
        // Every vertex also reaches a clip start, so that no vertex is a dead end.
        let first = ((v + 1) % clips.len()) as u32;
        let first = vertices.iter().position(|x| x.clip == first && x.start == 0).unwrap_or(0) as u32;
        if !row.iter().any(|r| r.0 == first) {
            row.push((first, 1.0));
        }
        row.sort_by_key(|r| r.0);
        for (t, c) in row {
            targets.push(t);
            costs.push(c);
        }
        offsets.push(targets.len() as u32);
    }
    let weights = costs.iter().map(|c| 10f32.powf(-c)).collect();
    common::graph(clips, vertices, natural, Rows { offsets, targets, costs, weights })
}

fn route_strategy() -> impl Strategy<Value = String> {
    prop_oneof![
        common::line_routes(2.0..15.0),
        common::circle_routes(1.5..5.0),
        common::sine_routes(5.0..12.0),
        prop::collection::vec((-5.0f64..5.0, 0.5f64..5.0), 2..5).prop_map(|pts| {
            let mut s = String::from("polyline:0,0");
            let mut at = (0.0, 0.0);
            for (dx, dz) in pts {
                at = (at.0 + dx, at.1 + dz);
                s.push_str(&format!(";{:.2},{:.2}", at.0, at.1));
            }
            s
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn the_bounded_search_keeps_its_bound(spec in spec_strategy(), route in route_strategy(), epsilon in prop_oneof![Just(0.05), 0.0f64..0.5]) {
        let g = graph(&spec);
        prop_assert!(g.validate().is_ok(), "{:?}", g.validate());
        let route = Route::parse(&route).unwrap();
        let run = |search| {
            let cfg = Config { search, epsilon, max_expansions: 2_000_000, ..Config::default() };
            plan(&g, &Fingerprint::default(), &route, &cfg)
        };
        let exact = run(Search::Optimal);
        let bounded = run(Search::Bounded);
        match (exact, bounded) {
            (Ok(e), Ok(b)) => {
                let (e, b) = (e.plan, b.plan);
                prop_assert!(b.cost <= (1.0 + epsilon) * e.cost + 1e-9, "{}: bounded {} > (1 + {epsilon}) × optimal {}", route.spec(), b.cost, e.cost);
                prop_assert!((b.end_s_m - route.length_m()).abs() <= 0.25 + 1e-9);
                prop_assert_eq!(b.search.as_str(), "bounded");
                prop_assert!(b.params.iter().any(|(k, v)| k == "bound" && v.parse::<f64>().ok() == Some(1.0 + epsilon)));
            }
            (Ok(e), Err(b)) => prop_assert!(false, "{}: optimal found {} but bounded failed: {b}", route.spec(), e.plan.cost),
            (Err(_), _) => {}
        }
    }
}

/// Caps that every window's first searches pass (see `mps_plan::window::Caps`).
const TIGHT: Caps = Caps { row_states: 2, window_states: 3 };

/// Long random routes for the windowed planner: lines and sines of 12–30 m.
fn long_route_strategy() -> impl Strategy<Value = String> {
    prop_oneof![common::line_routes(12.0..30.0), common::sine_routes(12.0..30.0)]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]
    /// A plan made in windows is one walk through the graph: each step starts where the
    /// last one ended and follows an edge of it, its recorded costs are that edge's and
    /// its fitness on the whole route, and it ends within the tolerance of the route's end.
    #[test]
    fn a_windowed_plan_is_one_walk_that_reaches_the_end(spec in spec_strategy(), route in long_route_strategy(), window in 5.0f64..8.0, capped in any::<bool>()) {
        use mps_plan::fitness::{fitness_cost, forced_yaw_at, HeadingTable};
        use mps_plan::search::Problem;
        let g = graph(&spec);
        let pg = mps_plan::view::PlanGraph::new(&g);
        let route = Route::parse(&route).unwrap();
        let cfg = Config { max_expansions: 2_000_000, ..Config::default() };
        let table = HeadingTable::new(&route);
        let problem = Problem::new(&pg, &table, route.length_m(), &cfg);
        let starts: Vec<usize> = (0..pg.len()).collect();
        // (Whether a plan exists is the next test's; here, what one is.)
        // Caps of a few states: rows of bounds given up and windows twice as long halved at
        // once.
        let (caps, asked) = if capped { (TIGHT, 2.0 * window) } else { (Caps::default(), window) };
        let Ok(w) = mps_plan::window::plan_capped(&problem, &route, asked, &starts, cfg.position_step_m, caps) else {
            return Ok(());
        };
        let steps = &w.found.steps;
        prop_assert!(w.windows >= 2, "{} in {window} m windows: {} window(s)", route.spec(), w.windows);
        prop_assert!((w.found.end_s_m - route.length_m()).abs() <= cfg.end_tolerance_m + 1e-9, "{}: ends at {}", route.spec(), w.found.end_s_m);
        prop_assert_eq!(steps[0].s_m, 0.0);
        prop_assert_eq!(steps[0].cost_transition, 0.0);
        for pair in steps.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            prop_assert!((b.s_m - (a.s_m + pg.advance_m[a.vertex])).abs() < 1e-9, "{}: a gap at {}", route.spec(), b.s_m);
            let edge = pg.successors(a.vertex).filter(|&(t, _)| t == b.vertex).map(|(_, c)| c).fold(f64::INFINITY, f64::min);
            prop_assert!(edge.is_finite(), "{}: {} -> {} is not an edge", route.spec(), a.vertex, b.vertex);
            prop_assert_eq!(b.cost_transition, edge);
        }
        let last = steps[steps.len() - 1];
        prop_assert!((w.found.end_s_m - (last.s_m + pg.advance_m[last.vertex])).abs() < 1e-9);
        for s in steps {
            let (offsets, turns) = pg.offsets(s.vertex);
            let fitness = fitness_cost(forced_yaw_at(&table, s.s_m, offsets, turns), cfg.fitness_scale_rad);
            prop_assert_eq!(s.cost_fitness, fitness);
        }
    }
}

/// On a graph of a straight walk and two turning ones, a 25 m line and a sine 25 m long are
/// planned in 6 m windows, each in several windows, ending within the tolerance.
#[test]
fn long_routes_are_planned_in_windows() {
    let spec = Spec {
        clips: vec![(1.2, 0.0, vec![8, 10, 12, 9]), (1.4, 0.5, vec![10, 11, 9]), (1.0, -0.5, vec![9, 12, 10])],
        copies: 0,
        wobble: 0.0,
        jumps: vec![vec![(3, 0.4), (7, 0.6)], vec![(1, 0.3), (5, 0.5)], vec![(8, 0.2)], vec![(0, 0.7), (4, 0.4)]],
    };
    let g = graph(&spec);
    let pg = mps_plan::view::PlanGraph::new(&g);
    for spec in ["line:length=25", "sine:amplitude=1,wavelength=8,length=25"] {
        let route = Route::parse(spec).unwrap();
        let cfg = Config::default();
        let table = mps_plan::fitness::HeadingTable::new(&route);
        let problem = mps_plan::search::Problem::new(&pg, &table, route.length_m(), &cfg);
        let starts: Vec<usize> = (0..pg.len()).collect();
        let w = mps_plan::window::plan(&problem, &route, 6.0, &starts, cfg.position_step_m).unwrap();
        assert!(w.windows >= 3, "{spec}: {} windows", w.windows);
        // Where every search passes its caps, the windows are halved down to the
        // shortest (5 m: at least 4 on 25 m), and the search there has the whole budget.
        let tight = mps_plan::window::plan_capped(&problem, &route, 12.0, &starts, cfg.position_step_m, TIGHT).unwrap();
        assert!(tight.windows >= 4, "{spec}: {} windows", tight.windows);
        assert!(
            (tight.found.end_s_m - route.length_m()).abs() <= cfg.end_tolerance_m,
            "{spec}: {}",
            tight.found.end_s_m
        );
        let length = route.length_m();
        assert!(
            (w.found.end_s_m - length).abs() <= cfg.end_tolerance_m,
            "{spec}: ends at {} of {length}",
            w.found.end_s_m
        );
    }
}
