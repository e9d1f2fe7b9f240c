//! Where a plan's time goes: the heuristic table, A*, the paper check and the sweep, timed
//! apart, the fastest of `REPEAT` runs (a profiling aid; on a shared machine the minimum
//! is the steadiest figure).
//! `cargo run --release -p mps-plan --example search_profile GRAPH ROUTE...`
use mps_model::formats::graph::GraphFile;
use mps_model::route::Route;
use mps_plan::heuristic::CostToGo;
use mps_plan::search::{astar, optimal, paper_below, sweep, Found, Problem};
use mps_plan::Config;
use std::time::Instant;

/// The least time of `repeat` runs of `f`, in milliseconds, and its last result.
fn timed<T>(repeat: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeat {
        let t = Instant::now();
        last = Some(f());
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    (times[0], last.expect("at least one run"))
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let repeat: usize = std::env::var("REPEAT").ok().and_then(|r| r.parse().ok()).unwrap_or(5);
    let (_, g) = GraphFile::load(a[1].as_ref()).expect("graph");
    let pg = mps_plan::view::PlanGraph::new(&g);
    let cfg = Config { search: mps_plan::Search::Optimal, ..Config::default() };
    let starts: Vec<usize> = (0..pg.len()).collect();
    for spec in &a[2..] {
        let route = Route::parse(spec).expect("route");
        let table = mps_plan::fitness::HeadingTable::new(&route);
        let p = Problem::new(&pg, &table, route.length_m(), &cfg);
        let goal = p.length_m - p.tolerance_m;
        let (t_table, h) = timed(repeat, || CostToGo::new(&pg, &table, goal, cfg.fitness_scale_rad));
        let (t_astar, found) =
            timed(repeat, || astar(&p, &h, &starts, cfg.position_step_m, p.max_expansions).expect("a plan"));
        let start = (0..pg.len())
            .filter(|&v| pg.moves_forward(v))
            .map(|v| (mps_plan::fitness::forced_yaw(&table, 0.0, pg.steps(v)), v))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|x| x.1)
            .expect("a start");
        let (t_check, check) = timed(repeat, || paper_below(&p, start, found.cost(), Some(&h)));
        // The sweep alone only where `optimal` would consider it.
        let space = pg.len() * ((p.length_m + p.tolerance_m) / cfg.position_step_m) as usize;
        let (t_sweep, swept) = if space <= mps_plan::search::SWEEP_STATES {
            timed(repeat, || sweep(&p, &h, &starts, cfg.position_step_m).expect("a plan"))
        } else {
            (f64::NAN, found.clone())
        };
        let (t_optimal, best) = timed(repeat, || optimal(&p, &h, &starts, cfg.position_step_m).expect("a plan"));
        let first = &found.steps[0];
        let gap = found.cost()
            - first.cost_transition
            - first.cost_fitness
            - h.at(first.vertex, goal - first.s_m - pg.advance_m[first.vertex]);
        let show = |f: &Found| format!("{} states, cost {:.2}", f.expanded, f.cost());
        println!("{spec}");
        println!("  table {t_table:.1} ms; A* {t_astar:.1} ms ({}, first h gap {gap:.2})", show(&found));
        println!(
            "  check {t_check:.1} ms ({:?}); sweep {t_sweep:.1} ms ({})",
            check.map(|c| c.map(|f| (f.expanded, f.cost()))).map_err(|e| e.expanded()),
            show(&swept)
        );
        println!("  optimal {t_optimal:.1} ms ({})", show(&best));
        // Along each plan, the least (true cost to go − heuristic): negative would mean
        // the heuristic overestimates there.
        for (name, f) in [("A*", &found), ("sweep", &swept)] {
            let costs: Vec<f64> = f.steps.iter().map(|s| s.cost_transition + s.cost_fitness).collect();
            let worst = f
                .steps
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let rest: f64 = costs[i + 1..].iter().sum();
                    (rest - h.at(s.vertex, goal - s.s_m - pg.advance_m[s.vertex]), i)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            println!("  {name}: least gap along the plan {worst:?}");
        }
    }
}
