//! Style and speed control ([`mps_plan::control`]) and the per-metre cost basis on a small
//! constructed graph of straight clips walking at different paces.

mod common;

use common::{clip, Rows};
use mps_model::fingerprint::Fingerprint;
use mps_model::formats::graph::{GraphFile, VertexFile, NO_VERTEX};
use mps_model::formats::library::ClipFile;
use mps_model::route::Route;
use mps_plan::control::{Control, ControlError};
use mps_plan::view::{CostBasis, PlanGraph};
use mps_plan::{plan, Config, PlanError};

const FRAMES: u32 = 120;
const PRIM: u32 = 10;

/// The clips: name and pace, m/s.
const CLIPS: [(&str, f64); 4] =
    [("walk_normal_001", 1.2), ("walk_tired_001", 0.8), ("walk_feminine_001", 1.0), ("run_001", 3.0)];

/// A straight clip at `speed` m/s.
fn straight(name: &str, speed: f64) -> ClipFile {
    clip(name, FRAMES, speed, 0.0)
}

/// Every vertex may follow every other: the natural successor for free, a jump for 1.
fn graph() -> GraphFile {
    let clips: Vec<ClipFile> = CLIPS.iter().map(|(n, v)| straight(n, *v)).collect();
    let per_clip = FRAMES / PRIM;
    let vertices: Vec<VertexFile> = (0..clips.len() as u32 * per_clip)
        .map(|i| VertexFile {
            clip: i / per_clip,
            start: i % per_clip * PRIM,
            end: (i % per_clip + 1) * PRIM,
            primitive: i,
        })
        .collect();
    let nv = vertices.len();
    let natural: Vec<u32> =
        (0..nv).map(|i| if (i + 1) % per_clip as usize == 0 { NO_VERTEX } else { i as u32 + 1 }).collect();
    let (mut offsets, mut targets, mut costs) = (vec![0u32], Vec::new(), Vec::new());
    for next in &natural {
        for j in 0..nv as u32 {
            targets.push(j);
            costs.push(if *next == j { 0.0 } else { 1.0 });
        }
        offsets.push(targets.len() as u32);
    }
    common::graph(
        clips,
        vertices,
        natural,
        Rows { offsets, costs, weights: vec![1.0 / nv as f32; targets.len()], targets },
    )
}

fn route_file(dir: &std::path::Path, json: &str) -> Route {
    let path = dir.join("route.json");
    std::fs::write(&path, json).unwrap();
    Route::parse(path.to_str().unwrap()).unwrap()
}

fn clip_of(g: &GraphFile, vertex: u32) -> &str {
    &g.clips[g.vertices[vertex as usize].clip as usize].name
}

fn run(g: &GraphFile, route: &Route, cfg: &Config) -> Result<mps_model::formats::plan::PlanFile, PlanError> {
    plan(g, &Fingerprint::default(), route, cfg).map(|p| p.plan)
}

#[test]
fn a_style_keeps_only_the_clips_with_that_label() {
    let g = graph();
    g.validate().unwrap();
    let route = Route::parse("line:length=12").unwrap();
    for style in ["tired", "feminine", "run"] {
        let cfg = Config { style: Some(style.into()), ..Config::default() };
        let p = run(&g, &route, &cfg).unwrap();
        assert!(p.steps.iter().all(|s| clip_of(&g, s.vertex).contains(style)), "{style}");
        assert!(p.params.iter().any(|(k, v)| k == "style" && v == style));
    }
}

#[test]
fn an_unknown_style_is_refused_listing_the_labels() {
    let g = graph();
    let cfg = Config { style: Some("sneak".into()), ..Config::default() };
    let e = run(&g, &Route::parse("line:length=5").unwrap(), &cfg).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--style: no clip is labelled \"sneak\"; the graph's labels are feminine, normal, run, tired, walk"
    );
    assert!(matches!(e, PlanError::Control(ControlError::UnknownStyle { .. })));
}

