//! Along a found plan, how far A*'s heuristic falls below the true cost to go (a
//! debugging aid for the heuristic). `cargo run -p mps-plan --example heuristic_gap PLAN GRAPH`
use mps_model::formats::{graph::GraphFile, plan::PlanFile};
use mps_model::route::Route;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (_, p) = PlanFile::load(a[1].as_ref()).expect("plan");
    let (_, g) = GraphFile::load(a[2].as_ref()).expect("graph");
    let pg = mps_plan::view::PlanGraph::new(&g);
    let route = Route::parse(&p.route).expect("route");
    let table = mps_plan::fitness::HeadingTable::new(&route);
    let tol: f64 = p.params.iter().find(|(k, _)| k == "end_tolerance_m").map_or(0.25, |(_, v)| v.parse().unwrap());
    let sigma: f64 = p.params.iter().find(|(k, _)| k == "fitness_scale_rad").map_or(0.05, |(_, v)| v.parse().unwrap());
    let goal = route.length_m() - tol;
    let t0 = std::time::Instant::now();
    let h = mps_plan::heuristic::CostToGo::new(&pg, &table, goal, sigma);
    println!("table built in {:?}", t0.elapsed());
    let costs: Vec<f64> = p.steps.iter().map(|s| s.cost_transition + s.cost_fitness).collect();
    for (i, s) in p.steps.iter().enumerate() {
        let s_end = s.s_m + pg.advance_m[s.vertex as usize];
        let rest: f64 = costs[i + 1..].iter().sum();
        let est = h.at(s.vertex as usize, goal - s_end);
        if i % 5 == 0 || i + 1 == p.steps.len() || std::env::var_os("ALL").is_some() {
            println!("step {i:3} s_end {s_end:6.2} true {rest:7.3} h {est:7.3} gap {:6.3}", rest - est);
        }
    }
}
