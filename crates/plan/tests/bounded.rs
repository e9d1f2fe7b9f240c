//! The bounded search's promise on random small graphs: whenever the optimal search finds
//! a plan, the bounded one finds one too, costing at most (1 + ε) × the optimal plan's.

mod common;

use common::{clip, Rows};
use mps_model::fingerprint::Fingerprint;
use mps_model::formats::graph::{GraphFile, VertexFile, NO_VERTEX};
use mps_model::route::Route;
use mps_plan::{plan, Config, Search};
use proptest::prelude::*;

/// A random graph: clips of random speed and turning cut into primitives of random
/// lengths, each vertex followed by its natural successor (cost 0) and by a random set of
/// other vertices at random costs.
#[derive(Debug, Clone)]
struct Spec {
    /// Per clip: speed m/s, turn rad/s and primitive lengths in frames.
    clips: Vec<(f64, f64, Vec<u32>)>,
    /// Per vertex (in clip order, truncated or cycled to the vertex count): its jumps, as
    /// (target index modulo the vertex count, cost).
    jumps: Vec<Vec<(usize, f64)>>,
}

fn spec_strategy() -> impl Strategy<Value = Spec> {
    let clip = (0.6f64..1.8, -0.9f64..0.9, prop::collection::vec(6u32..16, 3..8));
    let jumps = prop::collection::vec(prop::collection::vec((0usize..64, 0.05f64..3.0), 1..5), 1..40);
    (prop::collection::vec(clip, 2..5), jumps).prop_map(|(clips, jumps)| Spec { clips, jumps })
}

fn graph(spec: &Spec) -> GraphFile {
    let mut clips = Vec::new();
    let mut vertices = Vec::new();
    let mut natural = Vec::new();
    for (c, (speed, turn, lengths)) in spec.clips.iter().enumerate() {
        let frames: u32 = lengths.iter().sum::<u32>() + 1;
        clips.push(clip(&format!("clip{c}"), frames, *speed, *turn));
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
        let first = ((v + 1) % spec.clips.len()) as u32;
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