#[test]
fn a_speed_is_met_and_one_out_of_range_names_the_range() {
    let g = graph();
    let route = Route::parse("line:length=20").unwrap();
    for target in [0.8, 1.0, 1.2, 3.0] {
        let p = run(&g, &route, &Config { speed_m_per_s: Some(target), ..Config::default() }).unwrap();
        let v = p.mean_speed_m_per_s().unwrap();
        assert!((v / target - 1.0).abs() < 0.05, "target {target}, planned {v}");
    }
    let e = run(&g, &route, &Config { speed_m_per_s: Some(5.0), ..Config::default() }).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--speed: a mean speed of 5 m/s is outside what the graph's clips can do: 0.80 to 3.00 m/s (their clips' mean forward speeds, 5 % either side allowed)"
    );
    // Within 5 % of the range the plan comes as near as the clips allow.
    let near = run(&g, &route, &Config { speed_m_per_s: Some(3.1), ..Config::default() }).unwrap();
    assert!((near.mean_speed_m_per_s().unwrap() / 3.0 - 1.0).abs() < 0.05);
    let cfg = Config { style: Some("walk".into()), speed_m_per_s: Some(2.0), ..Config::default() };
    assert!(run(&g, &route, &cfg)
        .unwrap_err()
        .to_string()
        .contains("clips labelled \"walk\" can do: 0.80 to 1.20 m/s"));
}

#[test]
fn segments_change_the_style_near_their_boundary() {
    let tmp = tempfile::tempdir().unwrap();
    let g = graph();
    let json = r#"{"points": [[0, 0], [0, 16]], "segments": [{"to_m": 8, "style": "tired"}, {"to_m": 16, "style": "feminine"}]}"#;
    let route = route_file(tmp.path(), json);
    let p = run(&g, &route, &Config::default()).unwrap();
    let window = Config::default().control.style_window_m;
    for s in &p.steps {
        let clip = clip_of(&g, s.vertex);
        if s.s_m < 8.0 - window {
            assert!(clip.contains("tired"), "{clip} at {} m", s.s_m);
        } else if s.s_m > 8.0 + window {
            assert!(clip.contains("feminine"), "{clip} at {} m", s.s_m);
        }
        assert!(!clip.contains("run") && !clip.contains("normal"), "{clip} at {} m", s.s_m);
    }
    // A segment without a style inherits the command line's; its speed is its own.
    let json = r#"{"points": [[0, 0], [0, 16]], "segments": [{"to_m": 8, "speed_m_per_s": 0.8}, {"to_m": 16, "speed_m_per_s": 1.2}]}"#;
    let route = route_file(tmp.path(), json);
    let p = run(&g, &route, &Config { style: Some("walk".into()), ..Config::default() }).unwrap();
    let (first, last) = (clip_of(&g, p.steps[1].vertex), clip_of(&g, p.steps[p.steps.len() - 2].vertex));
    assert_eq!((first, last), ("walk_tired_001", "walk_normal_001"));
    let e = run(&g, &route, &Config { style: Some("run".into()), ..Config::default() }).unwrap_err();
    assert!(e.to_string().starts_with("route segment 1: a mean speed of 0.8 m/s is outside"), "{e}");
}

#[test]
fn off_style_metres_cost_outside_the_window_only() {
    let tmp = tempfile::tempdir().unwrap();
    let g = graph();
    let pg = PlanGraph::new(&g);
    let json = r#"{"points": [[0, 0], [0, 10]], "segments": [{"to_m": 5, "style": "tired"}, {"to_m": 10, "style": "normal"}]}"#;
    let route = route_file(tmp.path(), json);
    let w = Config::default().control;
    let c = Control::new(&g, &pg, &route, None, None, w).unwrap().unwrap();
    let normal = 0; // walk_normal_001's first vertex
    let tired = 12;
    let metre = w.off_style_per_m;
    // A normal vertex over [1, 2] lies in the tired stretch, outside the window: 1 m charged.
    assert!((c.cost(normal, 1.0, 1.0) - metre).abs() < 1e-9);
    // Over [3.5, 4.5] only the part before 5 − window = 4 is charged.
    assert!((c.cost(normal, 3.5, 1.0) - 0.5 * metre).abs() < 1e-9);
    // Inside the window either style is free; in its own stretch a vertex pays nothing.
    assert_eq!(c.cost(normal, 4.2, 0.5), 0.0);
    assert_eq!(c.cost(tired, 5.5, 0.4), 0.0);
    assert_eq!(c.cost(normal, 7.0, 2.0), 0.0);
    // A run vertex has neither style: the window does not free it, and the filter drops it.
    assert!((c.cost(36, 4.5, 1.0) - metre).abs() < 1e-9);
    let allowed = c.allowed().unwrap();
    assert!(allowed[normal] && allowed[tired] && !allowed[24] && !allowed[36]);
    // A speed term: |ln(v / V)| per metre, times its weight.
    let line = Route::parse("line:length=10").unwrap();
    let c = Control::new(&g, &pg, &line, None, Some(1.0), w).unwrap().unwrap();
    assert!(c.allowed().is_none());
    let expected = w.speed_per_m * 2.0 * (1.2f64 / 1.0).ln();
    assert!((c.cost(normal, 6.0, 2.0) - expected).abs() < 1e-5, "{}", c.cost(normal, 6.0, 2.0));
}

#[test]
fn transition_costs_are_weighted_by_pace_per_metre() {
    let g = graph();
    let per_metre = PlanGraph::new(&g);
    let per_primitive = PlanGraph::with_basis(&g, CostBasis::PerPrimitive);
    let median = per_metre.median_speed();
    assert!((median - 1.2).abs() < 1e-6, "{median}");
    for v in [0, 12, 24, 36] {
        let pace = CLIPS[v / 12].1;
        assert!((per_metre.speed_m_per_s[v] - pace).abs() < 1e-6, "vertex {v}: {}", per_metre.speed_m_per_s[v]);
        assert!((per_metre.cost_weight[v] - pace / median).abs() < 1e-6);
        assert_eq!(per_primitive.cost_weight[v], 1.0);
    }
    // A jump into the run costs its pace over the median: 2.5 instead of 1.
    let into_run = per_metre.successors(0).find(|&(t, _)| t == 36).unwrap().1;
    assert!((into_run - 2.5).abs() < 1e-6, "{into_run}");
    // Per primitive, the run covers a long line with the fewest jumps and wins; per metre
    // its jumps cost what a walk's do per second of motion, and it no longer does.
    let route = Route::parse("line:length=40").unwrap();
    let paper_basis = Config { cost_basis: CostBasis::PerPrimitive, ..Config::default() };
    let fast = run(&g, &route, &paper_basis).unwrap();
    assert!(fast.steps.iter().all(|s| clip_of(&g, s.vertex).starts_with("run")));
    let metre = run(&g, &route, &Config::default()).unwrap();
    let v = metre.mean_speed_m_per_s().unwrap();
    assert!(v < 1.5, "{v} m/s");
}

#[test]
fn with_speed_terms_a_star_is_never_dearer_than_the_papers_search() {
    // The heuristic adds each vertex's least speed term to its bounds; were that an
    // overestimate, A* could return a dearer plan than the paper's search (no heuristic).
    let tmp = tempfile::tempdir().unwrap();
    let g = graph();
    let segments = route_file(
        tmp.path(),
        r#"{"points": [[0, 0], [0, 9], [4, 13]], "segments": [{"to_m": 6, "speed_m_per_s": 0.9}, {"to_m": 12, "speed_m_per_s": 2.5}]}"#,
    );
    let routes = [Route::parse("line:length=15").unwrap(), Route::parse("circle:radius=2").unwrap(), segments];
    for route in &routes {
        for speed in [0.9, 1.1, 2.0] {
            let cfg = Config { speed_m_per_s: Some(speed), ..Config::default() };
            let astar = run(&g, route, &cfg).unwrap();
            let paper = run(&g, route, &Config { search: mps_plan::Search::Paper, ..cfg.clone() }).unwrap();
            assert!(
                astar.cost <= paper.cost + 1e-9,
                "{} at {speed}: A* {} > paper {}",
                route.spec(),
                astar.cost,
                paper.cost
            );
        }
    }
}
